// Each input simplified on its sphere before the overlay (engine/metamesh/simplify_on_sphere.hpp): a valid
// embedding, every removed vertex within the tolerance, the pinned vertices kept, the same on both paths;
// and its removed vertices carried into the overlay's simplification keep every input vertex within that
// simplification's tolerance of the morph mesh.
#include <gtest/gtest.h>


#include "engine/check/closest_point.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/metamesh/overlay.hpp"
#include "engine/metamesh/simplify_on_sphere.hpp"
#include "metamesh_fixtures.hpp"

namespace mm {
namespace {

using fixtures::Input;
using fixtures::make_input;

// The largest distance of a vertex of `in` from the surface (V, F), relative to in's bounding-box diagonal.
double worst_vertex_distance(const TriMesh& in, const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  const ClosestPointBvh bvh(V, F);
  double worst = 0.0;
  for (const Vec3& p : in.V) worst = std::max(worst, bvh.closest(p).distance2);
  return std::sqrt(worst) / bbox_diagonal(in.V);
}

TEST(SimplifyOnSphere, ValidEmbeddingEveryVertexWithinToleranceAndPinsKept) {
  const Input in = make_input(0, 5, 1, 11);  // a bumpy blob of 10k vertices
  const double tol = 0.003;
  const std::vector<int32_t> pinned = {0, 17, 4000};
  const SphereSimplified r = simplify_on_sphere(in.mesh, in.S, tol, pinned, {});
  EXPECT_TRUE(validate_sphere_embedding(r.S, r.mesh.F, {}).ok());
  EXPECT_LT(r.mesh.num_vertices(), in.mesh.num_vertices() / 3);
  EXPECT_LE(r.report.max_error_source, tol);
  // The bound holds for the true distance too (a vertex is within tol of the face attached to it).
  EXPECT_LE(worst_vertex_distance(in.mesh, r.mesh.V, r.mesh.F), tol * 1.0001);
  for (int32_t v : pinned) {
    ASSERT_GE(r.kept[v], 0);
    EXPECT_EQ(r.mesh.V[r.kept[v]], in.mesh.V[v]);
    EXPECT_EQ(r.S[r.kept[v]], in.S[v]);
  }
  for (int32_t k = 0; k < static_cast<int32_t>(r.input.size()); ++k) EXPECT_EQ(r.kept[r.input[k]], k);
}

TEST(SimplifyOnSphere, SerialEqualsParallelBitwise) {
  const Input in = make_input(1, 6, 2, 5);
  const SphereSimplified s = simplify_on_sphere(in.mesh, in.S, 0.002, {}, Exec{true, 1});
  const SphereSimplified p = simplify_on_sphere(in.mesh, in.S, 0.002, {}, Exec{});
  EXPECT_EQ(s.mesh.F, p.mesh.F);
  EXPECT_EQ(s.mesh.V, p.mesh.V);
  EXPECT_EQ(s.S, p.S);
}

// A clean input is simplified without the per-collapse intersection check, and its result is clean; where
// the check would refuse nothing, the result is the one the checked simplification gives.
TEST(SimplifyOnSphere, CleanInputSkipsThePerCollapseCheckWithTheCheckedResult) {
  const Input in = make_input(0, 5, 1, 11);
  const SphereSimplified r = simplify_on_sphere(in.mesh, in.S, 0.003, {}, {});
  ASSERT_EQ(r.input_self_intersections, 0);
  EXPECT_FALSE(r.checked_per_collapse);
  EXPECT_EQ(r.runs, 1);
  EXPECT_EQ(count_self_intersections(r.mesh.V, r.mesh.F, {}), 0);
  Overlay self = overlay_of_itself(in.mesh, in.S);
  TwoEndedOptions opt;
  opt.tolerance = 0.003, opt.one_ended = true, opt.check_intersections[0] = true;
  const TwoEndedReport checked = simplify_two_ended(self, opt, {});
  ASSERT_EQ(checked.refused_intersection, 0);
  EXPECT_EQ(self.F, r.mesh.F);
  EXPECT_EQ(self.source_pos, r.mesh.V);
}

// An input that intersects itself (one vertex pulled out through the far side) is checked per collapse
// only near its intersecting faces; its result intersects itself only there, and where the check refuses
// nothing elsewhere it is the mesh that checking every collapse gives.
TEST(SimplifyOnSphere, InputThatIntersectsItselfIsCheckedOnlyNearThereWithTheCheckedResult) {
  Input in = make_input(0, 5, 1, 11);
  in.mesh.V[0] *= -1.5;
  std::vector<std::pair<int32_t, int32_t>> own;
  ASSERT_GT(count_self_intersections(in.mesh.V, in.mesh.F, {}, &own), 0);
  const SphereSimplified r = simplify_on_sphere(in.mesh, in.S, 0.003, {}, {});
  EXPECT_EQ(r.input_self_intersections, static_cast<int64_t>(own.size()));
  EXPECT_TRUE(r.checked_near_only);
  EXPECT_EQ(r.runs, 1);
  Overlay self = overlay_of_itself(in.mesh, in.S);
  TwoEndedOptions opt;
  opt.tolerance = 0.003, opt.one_ended = true, opt.check_intersections[0] = true;
  simplify_two_ended(self, opt, {});
  EXPECT_EQ(self.F, r.mesh.F);
  EXPECT_EQ(self.source_pos, r.mesh.V);
}

// The morph mesh's pipeline on two simplified inputs: without the removed vertices carried as points,
// the simplification of the overlay bounds only the simplified inputs' vertices; with them, every vertex
// of both full inputs is within its tolerance of the morph mesh at its end.
TEST(SimplifyOnSphere, CarriedPointsKeepEveryInputVertexWithinTheOverlayTolerance) {
  const Input a = make_input(0, 5, 1, 3), b = make_input(1, 6, 2, 9);
  const double tol = 0.004;
  const SphereSimplified sa = simplify_on_sphere(a.mesh, a.S, tol / 2, {}, {});
  const SphereSimplified sb = simplify_on_sphere(b.mesh, b.S, tol / 2, {}, {});
  Overlay o = build_overlay(sa.mesh, sa.S, sb.mesh, sb.S, {});
  TwoEndedOptions opt;
  opt.tolerance = tol;
  opt.points = removed_points(sa, a.mesh, a.S, sb, true, {});
  const std::vector<TwoEndedPoint> more = removed_points(sb, b.mesh, b.S, sa, false, {});
  opt.points.insert(opt.points.end(), more.begin(), more.end());
  ASSERT_EQ(opt.points.size(), a.mesh.V.size() - sa.mesh.V.size() + b.mesh.V.size() - sb.mesh.V.size());
  const TwoEndedReport r = simplify_two_ended(o, opt, {});
  EXPECT_NO_THROW(validate(o, {}));
  EXPECT_LE(r.max_error_source, tol);
  EXPECT_LE(r.max_error_target, tol);
  // (The tolerance is relative to the overlay's bounding box at each end, no larger than the input's.)
  EXPECT_LE(worst_vertex_distance(a.mesh, o.source_pos, o.F), tol * 1.0001);
  EXPECT_LE(worst_vertex_distance(b.mesh, o.target_pos, o.F), tol * 1.0001);
}

}  // namespace
}  // namespace mm
