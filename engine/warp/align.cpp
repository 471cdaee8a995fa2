// Paper 3.4: conformal (Moebius + Kabsch) alignment of the source sphere onto the target by the feature
// pairs (see align.hpp).
#include "engine/warp/align.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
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

// On |x| = 1: (1 - |a|^2) (x - a) / |x - a|^2 - a, which has norm 1.
Vec3 moebius_map(const Vec3& a, const Vec3& x) {
  if (a.isZero()) return x;
  const Vec3 d = x - a;
  return (1.0 - a.squaredNorm()) / d.squaredNorm() * d - a;
}

namespace {

double fit_error(const Vec3& a, const std::vector<Vec3>& from, const std::vector<Vec3>& to, Eigen::Matrix3d& R) {
  std::vector<Vec3> m(from.size());
  for (size_t i = 0; i < from.size(); ++i) m[i] = moebius_map(a, from[i]);
  R = kabsch_rotation(m, to);
  double e = 0.0;
  for (size_t i = 0; i < m.size(); ++i) e += (R * m[i] - to[i]).squaredNorm();
  return e;
}

double rms(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return a.empty() ? 0.0 : std::sqrt(s / a.size());
}

// S mapped by R M_a and snapped; false (out untouched) if the result is not a valid embedding.
bool map_valid(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Vec3& a, const Eigen::Matrix3d& R,
               const Exec& exec, std::vector<Vec3>& out, std::string& why) {
  std::vector<Vec3> mapped(S.size());
  for (size_t i = 0; i < S.size(); ++i) mapped[i] = snap_to_sphere(R * moebius_map(a, S[i]));
  const SphereValidity v = validate_sphere_embedding(mapped, F, exec);
  if (!v.ok()) {
    why = v.summary();
    return false;
  }
  out.swap(mapped);
  return true;
}

}  // namespace

// Nelder-Mead from a = 0 (simplex steps 0.1, at most 400 iterations): deterministic, and 3 parameters
// with a cheap objective need nothing better.
Vec3 fit_moebius(const std::vector<Vec3>& from, const std::vector<Vec3>& to, double max_norm) {
  Eigen::Matrix3d R;
  auto f = [&](const Vec3& a) { return a.norm() > max_norm ? HUGE_VAL : fit_error(a, from, to, R); };
  std::array<Vec3, 4> x = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0, 0, 0.1)};
  std::array<double, 4> y;
  for (int i = 0; i < 4; ++i) y[i] = f(x[i]);
  std::array<int, 4> o = {0, 1, 2, 3};
  for (int it = 0; it < 400; ++it) {
    std::sort(o.begin(), o.end(), [&](int i, int j) { return y[i] < y[j] || (y[i] == y[j] && i < j); });
    if (y[o[3]] - y[o[0]] < 1e-14) break;
    const Vec3 c = (x[o[0]] + x[o[1]] + x[o[2]]) / 3.0;
    const Vec3 r = 2.0 * c - x[o[3]];
    const double fr = f(r);
    if (fr < y[o[0]]) {
      const Vec3 e = 3.0 * c - 2.0 * x[o[3]];
      const double fe = f(e);
      x[o[3]] = fe < fr ? e : r;
      y[o[3]] = std::min(fe, fr);
    } else if (fr < y[o[2]]) {
      x[o[3]] = r, y[o[3]] = fr;
    } else {
      const Vec3 k = 0.5 * (c + x[o[3]]);
      const double fk = f(k);
      if (fk < y[o[3]]) {
        x[o[3]] = k, y[o[3]] = fk;
      } else {
        for (int i = 1; i < 4; ++i) x[o[i]] = 0.5 * (x[o[0]] + x[o[i]]), y[o[i]] = f(x[o[i]]);
      }
    }
  }
  std::sort(o.begin(), o.end(), [&](int i, int j) { return y[i] < y[j] || (y[i] == y[j] && i < j); });
  return y[o[0]] < f(Vec3::Zero()) ? x[o[0]] : Vec3::Zero();
}

AlignReport align_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src,
                             const std::vector<Vec3>& S_tgt, const std::vector<FeaturePair>& pairs,
                             double max_moebius, const Exec& exec) {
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
  Vec3 a = max_moebius > 0.0 && pairs.size() >= 4 ? fit_moebius(from, to, max_moebius) : Vec3::Zero();
  Eigen::Matrix3d R;
  fit_error(a, from, to, R);
  std::string why;
  if (!map_valid(S_src, F_src, a, R, exec, S_src, why)) {
    if (a.isZero()) {
      rep.note = "rotation not applied: rounding broke validity (" + why + ")";
      return rep;
    }
    rep.note = "Moebius part not applied: it broke validity (" + why + ")";
    a.setZero();
    fit_error(a, from, to, R);
    if (!map_valid(S_src, F_src, a, R, exec, S_src, why)) {
      rep.note += "; rotation not applied either (" + why + ")";
      return rep;
    }
  }
  for (Vec3& p : from) p = snap_to_sphere(R * moebius_map(a, p));
  rep.applied = true;
  rep.rotation = R;
  rep.moebius = a;
  rep.zoom = (1.0 + a.norm()) / (1.0 - a.norm());
  rep.angle = std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
  rep.rms_after = rms(from, to);
  return rep;
}

}  // namespace mm
