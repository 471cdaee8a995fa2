// The reduction of dense inputs before the sphere stage (engine/morph/reduce_input.hpp,
// MorphOptions::max_input_vertices): the reduced mesh's topology, its pinned vertices, its measured
// distance against brute force, serial against parallel, and a reduced morph whose errors are measured
// against the file's mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/check/closest_point.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/morph/morph.hpp"
#include "engine/morph/reduce_input.hpp"
#include "tests/morph_fixtures.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {

TriMesh bumpy(int levels) {
  TriMesh m = make_icosphere(levels);
  for (Vec3& p : m.V) p *= 1.0 + 0.2 * std::sin(3 * p.x()) * std::cos(2 * p.y());
  return m;
}

int64_t euler(const TriMesh& m) {
  std::set<std::pair<int32_t, int32_t>> edges;
  for (const Tri& t : m.F)
    for (int i = 0; i < 3; ++i) edges.insert(std::minmax(t[i], t[(i + 1) % 3]));
  return m.num_vertices() - static_cast<int64_t>(edges.size()) + m.num_faces();
}

}  // namespace

TEST(ReduceInput, KeepsTopologyAndPinnedVerticesAndMeasuresEveryVertexExactly) {
  const TriMesh m = bumpy(5);  // 10242 vertices
  const std::vector<int32_t> pinned = {0, 99, 5000};
  const ReducedInput r = reduce_input(m, 1500, pinned, Exec{});
  EXPECT_EQ(r.mesh.num_vertices(), 1500);
  EXPECT_EQ(r.mesh.num_faces(), 2 * 1500 - 4);
  EXPECT_EQ(euler(r.mesh), 2);
  ASSERT_EQ(r.input.size(), 1500u);
  for (int32_t v : pinned) {
    ASSERT_GE(r.kept[v], 0) << v;
    EXPECT_EQ(r.input[r.kept[v]], v);
    EXPECT_EQ(r.mesh.V[r.kept[v]], m.V[v]);
  }
  double worst = 0.0;  // brute force: every input vertex against every reduced face
  for (const Vec3& p : m.V) {
    double best = INFINITY;
    for (const Tri& t : r.mesh.F) best = std::min(best, point_triangle_distance2(p, r.mesh.V[t[0]], r.mesh.V[t[1]], r.mesh.V[t[2]]));
    worst = std::max(worst, best);
  }
  EXPECT_EQ(r.max_distance, std::sqrt(worst) / bbox_diagonal(m.V));
  EXPECT_GT(r.max_distance, 0.0);
}

TEST(ReduceInput, SerialAndParallelGiveTheSameMeshBitwise) {
  const TriMesh m = bumpy(5);
  const ReducedInput a = reduce_input(m, 2000, {3}, Exec{true, 0}), b = reduce_input(m, 2000, {3}, Exec{false, 2});
  EXPECT_EQ(a.mesh.V, b.mesh.V);
  EXPECT_EQ(a.mesh.F, b.mesh.F);
  EXPECT_EQ(a.input, b.input);
  EXPECT_EQ(a.max_distance, b.max_distance);
}

// A reduced source: the morph works on the reduced mesh (its sphere, its features pinned and still
// coinciding after the warp), reports the file's sizes and the reduction, measures the errors against
// the file's mesh, and writes the sphere in the file's numbering (the removed vertices at the origin).
TEST(ReduceInput, ReducedMorphKeepsFeaturesAndMeasuresErrorsAgainstTheFile) {
  const fs::path dir = test::temp_dir("reduce");
  const std::string source = (dir / "dense.obj").string();
  const TriMesh dense = bumpy(5);
  write_mesh(source, dense);
  const fs::path feats = dir / "features.json";
  test::write_text(feats, R"({"pairs": [{"source": 0, "target": 0}, {"source": 5000, "target": 200},
                                        {"source": 9000, "target": 50}]})");
  MorphOptions o;
  o.frames = 0;
  o.error_samples = 20000;
  o.features = feats.string();
  o.max_input_vertices = 1500;
  const MorphComputation c = compute_morph(source, "gen:u-capsule:10", o, Exec{});
  EXPECT_EQ(c.src.in.mesh.num_vertices(), 1500);
  EXPECT_EQ(c.src.original.num_vertices(), dense.num_vertices());
  EXPECT_TRUE(c.tgt.original.V.empty()) << "the target has fewer vertices: not reduced";
  for (const FeaturePair& p : c.pairs) EXPECT_LE((c.src.sphere.S[p.source] - c.tgt.sphere.S[p.target]).norm(), 1e-9);
  EXPECT_EQ(c.src.in.mesh.V[c.pairs[1].source], dense.V[5000]) << "the feature vertex is pinned";

  const nlohmann::json r = morph_files(source, "gen:u-capsule:10", o, Exec{}, dir / "out");
  EXPECT_EQ(r["source"]["vertices"], dense.num_vertices());
  EXPECT_EQ(r["source"]["reduced"]["vertices"], 1500);
  EXPECT_TRUE(r["target"]["reduced"].is_null());
  const double reduction = r["source"]["reduced"]["max_vertex_distance_relative"];
  const double error = r["approximation_error"]["source_sides"]["input_to_morph"];
  EXPECT_GT(reduction, 0.0);
  EXPECT_LT(error, 0.02);
  const TriMesh sphere = read_mesh((dir / "out" / "sphere_source.obj").string());
  EXPECT_EQ(sphere.num_vertices(), dense.num_vertices()) << "the sphere in the file's numbering";
  EXPECT_EQ(sphere.num_faces(), 2 * 1500 - 4);
}
