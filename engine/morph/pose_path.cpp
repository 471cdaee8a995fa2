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

PosePath fit_common_rotation(PosePath p, const std::vector<Vec3>& P0, const std::vector<Vec3>& P1,
                             const std::vector<Tri>& F) {
  const size_t n = P0.size();
  std::vector<Vec3> a(n), b(n);
  for (size_t i = 0; i < n; ++i) {
    a[i] = p.src.apply(P0[i]);
    b[i] = p.tgt.apply(P1[i]);
  }
  std::vector<double> w(n, 0.0);  // vertex weights: the areas around the vertex at both ends, normalized
  for (const Tri& f : F) {
    const double area = (a[f[1]] - a[f[0]]).cross(a[f[2]] - a[f[0]]).norm() +
                        (b[f[1]] - b[f[0]]).cross(b[f[2]] - b[f[0]]).norm();
    for (int32_t v : f) w[v] += area;
  }
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    ca += w[i] * a[i];
    cb += w[i] * b[i];
    sum += w[i];
  }
  if (!(sum > 0.0) || !std::isfinite(sum)) return p;
  ca /= sum;
  cb /= sum;
  for (size_t i = 0; i < n; ++i) {
    a[i] = std::sqrt(w[i]) * (a[i] - ca);
    b[i] = std::sqrt(w[i]) * (b[i] - cb);
  }
  p.Q = kabsch_rotation(a, b);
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
