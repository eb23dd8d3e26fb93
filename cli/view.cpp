// `ricci view MESH UV.obj -o view.html`: one self-contained page (three.js bundled at build time)
// with the surface, textured by the map's checkerboard, and the domain side by side; drag to
// orbit, wheel to zoom, `c` switches between checks and distortion colours.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "output.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"
#include "ricci/quality/distortion.hpp"

namespace ricci::cli {

#ifdef RICCI_HAVE_THREE_JS
extern const std::string_view three_js_chunks[];
extern const int three_js_chunk_count;
#endif

namespace {

struct ViewArgs {
  std::string mesh, uv, out;
  int checks = 16;
};

// The page's helpers: unused in a build without three.js (which refuses `ricci view`).
[[maybe_unused]] std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

[[maybe_unused]] std::string numbers(const std::vector<double>& x, int digits) {
  std::string s;
  s.reserve(x.size() * 10);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i) s += ',';
    s += std::isfinite(x[i]) ? fmt::format("{:.{}g}", x[i], digits) : std::string("1e9");
  }
  return s;
}

const char* const page_script = R"JS(
const D = RICCI_DATA;
const nf = D.faces.length / 3;
function qcColour(k) {  // white at 1, yellow, red at 2 and above (as the SVG)
  const t = Math.min(1, Math.max(0, Math.log(Math.max(k, 1)) / Math.log(2)));
  return [1, Math.min(1, 2 - 2 * t), Math.max(0, 1 - 2 * t)];
}
function geometry(pos3) {
  const g = new THREE.BufferGeometry();
  const p = new Float32Array(9 * nf), uv = new Float32Array(6 * nf), c = new Float32Array(9 * nf);
  let umin = [Infinity, Infinity], umax = [-Infinity, -Infinity];
  for (let i = 0; i < D.uv.length / 2; ++i)
    for (let a = 0; a < 2; ++a) { umin[a] = Math.min(umin[a], D.uv[2 * i + a]); umax[a] = Math.max(umax[a], D.uv[2 * i + a]); }
  const ext = Math.max(umax[0] - umin[0], umax[1] - umin[1]) || 1;
  for (let f = 0; f < nf; ++f) {
    const col = qcColour(D.qc[f]);
    for (let k = 0; k < 3; ++k) {
      const c3 = 3 * f + k, v = D.faces[c3];
      for (let a = 0; a < 3; ++a) { p[3 * c3 + a] = pos3(v, c3, a); c[3 * c3 + a] = col[a]; }
      uv[2 * c3] = (D.uv[2 * c3] - umin[0]) / ext * D.checks / 2;
      uv[2 * c3 + 1] = (D.uv[2 * c3 + 1] - umin[1]) / ext * D.checks / 2;
    }
  }
  g.setAttribute('position', new THREE.BufferAttribute(p, 3));
  g.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
  g.setAttribute('color', new THREE.BufferAttribute(c, 3));
  g.computeBoundingSphere();
  return g;
}
function checkerTexture() {
  const n = 256, cv = document.createElement('canvas');
  cv.width = cv.height = n;
  const x = cv.getContext('2d');
  for (let i = 0; i < 2; ++i) for (let j = 0; j < 2; ++j) {
    x.fillStyle = (i + j) % 2 ? '#ebebe1' : '#283c96';
    x.fillRect(i * n / 2, j * n / 2, n / 2, n / 2);
  }
  const t = new THREE.CanvasTexture(cv);
  t.wrapS = t.wrapT = THREE.RepeatWrapping;
  t.magFilter = THREE.NearestFilter;
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}
const tex = checkerTexture();
let showChecks = true;
const matChecks = new THREE.MeshBasicMaterial({map: tex, side: THREE.DoubleSide});
const matQc = new THREE.MeshBasicMaterial({vertexColors: true, side: THREE.DoubleSide});
function pane(id, geo, camera) {
  const el = document.getElementById(id);
  const r = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  r.setPixelRatio(window.devicePixelRatio || 1);
  r.setSize(el.clientWidth, el.clientHeight);
  r.setClearColor(0xffffff);
  el.appendChild(r.domElement);
  const scene = new THREE.Scene();
  const mesh = new THREE.Mesh(geo, matChecks);
  scene.add(mesh);
  const edges = new THREE.LineSegments(new THREE.WireframeGeometry(geo), new THREE.LineBasicMaterial({color: 0x5a6a8a, transparent: true, opacity: 0.35}));
  if (id === 'domain') scene.add(edges);
  return {el, r, scene, mesh, camera};
}
// Surface: centred, seen from the front (least-spread axis towards the viewer is left to the user).
const P = D.positions;
let c = [0, 0, 0];
for (let i = 0; i < P.length / 3; ++i) for (let a = 0; a < 3; ++a) c[a] += P[3 * i + a] / (P.length / 3);
const surfGeo = geometry((v, c3, a) => P[3 * v + a] - c[a]);
const R = surfGeo.boundingSphere.radius;
const surfCam = new THREE.PerspectiveCamera(35, 1, R / 100, R * 100);
surfCam.position.set(0, 0, 3.2 * R);
const domGeo = geometry((v, c3, a) => a < 2 ? D.uv[2 * c3 + a] : 0);
domGeo.computeBoundingBox();
const bb = domGeo.boundingBox, cx = (bb.min.x + bb.max.x) / 2, cy = (bb.min.y + bb.max.y) / 2;
const half = 0.55 * Math.max(bb.max.x - bb.min.x, bb.max.y - bb.min.y);
const domCam = new THREE.OrthographicCamera(-half, half, half, -half, -10, 10);
domCam.position.set(cx, cy, 1);
const panes = [pane('surface', surfGeo, surfCam), pane('domain', domGeo, domCam)];
function fit() {
  for (const q of panes) {
    const w = q.el.clientWidth, h = q.el.clientHeight;
    q.r.setSize(w, h);
    if (q.camera.isPerspectiveCamera) q.camera.aspect = w / h;
    else { q.camera.left = -half * w / h; q.camera.right = half * w / h; }
    q.camera.updateProjectionMatrix();
  }
}
function draw() {
  for (const q of panes) { q.mesh.material = showChecks ? matChecks : matQc; q.r.render(q.scene, q.camera); }
  document.title = 'ricci view: drawn';
}
// Orbit: drag rotates the surface, the wheel zooms (both panes).
let drag = null;
const surfMesh = panes[0].mesh;
panes[0].el.addEventListener('pointerdown', e => { drag = [e.clientX, e.clientY]; });
window.addEventListener('pointerup', () => { drag = null; });
window.addEventListener('pointermove', e => {
  if (!drag) return;
  const dx = e.clientX - drag[0], dy = e.clientY - drag[1];
  drag = [e.clientX, e.clientY];
  const q = new THREE.Quaternion().setFromEuler(new THREE.Euler(dy * 0.01, dx * 0.01, 0));
  surfMesh.quaternion.premultiply(q);
  draw();
});
for (const q of panes) q.el.addEventListener('wheel', e => {
  e.preventDefault();
  const s = Math.exp(e.deltaY * 0.001);
  if (q.camera.isPerspectiveCamera) q.camera.position.multiplyScalar(s);
  else { q.camera.zoom /= s; q.camera.updateProjectionMatrix(); }
  draw();
}, {passive: false});
window.addEventListener('keydown', e => { if (e.key === 'c') { showChecks = !showChecks; draw(); } });
window.addEventListener('resize', () => { fit(); draw(); });
fit();
draw();
)JS";

}  // namespace

Action add_view(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  app.add_option("MESH", a->mesh, "The input mesh")->required();
  app.add_option("UV", a->uv, "Its map: the OBJ written by ricci map -o (per-corner vt)")->required();
  app.add_option("-o", a->out, "The HTML page to write")->required();
  app.add_option("--checks", a->checks, "Checks across the domain (default 16)")->check(CLI::Range(1, 1000));
  return [a]() -> int {
    // The inputs are checked first, so their errors show whether or not the page can be made.
    const TriangleMesh mesh = read_mesh(a->mesh).mesh;
    const std::vector<Vec2> uv = read_corner_uvs(a->uv, mesh);
#ifndef RICCI_HAVE_THREE_JS
    throw InvalidInput(
        "ricci view: this build has no three.js (scripts/install-deps.sh installs it with npm; "
        "then rebuild)");
#else
    const Distortion d = measure_distortion(mesh, uv);
    std::vector<double> pos, corner, qc(d.face_qc.begin(), d.face_qc.end());
    for (const Vec3& p : mesh.positions)
      for (int k = 0; k < 3; ++k) pos.push_back(p[k]);
    for (const Vec2& p : uv) {
      corner.push_back(p.x());
      corner.push_back(p.y());
    }
    std::string faces;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k)
        faces += (f || k ? "," : "") + std::to_string(mesh.triangles[f][static_cast<std::size_t>(k)]);
    std::string html =
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>ricci view</title>\n<style>"
        "html,body{margin:0;height:100%;font-family:sans-serif}body{display:flex}"
        ".pane{flex:1;position:relative;overflow:hidden}.pane canvas{display:block}"
        ".label{position:absolute;top:8px;left:8px;background:#ffffffcc;padding:2px 6px;font-size:13px}"
        "</style>\n<script>\n";
    for (int i = 0; i < three_js_chunk_count; ++i) html += three_js_chunks[i];
    html += "\n</script>\n</head><body>\n";
    html += fmt::format(
        "<div class=\"pane\" id=\"surface\"><div class=\"label\">{} &mdash; drag to turn, wheel to "
        "zoom, c: checks / distortion</div></div>\n<div class=\"pane\" id=\"domain\"><div "
        "class=\"label\">domain: qc mean {:.4f}, max {:.4g}, {} flipped</div></div>\n",
        html_escape(std::filesystem::path(a->mesh).filename().string()), d.qc_mean, d.qc_max,
        d.flipped_faces);
    html += "<script>\nconst RICCI_DATA = {checks: " + std::to_string(a->checks) + ", positions: [" +
            numbers(pos, 9) + "], faces: [" + faces + "], uv: [" + numbers(corner, 9) + "], qc: [" +
            numbers(qc, 5) + "]};\n";
    html += page_script;
    html += "</script>\n</body></html>\n";
    write_file_atomic(a->out, html);
    return 0;
#endif
  };
}

}  // namespace ricci::cli
