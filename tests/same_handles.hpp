// Handle-for-handle equality of two SurfaceMeshes, for tests.
#pragma once

#include <gtest/gtest.h>

#include "ricci/mesh/surface_mesh.hpp"

namespace ricci::test {

inline void expect_same_handles(const SurfaceMesh& a, const SurfaceMesh& b) {
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_halfedges(), b.num_halfedges());
  ASSERT_EQ(a.num_faces(), b.num_faces());
  for (Halfedge h : a.halfedges()) {
    ASSERT_EQ(a.next(h), b.next(h)) << h.idx;
    ASSERT_EQ(a.prev(h), b.prev(h)) << h.idx;
    ASSERT_EQ(a.tail(h), b.tail(h)) << h.idx;
    ASSERT_EQ(a.face(h), b.face(h)) << h.idx;
    ASSERT_EQ(a.corner(h), b.corner(h)) << h.idx;
  }
  for (Vertex v : a.vertices()) ASSERT_EQ(a.halfedge(v), b.halfedge(v)) << v.idx;
  for (Face f : a.faces()) ASSERT_EQ(a.halfedge(f), b.halfedge(f)) << f.idx;
}

}  // namespace ricci::test
