// Paper 3.1 PCA normalization: invariance under rigid motion and uniform scale, exact inversion, and the
// normalized frame's defining properties (centroid at the origin, diagonal covariance, unit radius).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/core/error.hpp"
#include "engine/simplify/normalize.hpp"
#include "tests/simplify_util.hpp"

using namespace mm;

namespace {

std::vector<Vec3> normalized(const TriMesh& m) {
  std::vector<Vec3> V = m.V;
  apply_pose(pca_pose(m.V, m.F), V);
  return V;
}

}  // namespace

TEST(Normalize, InvariantUnderRotationScaleTranslation) {
  const TriMesh m = test::make_blob(3);
  const std::vector<Vec3> base = normalized(m);
  const Eigen::Matrix3d rots[3] = {
      Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix(),
      Eigen::AngleAxisd(2.9, Vec3(-1, 0.5, 0.2).normalized()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI, Vec3(0, 0, 1)).toRotationMatrix()};
  const double scales[3] = {3.5, 0.01, 120.0};
  for (int i = 0; i < 3; ++i) {
    TriMesh moved = m;
    for (Vec3& p : moved.V) p = scales[i] * (rots[i] * p) + Vec3(10, -4, 2.5 * i);
    const std::vector<Vec3> V = normalized(moved);
    double worst = 0;
    for (size_t v = 0; v < V.size(); ++v) worst = std::max(worst, (V[v] - base[v]).norm());
    EXPECT_LT(worst, 1e-9) << "transform " << i;
  }
}

TEST(Normalize, FrameProperties) {
  const TriMesh m = test::make_blob(3);
  const PoseTransform T = pca_pose(m.V, m.F);
  EXPECT_NEAR(T.R.determinant(), 1.0, 1e-12);
  EXPECT_LT((T.R * T.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  std::vector<Vec3> V = m.V;
  apply_pose(T, V);
  double far = 0;
  for (const Vec3& p : V) far = std::max(far, p.norm());
  EXPECT_NEAR(far, 1.0, 1e-12);
  // Area-weighted centroid at the origin; covariance diagonal, decreasing; m3 >= 0 on x and y.
  double area = 0;
  Vec3 c = Vec3::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  Vec3 m3 = Vec3::Zero();
  for (const Tri& t : m.F) {
    const Vec3 &a = V[t[0]], &b = V[t[1]], &d = V[t[2]];
    const double A = 0.5 * (b - a).cross(d - a).norm();
    area += A;
    c += A * (a + b + d) / 3;
    // Sampled per face at its 3 edge midpoints (exact for quadratics): covariance check.
    const Vec3 q[3] = {0.5 * (a + b), 0.5 * (b + d), 0.5 * (d + a)};
    for (const Vec3& p : q) {
      C += A / 3 * p * p.transpose();
      m3 += A / 3 * p.cwiseProduct(p).cwiseProduct(p);
    }
  }
  EXPECT_LT((c / area).norm(), 1e-12);
  C /= area;
  EXPECT_LT(std::abs(C(0, 1)) + std::abs(C(0, 2)) + std::abs(C(1, 2)), 1e-12);
  EXPECT_GT(C(0, 0), C(1, 1));
  EXPECT_GT(C(1, 1), C(2, 2));
  EXPECT_GT(m3[0], 0);  // midpoint rule is not exact for cubics; the blob's skewness is far from 0
  EXPECT_GT(m3[1], 0);
}

TEST(Normalize, InvertUndoesApply) {
  const TriMesh m = test::make_blob(2);
  const PoseTransform T = pca_pose(m.V, m.F);
  for (const Vec3& p : m.V) EXPECT_LT((T.invert(T.apply(p)) - p).norm(), 1e-12 * (1 + p.norm()));
}

TEST(Normalize, RejectsEmptyAndZeroArea) {
  EXPECT_THROW(pca_pose({}, {}), Error);
  EXPECT_THROW(pca_pose({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}, {{0, 1, 2}}), Error);
}
