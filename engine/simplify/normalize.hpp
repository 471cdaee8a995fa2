// Paper section 3.1: PCA pose normalization.
// Area-weighted centroid to the origin, principal axes onto x, y, z (largest variance on x), scaled so
// the mesh fits in the unit sphere. The transform is kept so results map back to input coordinates.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// normalized = scale * R * (p - center); R is a proper rotation (det +1).
struct PoseTransform {
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double scale = 1.0;

  Vec3 apply(const Vec3& p) const { return scale * (R * (p - center)); }
  Vec3 invert(const Vec3& q) const { return R.transpose() * (q / scale) + center; }
};

// Computes the transform of mesh (V, F). Axis-sign rule: see normalize.cpp.
PoseTransform pca_pose(const std::vector<Vec3>& V, const std::vector<Tri>& F);

// Applies T to every position in place.
void apply_pose(const PoseTransform& T, std::vector<Vec3>& V);

}  // namespace mm
