#include "engine/morph/rigidity.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "engine/core/parallel.hpp"

namespace mm {

RigidityError rigidity_error(const std::vector<Vec3>& P0, const std::vector<Vec3>& P, const std::vector<Tri>& F,
                             const Exec& exec) {
  const int64_t m = static_cast<int64_t>(F.size());
  std::vector<double> err(m, -1.0), area(m, 0.0);  // err < 0: not measured
  mm::for_range(exec, int64_t(0), m, 4096, [&](int64_t lo, int64_t hi) {
    for (int64_t f = lo; f < hi; ++f) {
      const Tri& t = F[f];
      const Vec3 e0 = P0[t[1]] - P0[t[0]], e1 = P0[t[2]] - P0[t[0]];
      const Vec3 d0 = P[t[1]] - P[t[0]], d1 = P[t[2]] - P[t[0]];
      const Vec3 n0 = e0.cross(e1), n = d0.cross(d1);
      const double a0 = n0.norm(), a = n.norm();
      if (!(a0 > 0.0 && a > 0.0)) continue;
      Eigen::Matrix3d A, B;
      A << e0, e1, n0 / std::sqrt(a0);
      B << d0, d1, n / std::sqrt(a);
      const Eigen::Matrix3d J = B * A.inverse();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(J.transpose() * J, Eigen::EigenvaluesOnly);
      const Vec3 l = eig.eigenvalues();  // increasing
      const double s3 = std::sqrt(std::max(0.0, l[0])) * (J.determinant() < 0.0 ? -1.0 : 1.0);
      const double s2 = std::sqrt(std::max(0.0, l[1])), s1 = std::sqrt(std::max(0.0, l[2]));
      err[f] = std::sqrt((s1 - 1) * (s1 - 1) + (s2 - 1) * (s2 - 1) + (s3 - 1) * (s3 - 1));
      area[f] = a0;
    }
  });
  RigidityError r;
  double sum = 0.0, weight = 0.0;
  for (int64_t f = 0; f < m; ++f) {
    if (err[f] < 0.0) continue;
    ++r.faces;
    sum += area[f] * err[f];
    weight += area[f];
    r.max = std::max(r.max, err[f]);
  }
  r.mean = weight > 0.0 ? sum / weight : 0.0;
  return r;
}

}  // namespace mm
