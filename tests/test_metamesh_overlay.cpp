// The exact overlay of two spherical embeddings (engine/metamesh/overlay.hpp): a valid subdivision of
// the sphere whose two ends are the input surfaces exactly, in generic and degenerate configurations.
#include <gtest/gtest.h>

#include "engine/core/error.hpp"
#include "engine/metamesh/overlay.hpp"
#include "metamesh_fixtures.hpp"

namespace mm {
namespace {

using fixtures::Input;
using fixtures::make_input;

double area(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  double a = 0.0;
  for (const Tri& t : F) a += 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
  return a;
}

double volume(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  double v = 0.0;
  for (const Tri& t : F) v += V[t[0]].dot(V[t[1]].cross(V[t[2]])) / 6.0;
  return v;
}

// Both ends cover their input surface once: the unsigned areas (a fold or an overlap adds area) and the
// enclosed volumes equal the inputs'.
void expect_exact_ends(const Overlay& o, const TriMesh& src, const TriMesh& tgt) {
  EXPECT_NEAR(area(o.source_pos, o.F), area(src.V, src.F), 1e-11 * area(src.V, src.F));
  EXPECT_NEAR(area(o.target_pos, o.F), area(tgt.V, tgt.F), 1e-11 * area(tgt.V, tgt.F));
  EXPECT_NEAR(volume(o.source_pos, o.F), volume(src.V, src.F), 1e-11 * std::abs(volume(src.V, src.F)));
  EXPECT_NEAR(volume(o.target_pos, o.F), volume(tgt.V, tgt.F), 1e-11 * std::abs(volume(tgt.V, tgt.F)));
}

Overlay overlay_of(const Input& a, const Input& b, const Exec& exec) {
  return build_overlay(a.mesh, a.S, b.mesh, b.S, exec);
}

TEST(Overlay, GenericPairIsValidWithExactEnds) {
  const Input a = make_input(0, 3, 1, 11), b = make_input(1, 4, 2, 29);
  const Overlay o = overlay_of(a, b, Exec{});
  EXPECT_NO_THROW(validate(o, {}));
  const OverlayReport& r = o.report;
  EXPECT_GT(r.crossings, 0);
  EXPECT_EQ(r.vertices, r.source_vertices + r.target_vertices + r.crossings - r.coincident_vertices);
  EXPECT_EQ(r.faces, 2 * r.vertices - 4);
  expect_exact_ends(o, a.mesh, b.mesh);
}

TEST(Overlay, EveryInputVertexKeepsItsPosition) {
  const Input a = make_input(0, 2, 2, 5), b = make_input(0, 3, 1, 8);
  const Overlay o = overlay_of(a, b, Exec{});
  for (size_t v = 0; v < o.S.size(); ++v) {
    if (o.source_vertex[v] >= 0) {
      EXPECT_EQ(o.source_pos[v], a.mesh.V[o.source_vertex[v]]);
    }
    if (o.target_vertex[v] >= 0) {
      EXPECT_EQ(o.target_pos[v], b.mesh.V[o.target_vertex[v]]);
    }
  }
}

TEST(Overlay, IdenticalEmbeddingsGiveTheMeshItself) {
  const Input a = make_input(0, 3, 2, 3);
  const Overlay o = overlay_of(a, a, Exec{});
  EXPECT_NO_THROW(validate(o, {}));
  EXPECT_EQ(o.report.coincident_vertices, a.mesh.num_vertices());
  EXPECT_EQ(o.report.crossings, 0);
  EXPECT_EQ(o.report.vertices, a.mesh.num_vertices());
  EXPECT_EQ(o.report.faces, a.mesh.num_faces());
  expect_exact_ends(o, a.mesh, a.mesh);
}

// Octahedral spheres: every edge of the octahedron lies on a coordinate plane, and so do the vertices
// of its subdivisions there, exactly. So a coarse and a fine one have coincident vertices, fine
// vertices exactly on coarse arcs, and fine arcs running along coarse ones.
Input octahedral(int levels, int shape) {
  Input in;
  const TriMesh m = fixtures::sphere_mesh(1, levels);
  in.S = m.V;
  in.mesh.F = m.F;
  in.mesh.V = fixtures::star_shape(in.S, shape);
  return in;
}

TEST(Overlay, CoincidentVerticesVerticesOnArcsAndSharedArcs) {
  const Input coarse = octahedral(0, 1), fine = octahedral(2, 2);
  for (const bool swap : {false, true}) {
    const Input& a = swap ? fine : coarse;
    const Input& b = swap ? coarse : fine;
    const Overlay o = overlay_of(a, b, Exec{});
    EXPECT_NO_THROW(validate(o, {}));
    EXPECT_EQ(o.report.coincident_vertices, 6);
    EXPECT_GT(o.report.vertices_on_edges, 0);
    // The fine mesh refines the coarse one: nothing crosses, the overlay is the fine mesh.
    EXPECT_EQ(o.report.crossings, 0);
    EXPECT_EQ(o.report.vertices, fine.mesh.num_vertices());
    expect_exact_ends(o, a.mesh, b.mesh);
  }
}

TEST(Overlay, ArcsThroughVerticesOfTheOtherMesh) {
  // The octahedron against a copy turned 45 degrees about z: the turned equator runs along the
  // original's, its poles coincide, and its other arcs pass through the original's equator vertices'
  // meridian planes.
  Input a = octahedral(1, 0), b = octahedral(2, 1);
  const double c = std::sqrt(0.5);
  for (Vec3& s : b.S) s = snap_to_sphere(Vec3(c * s[0] - c * s[1], c * s[0] + c * s[1], s[2]));
  b.mesh.V = fixtures::star_shape(b.S, 1);
  const Overlay o = overlay_of(a, b, Exec{});
  EXPECT_NO_THROW(validate(o, {}));
  EXPECT_GE(o.report.coincident_vertices, 2);
  expect_exact_ends(o, a.mesh, b.mesh);
}

TEST(Overlay, SerialEqualsParallelBitwise) {
  const Input a = make_input(0, 4, 2, 41), b = make_input(1, 5, 1, 43);
  const Overlay s = overlay_of(a, b, Exec{true, 0}), p = overlay_of(a, b, Exec{false, 0});
  EXPECT_EQ(s.F, p.F);
  EXPECT_EQ(s.S, p.S);
  EXPECT_EQ(s.source_pos, p.source_pos);
  EXPECT_EQ(s.target_pos, p.target_pos);
  EXPECT_GT(s.report.vertices, 10000);
}

TEST(Overlay, RejectsMismatchedSizes) {
  const Input a = make_input(0, 1, 0, 1), b = make_input(0, 2, 0, 2);
  EXPECT_THROW(build_overlay(a.mesh, b.S, b.mesh, b.S, {}), Error);
}

}  // namespace
}  // namespace mm
