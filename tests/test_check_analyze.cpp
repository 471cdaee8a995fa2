// analyze_mesh: statistics and every defect class on the tiny regression meshes of tests/data/check,
// topology of generated meshes, and robustness on garbage input (no crash, counts stay consistent).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/check/analyze.hpp"
#include "engine/gen/subdivide.hpp"
#include "tests/check_util.hpp"

using namespace mm;
using mm::test::check_data;
using mm::test::load_obj;

namespace {
bool mentions(const MeshStats& s, const std::string& text) {
  for (const std::string& p : s.problems)
    if (p.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(Analyze, OctahedronIsValid) {
  const MeshStats s = analyze_mesh(load_obj(check_data("octahedron.obj")));
  EXPECT_TRUE(s.valid_morph_input) << (s.problems.empty() ? "" : s.problems[0]);
  EXPECT_EQ(s.vertices, 6);
  EXPECT_EQ(s.faces, 8);
  EXPECT_EQ(s.edges, 12);
  EXPECT_EQ(s.euler, 2);
  EXPECT_EQ(s.genus, 0);
  EXPECT_EQ(s.components, 1);
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_NEAR(s.volume, 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.area, 4.0 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(s.bbox_min, Vec3(-1, -1, -1));
  EXPECT_EQ(s.bbox_max, Vec3(1, 1, 1));
}

TEST(Analyze, SubdividedCubeKeepsTopology) {
  TriMesh m = mm::test::cube();
  for (int i = 0; i < 4; ++i) m = subdivide_midpoint(m);
  const MeshStats s = analyze_mesh(m);
  EXPECT_TRUE(s.valid_morph_input);
  EXPECT_EQ(s.euler, 2);
  EXPECT_EQ(s.edges, 3 * s.faces / 2);
  EXPECT_NEAR(s.volume, 8.0, 1e-9);
  EXPECT_NEAR(s.area, 24.0, 1e-9);
}

TEST(Analyze, TorusHasGenusOne) {
  const MeshStats s = analyze_mesh(load_obj(check_data("torus.obj")));
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_EQ(s.euler, 0);
  EXPECT_EQ(s.genus, 1);
  EXPECT_FALSE(s.valid_morph_input);
  EXPECT_TRUE(mentions(s, "genus 1 (closed, manifold, Euler characteristic 0)"));
}

TEST(Analyze, OpenMeshBoundaryEdges) {
  const MeshStats s = analyze_mesh(load_obj(check_data("open_boundary.obj")));
  EXPECT_EQ(s.boundary_edges, 3);
  // The missing face was (0, 3, 5): its edges are the boundary; the lowest is (0, 3).
  EXPECT_EQ(s.boundary_example, (std::array<int32_t, 2>{0, 3}));
  EXPECT_EQ(s.genus, -1);
  EXPECT_TRUE(mentions(s, "open mesh: 3 boundary edges, e.g. edge (0, 3)"));
}

TEST(Analyze, PinchedVertex) {
  const MeshStats s = analyze_mesh(load_obj(check_data("pinched_vertex.obj")));
  EXPECT_EQ(s.boundary_edges, 0);
  EXPECT_EQ(s.nonmanifold_edges, 0);
  EXPECT_EQ(s.inconsistent_edges, 0);
  EXPECT_EQ(s.nonmanifold_vertices, 1);
  EXPECT_EQ(s.nonmanifold_vertex_example, 0);
  EXPECT_EQ(s.nonmanifold_vertex_fans, 2);
  EXPECT_EQ(s.euler, 3);  // 7 - 12 + 8
  EXPECT_TRUE(mentions(s, "vertex 0 is non-manifold: 2 separate fans"));
}

TEST(Analyze, NonManifoldEdge) {
  const MeshStats s = analyze_mesh(load_obj(check_data("nonmanifold_edge.obj")));
  EXPECT_EQ(s.nonmanifold_edges, 1);
  EXPECT_EQ(s.nonmanifold_example, (std::array<int32_t, 2>{0, 1}));
  EXPECT_EQ(s.nonmanifold_example_faces, 4);
  EXPECT_TRUE(mentions(s, "edge (0, 1) in 4 faces"));
}

TEST(Analyze, InconsistentOrientation) {
  const MeshStats s = analyze_mesh(load_obj(check_data("inconsistent_orientation.obj")));
  EXPECT_EQ(s.boundary_edges, 0);
  EXPECT_EQ(s.inconsistent_edges, 3);  // the three edges of the reversed face
  EXPECT_EQ(s.inconsistent_example, (std::array<int32_t, 2>{0, 2}));
  EXPECT_EQ(s.genus, -1);
  EXPECT_TRUE(mentions(s, "inconsistent orientation: 3 edges used twice in the same direction"));
}

TEST(Analyze, Components) {
  const MeshStats s = analyze_mesh(load_obj(check_data("two_components.obj")));
  EXPECT_EQ(s.components, 2);
  EXPECT_EQ(s.genus, 0);
  EXPECT_TRUE(mentions(s, "2 components"));
}

TEST(Analyze, DegenerateFaces) {
  const MeshStats r = analyze_mesh(load_obj(check_data("repeated_index_face.obj")));
  EXPECT_EQ(r.degenerate_faces, 1);
  EXPECT_EQ(r.degenerate_example, 4);
  EXPECT_TRUE(mentions(r, "face 4 = (1, 1, 2)"));
  const MeshStats z = analyze_mesh(load_obj(check_data("zero_area_face.obj")));
  EXPECT_EQ(z.degenerate_faces, 1);
  EXPECT_EQ(z.degenerate_example, 1);
  EXPECT_TRUE(mentions(z, "face 1 = (0, 1, 3)"));
}

TEST(Analyze, UnreferencedVerticesAreANoteNotAProblem) {
  const MeshStats s = analyze_mesh(load_obj(check_data("unreferenced_vertices.obj")));
  EXPECT_EQ(s.unreferenced_vertices, 2);
  EXPECT_TRUE(s.valid_morph_input);
  ASSERT_FALSE(s.notes.empty());
  EXPECT_NE(s.notes[0].find("2 unreferenced vertices"), std::string::npos);
}

// Regression (fuzzer, tests/data/fuzz/validate/): every topological check passes, but the surface
// encloses no volume; it was accepted as a morph input.
TEST(Analyze, ZeroVolumeIsAProblem) {
  const MeshStats s = analyze_mesh(load_obj(check_data("zero_volume_coincident_vertices.obj")));
  EXPECT_TRUE(s.closed_manifold);
  EXPECT_EQ(s.genus, 0);
  EXPECT_EQ(s.degenerate_faces, 0);
  EXPECT_EQ(s.volume, 0.0);
  EXPECT_FALSE(s.valid_morph_input);
  EXPECT_TRUE(mentions(s, "encloses no volume")) << (s.problems.empty() ? "" : s.problems[0]);
}

TEST(Analyze, InsideOutIsNoted) {
  const MeshStats s = analyze_mesh(load_obj(check_data("inside_out.obj")));
  EXPECT_TRUE(s.valid_morph_input);
  EXPECT_LT(s.volume, 0);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NE(s.notes[0].find("inside-out"), std::string::npos);
}

TEST(Analyze, NonFiniteAndOutOfRange) {
  TriMesh m = load_obj(check_data("octahedron.obj"));
  m.V[3][1] = std::numeric_limits<double>::quiet_NaN();
  m.V[5][0] = std::numeric_limits<double>::infinity();
  m.F[6][2] = 6;
  m.F[7][0] = -1;
  const MeshStats s = analyze_mesh(m);
  EXPECT_EQ(s.nonfinite_vertices, 2);
  EXPECT_EQ(s.nonfinite_example, 3);
  EXPECT_EQ(s.out_of_range_faces, 2);
  EXPECT_EQ(s.out_of_range_example, 6);
  ASSERT_GE(s.problems.size(), 2u);
  EXPECT_EQ(s.problems[0].rfind("non-finite coordinates: 2 vertices, e.g. vertex 3", 0), 0u);
  EXPECT_EQ(s.problems[1].rfind("vertex index out of range: 2 faces, e.g. face 6 = (3, 1, 6)", 0), 0u);
  EXPECT_TRUE(std::isfinite(s.area));
}

TEST(Analyze, EmptyInputs) {
  EXPECT_TRUE(mentions(analyze_mesh(TriMesh{}), "empty mesh"));
  TriMesh cloud;
  cloud.V = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_TRUE(mentions(analyze_mesh(cloud), "not a triangle mesh"));
  TriMesh faces_only;
  faces_only.F = {{0, 1, 2}};
  const MeshStats s = analyze_mesh(faces_only);
  EXPECT_EQ(s.out_of_range_faces, 1);
  EXPECT_FALSE(s.valid_morph_input);
}

TEST(Analyze, GarbageNeverCrashes) {
  std::mt19937_64 rng(12345);
  for (int round = 0; round < 200; ++round) {
    TriMesh m;
    const int n = static_cast<int>(rng() % 40), f = static_cast<int>(rng() % 80);
    for (int i = 0; i < n; ++i) {
      Vec3 p(double(rng() % 5), double(rng() % 5), double(rng() % 5));
      if (rng() % 17 == 0) p[rng() % 3] = std::numeric_limits<double>::quiet_NaN();
      m.V.push_back(p);
    }
    for (int i = 0; i < f; ++i) {
      Tri t;
      for (auto& x : t) {
        const uint64_t r = rng() % 20;
        x = r == 0 ? -static_cast<int32_t>(rng() % 1000) - 1
                   : r == 1 ? std::numeric_limits<int32_t>::max() : static_cast<int32_t>(rng() % (n + 1));
      }
      m.F.push_back(t);
    }
    const MeshStats s = analyze_mesh(m);
    EXPECT_EQ(s.vertices, n);
    EXPECT_LE(s.boundary_edges + s.nonmanifold_edges + s.inconsistent_edges, s.edges);
    EXPECT_LE(s.unreferenced_vertices, n);
    EXPECT_LE(s.components, n);
    EXPECT_EQ(s.valid_morph_input, s.problems.empty());
    if (s.out_of_range_faces > 0) {
      ASSERT_GE(s.out_of_range_example, 0);
      const Tri& t = m.F[s.out_of_range_example];
      EXPECT_TRUE(t[0] < 0 || t[0] >= n || t[1] < 0 || t[1] >= n || t[2] < 0 || t[2] >= n);
    }
  }
}
