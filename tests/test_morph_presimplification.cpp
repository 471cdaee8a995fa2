// The presimplification of a morph's inputs (engine/metamesh/simplify_on_sphere.hpp) on an input whose
// own sphere map (engine/sphere/sphere_map.hpp) is needed: a clean input simplified without the
// per-collapse intersection check whose result intersects is simplified again with it.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/check/surface_defects.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/metamesh/simplify_on_sphere.hpp"
#include "engine/sphere/sphere_map.hpp"

namespace mm {
namespace {

// A corrugated thin plate (the plate, 0.02 thick, bent into waves of amplitude 0.05) is clean, but the
// chords across its crests dip deeper than its thickness: simplified without the check, faces of the top
// cut through the bottom. The result is checked, the simplification runs again with the check per
// collapse, and the result is clean.
TEST(SimplifyOnSphere, CorrugatedPlateWhoseUncheckedResultIntersectsIsSimplifiedAgainChecked) {
  TriMesh plate = make_shape("plate", 0);
  for (Vec3& v : plate.V) v[2] += 0.05 * std::sin(6.0 * M_PI * v[0]);
  const std::vector<Vec3> S = sphere_map(plate, SphereOptions{}, {}).S;
  const SphereSimplified r = simplify_on_sphere(plate, S, 0.02, {}, {});
  ASSERT_EQ(r.input_self_intersections, 0);
  EXPECT_EQ(r.runs, 2);
  EXPECT_TRUE(r.checked_per_collapse);
  EXPECT_EQ(count_self_intersections(r.mesh.V, r.mesh.F, {}), 0);
  EXPECT_TRUE(validate_sphere_embedding(r.S, r.mesh.F, {}).ok());
  EXPECT_LE(r.report.max_error_source, 0.02);
}

// The same plate with one vertex of its top pushed through its bottom: it intersects itself there, so
// the intersections are checked per collapse only near that vertex. The crests' chords then cut through
// the plate elsewhere, and the simplification runs again with the check on every collapse.
TEST(SimplifyOnSphere, CorrugatedPlateCheckedOnlyNearItsOwnIntersectionIsSimplifiedAgainEverywhere) {
  TriMesh plate = make_shape("plate", 0);
  for (Vec3& v : plate.V) v[2] += 0.05 * std::sin(6.0 * M_PI * v[0]);
  const std::vector<Vec3> S = sphere_map(plate, SphereOptions{}, {}).S;
  // The top sheet's vertex nearest (0.4, 0.4), pushed down through the bottom sheet.
  const Vec3 at(0.4, 0.4, 0.01 + 0.05 * std::sin(6.0 * M_PI * 0.4));
  int32_t corner = 0;
  for (int32_t v = 0; v < static_cast<int32_t>(plate.V.size()); ++v)
    if ((plate.V[v] - at).norm() < (plate.V[corner] - at).norm()) corner = v;
  plate.V[corner][2] -= 0.1;
  std::vector<std::pair<int32_t, int32_t>> own;
  ASSERT_GT(count_self_intersections(plate.V, plate.F, {}, &own), 0);
  const SphereSimplified r = simplify_on_sphere(plate, S, 0.02, {}, {});
  EXPECT_EQ(r.runs, 2);
  EXPECT_TRUE(r.checked_per_collapse);
  EXPECT_FALSE(r.checked_near_only);
  EXPECT_TRUE(validate_sphere_embedding(r.S, r.mesh.F, {}).ok());
}

}  // namespace
}  // namespace mm
