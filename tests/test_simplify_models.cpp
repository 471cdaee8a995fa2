// Paper 3.2 on the shared models (extended tier; skipped without ../shared/models): Armadillo and horse
// simplified to 2000 and 500 vertices stay closed, 2-manifold, genus 0 and non-degenerate, with a
// two-sided Hausdorff distance (100k area samples + all vertices per side, relative to the bbox
// diagonal) compared with CGAL's figures; and where the paper's T_err rule stops for every model.
// The bound is the issue's: at most 1.25x CGAL's figure (measured: 0.77x-1.18x, printed).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "engine/check/analyze.hpp"
#include "engine/check/hausdorff.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"
#include "tests/simplify_util.hpp"

using namespace mm;

namespace {

bool have_models() { return std::filesystem::exists(test::shared_model("README.md")); }

TriMesh load_normalized(const std::string& name) {
  TriMesh m = prepare_input(read_mesh(test::shared_model(name)), name).mesh;
  apply_pose(pca_pose(m.V, m.F), m.V);
  return m;
}

void expect_valid(const TriMesh& c, const std::string& what) {
  const MeshStats st = analyze_mesh(c);
  EXPECT_TRUE(st.closed_manifold) << what;
  EXPECT_EQ(st.genus, 0) << what;
  EXPECT_EQ(st.components, 1) << what;
  EXPECT_EQ(st.degenerate_faces, 0) << what;
  EXPECT_GT(test::topology(c.V, c.F).min_quality, 1e-3) << what;
}

struct QualityCase {
  const char* model;
  int32_t vertices;
  double cgal;  // CGAL's relative two-sided Hausdorff distance at this target
};

}  // namespace

TEST(SimplifyModels, HausdorffWithinCgalBound) {
  if (!have_models()) GTEST_SKIP() << "no shared models";
  const QualityCase cases[] = {{"armadillo.obj", 2000, 0.0046},
                               {"armadillo.obj", 500, 0.0109},
                               {"horse.ply", 2000, 0.0048},
                               {"horse.ply", 500, 0.0105}};
  for (const QualityCase& q : cases) {
    const TriMesh m = load_normalized(q.model);
    SimplifyOptions opt;
    opt.target_vertices = q.vertices;
    opt.use_error_rule = false;
    const SimplifyResult s = simplify(m, opt);
    ASSERT_EQ(s.stop, StopReason::TargetReached) << q.model;
    std::vector<int32_t> to_input;
    const TriMesh c = compact(s, to_input);
    ASSERT_EQ(c.num_vertices(), q.vertices);
    const std::string what = std::string(q.model) + " " + std::to_string(q.vertices);
    expect_valid(c, what);
    const double h = hausdorff_relative(m, c, HausdorffOptions{}, Exec{});
    std::printf("%s: Hausdorff %.3f%% of bbox diagonal = %.2fx CGAL's %.2f%%\n", what.c_str(), 100 * h,
                h / q.cgal, 100 * q.cgal);
    EXPECT_LE(h, 1.25 * q.cgal) << what;
  }
}

TEST(SimplifyModels, PaperRuleStopsOnEveryModel) {
  if (!have_models()) GTEST_SKIP() << "no shared models";
  for (const char* name : {"sphere.obj", "decimated-knight.off", "cow.off", "spot.obj", "bunny.off",
                           "decimated-max.obj", "homer.obj", "armadillo.obj", "horse.ply"}) {
    const TriMesh m = load_normalized(name);
    const SimplifyResult s = simplify(m, SimplifyOptions{});  // T_err 0.0025, window 100
    std::vector<int32_t> to_input;
    const TriMesh c = compact(s, to_input);
    expect_valid(c, name);
    std::printf("%-22s %6d V -> %5d V (%s, block MSE %.4f, Hausdorff %.2f%%)\n", name, m.num_vertices(),
                s.vertices, to_string(s.stop), s.last_mse, 100 * hausdorff_relative(m, c, HausdorffOptions{}, Exec{}));
    EXPECT_LT(s.vertices, m.num_vertices()) << name;
    EXPECT_GE(s.vertices, 4) << name;
    if (s.stop == StopReason::ErrorThreshold) {
      EXPECT_GT(s.last_mse, 0.0025) << name;
    }
  }
}
