#include "engine/morph/pose_path.hpp"

#include <cmath>

#include "engine/warp/align.hpp"

namespace mm {

PosePath make_pose_path(const PoseTransform& src, const PoseTransform& tgt, const std::vector<Vec3>& src_points,
                        const std::vector<Vec3>& tgt_points) {
  PosePath p{src, tgt, Eigen::Matrix3d::Identity()};
  if (src_points.size() >= 3 && src_points.size() == tgt_points.size()) {
    std::vector<Vec3> a, b;
    for (size_t i = 0; i < src_points.size(); ++i) {
      a.push_back(src.apply(src_points[i]));
      b.push_back(tgt.apply(tgt_points[i]));
    }
    p.Q = kabsch_rotation(a, b);
  }
  return p;
}

PosePath::Placement PosePath::placement(double t) const {
  // From the source's pose (M0 = R_s^T Q^T) to the target's: rotation by slerp, scale geometrically,
  // centre linearly.
  const Eigen::Quaterniond q0(Eigen::Matrix3d(src.R.transpose() * Q.transpose()));
  const Eigen::Quaterniond q1(Eigen::Matrix3d(tgt.R.transpose()));
  return {q0.slerp(t, q1).toRotationMatrix(), std::pow(src.scale, 1.0 - t) * std::pow(tgt.scale, t),
          (1.0 - t) * src.center + t * tgt.center};
}

void PosePath::frame(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, double t,
                     std::vector<Vec3>& out) const {
  out.resize(P0.size());
  if (t == 0.0) {
    out = P0;
    return;
  }
  if (t == 1.0) {
    out = P1;
    return;
  }
  const Placement at = placement(t);
  for (size_t i = 0; i < P0.size(); ++i)
    out[i] = at.place((1.0 - t) * common_source(P0[i]) + t * common_target(P1[i]));
}

}  // namespace mm
