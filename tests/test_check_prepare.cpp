// prepare_input: each validation error on its regression mesh (the message names the file and the
// location), the check order, the index maps around unreferenced vertices, and the inside-out flip.
#include <gtest/gtest.h>

#include <limits>

#include "engine/check/analyze.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "tests/check_util.hpp"

using namespace mm;
using mm::test::check_data;
using mm::test::load_obj;

namespace {
// The InputError message of prepare_input on file `name`, or "" if it was accepted.
std::string refusal(const TriMesh& m, const std::string& name) {
  try {
    prepare_input(m, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string refusal(const std::string& file) { return refusal(load_obj(check_data(file)), file); }
}  // namespace

TEST(PrepareInput, EveryDefectIsRefusedWithFileAndLocation) {
  const std::pair<const char*, const char*> cases[] = {
      {"open_boundary.obj", "open_boundary.obj: open mesh: 3 boundary edges, e.g. edge (0, 3)"},
      {"nonmanifold_edge.obj", "nonmanifold_edge.obj: non-manifold mesh: 1 edge shared by more than two "
                               "faces, e.g. edge (0, 1) in 4 faces"},
      {"pinched_vertex.obj", "pinched_vertex.obj: non-manifold vertices: 1, e.g. vertex 0 is non-manifold: "
                             "2 separate fans"},
      {"inconsistent_orientation.obj", "inconsistent_orientation.obj: inconsistent orientation: 3 edges "
                                       "used twice in the same direction, e.g. edge (0, 2)"},
      {"two_components.obj", "two_components.obj: 2 components"},
      {"torus.obj", "torus.obj: genus 1 (closed, manifold, Euler characteristic 0)"},
      {"repeated_index_face.obj", "repeated_index_face.obj: degenerate faces (repeated vertex or zero "
                                  "area): 1, e.g. face 4 = (1, 1, 2)"},
      {"zero_area_face.obj", "zero_area_face.obj: degenerate faces (repeated vertex or zero area): 1, e.g. "
                             "face 1 = (0, 1, 3)"},
  };
  for (const auto& [file, expected] : cases) {
    const std::string msg = refusal(file);
    EXPECT_EQ(msg.rfind(expected, 0), 0u) << file << " gave: " << msg;
  }
}

TEST(PrepareInput, NonFiniteAndOutOfRangeAndEmpty) {
  TriMesh m = load_obj(check_data("octahedron.obj"));
  m.V[4][2] = std::numeric_limits<double>::quiet_NaN();
  m.F[2][1] = 99;
  // Non-finite coordinates are checked before indices.
  EXPECT_EQ(refusal(m, "m.obj").rfind("m.obj: non-finite coordinates: 1 vertex, e.g. vertex 4 = (0, 0, nan)", 0), 0u)
      << refusal(m, "m.obj");
  m.V[4][2] = 1;
  EXPECT_EQ(refusal(m, "m.obj").rfind("m.obj: vertex index out of range: 1 face, e.g. face 2 = (1, 99, 4)", 0), 0u)
      << refusal(m, "m.obj");
  EXPECT_EQ(refusal(TriMesh{}, "e.obj").rfind("e.obj: empty mesh", 0), 0u);
  TriMesh cloud;
  cloud.V.assign(3, Vec3::Zero());
  EXPECT_EQ(refusal(cloud, "c.ply").rfind("c.ply: not a triangle mesh", 0), 0u);
}

TEST(PrepareInput, DegenerateCheckedBeforeTopology) {
  // An open mesh with a zero-area face reports the face first.
  TriMesh m = load_obj(check_data("zero_area_face.obj"));
  m.F.pop_back();
  EXPECT_NE(refusal(m, "z").find("degenerate faces"), std::string::npos);
}

TEST(PrepareInput, UnreferencedVerticesKeepFileIndices) {
  const TriMesh raw = load_obj(check_data("unreferenced_vertices.obj"));
  const MorphInput in = prepare_input(raw, "unreferenced_vertices.obj");
  ASSERT_EQ(in.mesh.num_vertices(), 6);
  ASSERT_EQ(in.to_file.size(), 6u);
  ASSERT_EQ(in.from_file.size(), raw.V.size());
  EXPECT_EQ(in.from_file[0], -1);
  EXPECT_EQ(in.from_file[4], -1);
  for (int32_t i = 0; i < in.mesh.num_vertices(); ++i) {
    EXPECT_EQ(in.from_file[in.to_file[i]], i);
    EXPECT_EQ(in.mesh.V[i], raw.V[in.to_file[i]]);
  }
  for (size_t f = 0; f < raw.F.size(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(in.to_file[in.mesh.F[f][k]], raw.F[f][k]);
  ASSERT_EQ(in.warnings.size(), 1u);
  EXPECT_EQ(in.warnings[0].rfind("unreferenced_vertices.obj: 2 unreferenced vertices", 0), 0u) << in.warnings[0];
  EXPECT_TRUE(analyze_mesh(in.mesh).valid_morph_input);
}

TEST(PrepareInput, InsideOutIsFlipped) {
  const TriMesh raw = load_obj(check_data("inside_out.obj"));
  ASSERT_LT(analyze_mesh(raw).volume, 0);
  const MorphInput in = prepare_input(raw, "inside_out.obj");
  const MeshStats s = analyze_mesh(in.mesh);
  EXPECT_NEAR(s.volume, 4.0 / 3.0, 1e-12);
  EXPECT_TRUE(s.valid_morph_input);
  ASSERT_EQ(in.warnings.size(), 1u);
  EXPECT_NE(in.warnings[0].find("inside-out"), std::string::npos);
  // inside_out.obj lists (a, c, b) for each face (a, b, c) of octahedron.obj: the flip restores them.
  EXPECT_EQ(in.mesh.F, load_obj(check_data("octahedron.obj")).F);
}

TEST(PrepareInput, ValidInputIsUnchanged) {
  const TriMesh raw = load_obj(check_data("octahedron.obj"));
  const MorphInput in = prepare_input(raw, "octahedron.obj");
  EXPECT_EQ(in.mesh.V, raw.V);
  EXPECT_EQ(in.mesh.F, raw.F);
  EXPECT_TRUE(in.warnings.empty());
  EXPECT_EQ(in.name, "octahedron.obj");
}
