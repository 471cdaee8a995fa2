// The pose path of the frames (engine/morph/pose_path.hpp): exact at both ends, and a rigid motion plus
// uniform scaling when the target is a moved copy of the source (where eq. (7) in input coordinates
// shrinks the shape in the middle), also where the two PCA frames disagree and the rotation comes from the
// morph mesh's correspondence.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/gen/shapes.hpp"
#include "engine/morph/interpolate.hpp"
#include "engine/morph/pose_path.hpp"

using namespace mm;

namespace {

// Largest relative spread of |f_i - f_0| / |p_i - p_0| over i: 0 for a similarity transform.
double similarity_defect(const std::vector<Vec3>& p, const std::vector<Vec3>& f) {
  double lo = 1e300, hi = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    const double r = (f[i] - f[0]).norm() / (p[i] - p[0]).norm();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return (hi - lo) / hi;
}

}  // namespace

TEST(PosePath, MovedCopyStaysSimilarAndEndsExact) {
  TriMesh a = make_shape("u-capsule", 8);
  TriMesh b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.3, Vec3(0.2, 1, 0.4).normalized()).toRotationMatrix();
  for (Vec3& p : b.V) p = 3.0 * (R * p) + Vec3(5, -2, 1);
  const PoseTransform ta = pca_pose(a.V, a.F), tb = pca_pose(b.V, b.F);
  const PosePath path = make_pose_path(ta, tb, {}, {});
  std::vector<Vec3> f;
  path.frame(a.V, b.V, 0.0, f);
  EXPECT_EQ(f, a.V);
  path.frame(a.V, b.V, 1.0, f);
  EXPECT_EQ(f, b.V);
  path.frame(a.V, b.V, 0.5, f);
  EXPECT_LT(similarity_defect(a.V, f), 1e-6);
  // Eq. (7) in input coordinates is not a similarity here: the test above can tell them apart.
  interpolate(a.V, b.V, 0.5, f);
  EXPECT_GT(similarity_defect(a.V, f), 1e-2);
}

TEST(PosePath, FeaturesTurnTheSourceFrame) {
  TriMesh a = make_shape("icosphere", 2);
  for (Vec3& p : a.V) p = Vec3(2 * p.x(), p.y(), 0.5 * p.z());
  TriMesh b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(0, 0, 1)).toRotationMatrix();
  for (Vec3& p : b.V) p = R * p;
  std::vector<Vec3> fa, fb;
  for (int i : {0, 5, 17, 40}) {
    fa.push_back(a.V[i]);
    fb.push_back(b.V[i]);
  }
  const PosePath path = make_pose_path(pca_pose(a.V, a.F), pca_pose(b.V, b.F), fa, fb);
  std::vector<Vec3> f;
  path.frame(a.V, b.V, 0.25, f);
  EXPECT_LT(similarity_defect(a.V, f), 1e-6);
}

// Without features the common frame comes from the PCA frames, which may disagree (here the target's is
// turned by a further 90 degrees, as a PCA axis sign or order can flip on a different shape): the frames
// then turn the shape through itself. Fitted to the whole correspondence, the rotation puts the moved copy
// onto itself in the common frame, and the middle frames are similar to it again.
TEST(PosePath, CorrespondenceRotationPutsAMovedCopyOntoItselfWherePcaFramesDisagree) {
  const TriMesh a = make_shape("u-capsule", 8);
  TriMesh b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.3, Vec3(0.2, 1, 0.4).normalized()).toRotationMatrix();
  for (Vec3& p : b.V) p = 3.0 * (R * p) + Vec3(5, -2, 1);
  PoseTransform tb = pca_pose(b.V, b.F);
  tb.R = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix() * tb.R;
  const PosePath pca = make_pose_path(pca_pose(a.V, a.F), tb, {}, {});
  const PosePath fit = fit_common_rotation(pca, a.V, b.V, a.F);
  double before = 0.0, after = 0.0;
  for (size_t i = 0; i < a.V.size(); ++i) {
    before = std::max(before, (pca.common_source(a.V[i]) - pca.common_target(b.V[i])).norm());
    after = std::max(after, (fit.common_source(a.V[i]) - fit.common_target(b.V[i])).norm());
  }
  EXPECT_GT(before, 0.1);
  EXPECT_LT(after, 1e-9);
  std::vector<Vec3> f;
  fit.frame(a.V, b.V, 0.5, f);
  EXPECT_LT(similarity_defect(a.V, f), 1e-6);
  pca.frame(a.V, b.V, 0.5, f);
  EXPECT_GT(similarity_defect(a.V, f), 1e-2);
}
