#include "ricci/mesh/repair.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "edge_table.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/validate.hpp"

namespace ricci {
namespace {

std::string count_of(long long n, std::string_view one, std::string_view many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

// Keeps the faces for which keep[f] is true, composing face_origin.
void filter_faces(RepairResult& r, const std::vector<char>& keep) {
  std::size_t out = 0;
  for (std::size_t f = 0; f < r.mesh.triangles.size(); ++f) {
    if (!keep[f]) continue;
    r.mesh.triangles[out] = r.mesh.triangles[f];
    r.face_origin[out] = r.face_origin[f];
    ++out;
  }
  r.mesh.triangles.resize(out);
  r.face_origin.resize(out);
}

// Renumbers vertices through `map` (old -> new) for faces and vertex_map.
void remap_vertices(RepairResult& r, const std::vector<int>& map, std::vector<Vec3> positions) {
  for (Triangle& t : r.mesh.triangles)
    for (int& v : t) v = map[v];
  for (int& v : r.vertex_map)
    if (v >= 0) v = map[v];
  r.mesh.positions = std::move(positions);
}

void weld(RepairResult& r) {
  const auto& P = r.mesh.positions;
  const int nv = r.mesh.num_vertices();
  std::vector<int> order(static_cast<std::size_t>(nv));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (P[a][k] != P[b][k]) return P[a][k] < P[b][k];
    return a < b;
  });
  std::vector<int> representative(static_cast<std::size_t>(nv));
  for (int i = 0; i < nv; ++i)
    representative[order[i]] =
        i > 0 && P[order[i]] == P[order[i - 1]] ? representative[order[i - 1]] : order[i];
  // A weld is unambiguous only where it joins the faces around the welded vertex into one fan;
  // groups whose welded vertex would be non-manifold stay apart (the split step would only undo
  // the weld).
  std::vector<Triangle> trial = r.mesh.triangles;
  for (Triangle& t : trial)
    for (int& v : t)
      if (v >= 0 && v < nv) v = representative[v];
  const detail::EdgeTable table = detail::build_edge_table(nv, trial);
  const std::vector<int> fan = detail::corner_fans(trial, table);
  std::vector<int> fans_at(static_cast<std::size_t>(nv), 0);
  for (std::size_t c = 0; c < fan.size(); ++c)
    if (fan[c] == static_cast<int>(c)) ++fans_at[trial[c / 3][c % 3]];
  for (int v = 0; v < nv; ++v)
    if (fans_at[representative[v]] > 1) representative[v] = v;
  std::vector<int> map(static_cast<std::size_t>(nv), -1);
  std::vector<Vec3> kept;
  for (int v = 0; v < nv; ++v) {
    if (representative[v] == v) {
      map[v] = static_cast<int>(kept.size());
      kept.push_back(P[v]);
    }
  }
  for (int v = 0; v < nv; ++v) map[v] = map[representative[v]];
  r.welded_vertices = nv - static_cast<int>(kept.size());
  if (r.welded_vertices == 0) return;
  remap_vertices(r, map, std::move(kept));
  r.changes.push_back(
      fmt::format("welded {} onto vertices at the same position",
                  count_of(r.welded_vertices, "vertex", "vertices")));
}

void drop_degenerate(RepairResult& r) {
  TriangleMesh& m = r.mesh;
  std::vector<char> keep(m.triangles.size(), 1);
  const ValidationReport report = validate_mesh(m);
  for (const auto* list :
       {&report.invalid_faces, &report.repeated_vertex_faces, &report.degenerate_faces})
    for (int f : *list) keep[f] = 0;
  r.removed_degenerate_faces = static_cast<int>(std::count(keep.begin(), keep.end(), 0));
  if (r.removed_degenerate_faces == 0) return;
  std::vector<int> dropped;
  for (std::size_t f = 0; f < keep.size(); ++f)
    if (!keep[f]) dropped.push_back(r.face_origin[f]);
  filter_faces(r, keep);
  r.changes.push_back(fmt::format("removed {} with zero area or a repeated vertex (input faces {})",
                                  count_of(static_cast<long long>(dropped.size()), "face", "faces"), format_indices(dropped)));
}

void drop_duplicate_faces(RepairResult& r) {
  const ValidationReport report = validate_mesh(r.mesh);
  if (report.duplicate_faces.empty()) return;
  std::vector<char> keep(r.mesh.triangles.size(), 1);
  std::vector<int> dropped;
  for (int f : report.duplicate_faces) {
    keep[f] = 0;
    dropped.push_back(r.face_origin[f]);
  }
  r.removed_duplicate_faces = static_cast<int>(dropped.size());
  filter_faces(r, keep);
  r.changes.push_back(fmt::format("removed {} (input faces {})",
                                  count_of(static_cast<long long>(dropped.size()), "duplicate face", "duplicate faces"),
                                  format_indices(dropped)));
}

void split_nonmanifold(RepairResult& r) {
  TriangleMesh& m = r.mesh;
  const detail::EdgeTable table = detail::build_edge_table(m.num_vertices(), m.triangles);
  const std::vector<int> fan = detail::corner_fans(m.triangles, table);
  // The first fan (by smallest corner) keeps the vertex; every further fan gets a copy.
  std::vector<int> first_fan(static_cast<std::size_t>(m.num_vertices()), -1);
  std::vector<int> copy_of_fan(fan.size(), -1);
  std::vector<int> split;
  for (std::size_t c = 0; c < fan.size(); ++c) {
    if (fan[c] < 0) continue;
    int& v = m.triangles[c / 3][c % 3];
    int& first = first_fan[v];
    if (first < 0 || first == fan[c]) {
      first = fan[c];
      continue;
    }
    int& copy = copy_of_fan[fan[c]];
    if (copy < 0) {
      if (split.empty() || split.back() != v) split.push_back(v);
      copy = m.num_vertices();
      m.positions.push_back(m.positions[v]);
    }
    v = copy;
  }
  if (split.empty()) return;
  std::sort(split.begin(), split.end());
  split.erase(std::unique(split.begin(), split.end()), split.end());
  r.split_vertices = static_cast<int>(split.size());
  r.added_vertices = static_cast<int>(m.positions.size()) - static_cast<int>(first_fan.size());
  r.changes.push_back(fmt::format(
      "split {} into one vertex per fan ({} added; vertices {} of the welded mesh)",
      count_of(r.split_vertices, "non-manifold vertex", "non-manifold vertices"),
      count_of(r.added_vertices, "vertex", "vertices"), format_indices(split)));
}

void reorient(RepairResult& r) {
  TriangleMesh& m = r.mesh;
  const detail::EdgeTable table = detail::build_edge_table(m.num_vertices(), m.triangles);
  const detail::Orientation o = detail::orient_consistently(m.triangles, table);
  // Flip whichever class is smaller in each component, so a mostly consistent mesh changes least.
  std::vector<int> flips(o.orientable.size(), 0), sizes(o.orientable.size(), 0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    if (o.component[f] < 0) continue;
    ++sizes[o.component[f]];
    flips[o.component[f]] += o.flip[f];
  }
  std::vector<int> flipped;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const int c = o.component[f];
    if (c < 0 || !o.orientable[c]) continue;
    const bool invert = 2 * flips[c] > sizes[c];
    if (static_cast<bool>(o.flip[f]) != invert) {
      std::swap(m.triangles[f][1], m.triangles[f][2]);
      flipped.push_back(r.face_origin[f]);
    }
  }
  r.flipped_faces = static_cast<int>(flipped.size());
  if (!flipped.empty())
    r.changes.push_back(fmt::format("reversed the orientation of {} (input faces {})",
                                    count_of(static_cast<long long>(flipped.size()), "face", "faces"), format_indices(flipped)));
}

void drop_unreferenced(RepairResult& r) {
  TriangleMesh& m = r.mesh;
  std::vector<int> map(m.positions.size(), -1);
  for (const Triangle& t : m.triangles)
    for (int v : t) map[v] = 0;
  std::vector<Vec3> kept;
  for (std::size_t v = 0; v < map.size(); ++v) {
    if (map[v] < 0) continue;
    map[v] = static_cast<int>(kept.size());
    kept.push_back(m.positions[v]);
  }
  r.removed_unreferenced = static_cast<int>(map.size() - kept.size());
  if (r.removed_unreferenced == 0) return;
  remap_vertices(r, map, std::move(kept));
  r.changes.push_back(fmt::format("removed {}", count_of(r.removed_unreferenced, "unreferenced vertex",
                                                      "unreferenced vertices")));
}

}  // namespace

RepairResult repair_mesh(const TriangleMesh& mesh, const RepairOptions& options) {
  RepairResult r;
  r.mesh = mesh;
  r.vertex_map.resize(mesh.positions.size());
  std::iota(r.vertex_map.begin(), r.vertex_map.end(), 0);
  r.face_origin.resize(mesh.triangles.size());
  std::iota(r.face_origin.begin(), r.face_origin.end(), 0);

  if (options.weld_duplicates) weld(r);
  if (options.remove_degenerate_faces) drop_degenerate(r);
  if (options.remove_duplicate_faces) drop_duplicate_faces(r);
  if (options.split_nonmanifold_vertices) split_nonmanifold(r);
  if (options.reorient) reorient(r);
  if (options.remove_unreferenced) drop_unreferenced(r);
  ValidationReport left = validate_mesh(r.mesh);
  // After welding, the only coincident vertices left are the copies made by splitting fans.
  if (options.weld_duplicates) left.duplicate_vertices.clear();
  r.remaining = left.describe();
  return r;
}

}  // namespace ricci
