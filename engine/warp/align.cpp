// Paper 3.4: Kabsch rotation of the source sphere onto the target by the feature pairs (see align.hpp).
#include "engine/warp/align.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "engine/core/sphere_embedding.hpp"
#include "kernels/predicates.hpp"

namespace mm {

Eigen::Matrix3d kabsch_rotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) H += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

namespace {

double rms(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return a.empty() ? 0.0 : std::sqrt(s / a.size());
}

}  // namespace

AlignReport align_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src,
                             const std::vector<Vec3>& S_tgt, const std::vector<FeaturePair>& pairs,
                             const Exec& exec) {
  AlignReport rep;
  std::vector<Vec3> from, to;
  for (const FeaturePair& p : pairs) {
    from.push_back(S_src[p.source]);
    to.push_back(S_tgt[p.target]);
  }
  rep.rms_before = rep.rms_after = rms(from, to);
  if (pairs.size() < 2) {
    rep.note = "fewer than 2 feature pairs: rotation undetermined, PCA frames kept";
    return rep;
  }
  const Eigen::Matrix3d R = kabsch_rotation(from, to);
  std::vector<Vec3> rotated(S_src.size());
  for (size_t i = 0; i < S_src.size(); ++i) rotated[i] = snap_to_sphere(R * S_src[i]);
  const SphereValidity v = validate_sphere_embedding(rotated, F_src, exec);
  if (!v.ok()) {
    rep.note = "rotation not applied: rounding broke validity (" + v.summary() + ")";
    return rep;
  }
  S_src.swap(rotated);
  for (Vec3& p : from) p = R * p;
  rep.applied = true;
  rep.rotation = R;
  rep.angle = std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
  rep.rms_after = rms(from, to);
  return rep;
}

}  // namespace mm
