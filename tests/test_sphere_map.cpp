// Paper 3.3 sphere stage: valid embeddings (0 flipped, 0 degenerate, degree 1) on generated shapes and,
// in the extended tier, on every shared model; both the paper path and the guaranteed tetrahedron path.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"

using namespace mm;

namespace {

TriMesh normalized(TriMesh m) {
  apply_pose(pca_pose(m.V, m.F), m.V);
  return m;
}

void expect_valid(const TriMesh& mesh, const SphereResult& res) {
  ASSERT_EQ(res.S.size(), mesh.V.size());
  const SphereValidity v = validate_sphere_embedding(res.S, mesh.F, Exec{});
  EXPECT_TRUE(v.ok()) << v.summary();
  EXPECT_EQ(v.flipped, 0);
  EXPECT_EQ(v.degenerate, 0);
  EXPECT_NEAR(v.degree, 1.0, 1e-6);
  EXPECT_EQ(res.report.splits, int64_t(mesh.V.size()) - res.report.coarse_vertices);
}

}  // namespace

TEST(SphereMap, Icosphere) {
  const TriMesh m = normalized(make_icosphere(3));
  const SphereResult res = sphere_map(m, SphereOptions{}, Exec{});
  expect_valid(m, res);
  EXPECT_EQ(res.report.path, "paper") << res.report.path_reason;
  std::cout << res.report.to_json().dump() << "\n";
}

TEST(SphereMap, IcosphereTetrahedronPath) {
  const TriMesh m = normalized(make_icosphere(3));
  SphereOptions opt;
  opt.force_tetrahedron = true;
  const SphereResult res = sphere_map(m, opt, Exec{});
  expect_valid(m, res);
  EXPECT_EQ(res.report.path, "tetrahedron fallback");
  EXPECT_EQ(res.report.coarse_vertices, 4);
  std::cout << res.report.to_json().dump() << "\n";
}

// Every generated hard shape at two resolutions, on the default path or the tetrahedron path. On the
// default path each must take the paper's path (flattening, then splits), except the spiral, whose splits
// from the flattened mesh fail (see SpiralSplitFailureFallsBackToTetrahedron): a fallback that took over
// silently would keep every embedding valid and every other test green.
static void hard_shapes(bool tet) {
  struct Case {
    const char* name;
    int res[2];
  };
  for (const Case& c : {Case{"u-capsule", {8, 16}}, Case{"spiral", {8, 12}}, Case{"hand", {48, 64}},
                        Case{"octopus", {64, 80}}, Case{"spikes", {48, 64}}, Case{"plate", {4, 12}}}) {
    for (int res : c.res) {
      const TriMesh m = normalized(make_shape(c.name, res));
      {
        SCOPED_TRACE(std::string(c.name) + " " + std::to_string(res) + (tet ? " tetrahedron" : ""));
        SphereOptions opt;
        opt.force_tetrahedron = tet;
        try {
          const SphereResult res_ = sphere_map(m, opt, Exec{});
          expect_valid(m, res_);
          const bool fallback = tet || std::string(c.name) == "spiral";
          EXPECT_EQ(res_.report.path, fallback ? "tetrahedron fallback" : "paper") << res_.report.path_reason;
        } catch (const Error& e) {
          ADD_FAILURE() << e.what();
        }
      }
    }
  }
  if (tet) return;
  const TriMesh irr = normalized(make_irregular(make_shape("octopus", 64), 9));
  expect_valid(irr, sphere_map(irr, SphereOptions{}, Exec{}));
}

TEST(SphereMap, HardShapesTwoResolutions) { hard_shapes(false); }

TEST(SphereMap, HardShapesTetrahedronPath) { hard_shapes(true); }

// Regression: the spiral at resolution 8 flattens at 28 coarse vertices, but the splits from there nest
// into a region 1e-9 wide by split 28 and find no valid position; the map must fall back to the
// tetrahedron path instead of failing.
TEST(SphereMap, SpiralSplitFailureFallsBackToTetrahedron) {
  const TriMesh m = normalized(make_shape("spiral", 8));
  const SphereResult res = sphere_map(m, SphereOptions{}, Exec{});
  expect_valid(m, res);
  EXPECT_EQ(res.report.path, "tetrahedron fallback");
  EXPECT_NE(res.report.path_reason.find("the splits from the flattened mesh failed"), std::string::npos)
      << res.report.path_reason;
}

// Regression: with uniform (ring centroid) targets, long limbs were crushed exponentially (area |log|
// mean 7-13 on these shapes); the area target keeps it below 1.
TEST(SphereMap, AreaTargetKeepsLimbsUniformCrushesThem) {
  for (const char* name : {"u-capsule", "octopus"}) {
    SCOPED_TRACE(name);
    const TriMesh m = normalized(make_shape(name, name[0] == 'u' ? 16 : 64));
    SphereOptions opt;
    const SphereResult area = sphere_map(m, opt, Exec{});
    opt.relax_target = RelaxTarget::Uniform;
    const SphereResult uniform = sphere_map(m, opt, Exec{});
    expect_valid(m, area);
    expect_valid(m, uniform);
    EXPECT_LT(area.report.distortion.area_log_mean, 1.0);
    EXPECT_GT(uniform.report.distortion.area_log_mean, 3.0 * area.report.distortion.area_log_mean);
  }
}

TEST(SphereMapShared, EveryModel) {
  const std::filesystem::path dir = MM_SHARED_MODELS;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no shared models";
  for (const char* name : {"sphere.obj", "decimated-knight.off", "cow.off", "spot.obj", "bunny.off",
                           "decimated-max.obj", "homer.obj", "armadillo.obj", "horse.ply"}) {
    const MorphInput in = prepare_input(read_mesh((dir / name).string()), name);
    const TriMesh m = normalized(in.mesh);
    for (bool tet : {false, true}) {
      SphereOptions opt;
      opt.force_tetrahedron = tet;
      const SphereResult res = sphere_map(m, opt, Exec{});
      SCOPED_TRACE(name);
      expect_valid(m, res);
      // The area-target relaxation: limbs keep their share (uniform targets gave 2.6-4.4 here).
      if (!tet) {
        EXPECT_LT(res.report.distortion.area_log_mean, 0.5);
      }
      std::cout << name << " " << res.report.to_json().dump() << "\n";
    }
  }
}
