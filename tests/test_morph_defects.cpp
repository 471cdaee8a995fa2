// The surface defects in a morph's report.json: the inputs' own counts, and the morph mesh's at t = 0,
// 0.25, 0.5, 0.75 and 1, equal to the counts of the written meshes (t = 0 and 1) and of the frames'
// interpolation (t = 0.5, linear), with their own stage time.
#include <gtest/gtest.h>

#include "engine/check/surface_defects.hpp"
#include "engine/morph/interpolate.hpp"
#include "engine/morph/morph.hpp"
#include "tests/morph_fixtures.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {

void expect_counts(const nlohmann::json& j, const TriMesh& m, const std::string& what) {
  const SurfaceDefects d = surface_defects(m.V, m.F, Exec{});
  EXPECT_EQ(j["folded_edges"].get<int64_t>(), d.folded_edges) << what;
  EXPECT_EQ(j["self_intersecting_pairs"].get<int64_t>(), d.self_intersecting_pairs) << what;
}

TEST(MorphDefects, ReportCountsTheInputsAndTheMorphMeshAtFiveTimes) {
  const fs::path dir = test::temp_dir("morph-defects");
  // A source that folds: an icosphere with one vertex pushed through the far side.
  TriMesh src = make_icosphere(3);
  src.V[0] *= -1.3;
  const std::string source = (dir / "pushed.obj").string();
  write_mesh(source, src);
  MorphOptions o;
  o.frames = 3;
  o.error_samples = 2000;
  o.interpolation = Interpolation::Linear;
  const nlohmann::json r = morph_files(source, "gen:u-capsule:10", o, Exec{}, dir / "out");
  const nlohmann::json& d = r["surface_defects"];
  EXPECT_EQ(d["dot_threshold"].get<double>(), kFoldDotThreshold);
  expect_counts(d["source"], src, "source");
  expect_counts(d["target"], make_shape("u-capsule", 10), "target");
  EXPECT_GT(d["source"]["self_intersecting_pairs"].get<int64_t>(), 0);
  ASSERT_EQ(d["morph"].size(), 5u);
  const double times[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d["morph"][i]["t"].get<double>(), times[i]);
  const TriMesh m0 = read_mesh((dir / "out/meta_source.obj").string());
  const TriMesh m1 = read_mesh((dir / "out/meta_target.obj").string());
  expect_counts(d["morph"][0], m0, "t = 0");
  expect_counts(d["morph"][4], m1, "t = 1");
  TriMesh half{{}, m0.F};
  interpolate(m0.V, m1.V, 0.5, half.V);
  expect_counts(d["morph"][2], half, "t = 0.5");
  EXPECT_GT(r["seconds"]["defects"].get<double>(), 0.0);
}

}  // namespace
