// Conformalized mean curvature flow, see flatten_conformal.hpp. Cotangent weights are clamped at 0 (an
// obtuse pair of angles would make the stiffness indefinite); the mass is the barycentric lumped area.
#include "engine/sphere/flatten_conformal.hpp"

#include <algorithm>

namespace mm {

ConformalFlow::ConformalFlow(const std::vector<Vec3>& V, const std::vector<Tri>& F) : F_(&F) {
  const int n = static_cast<int>(V.size());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(12 * F.size());
  for (const Tri& f : F)
    for (int i = 0; i < 3; ++i) {
      const int a = f[i], b = f[(i + 1) % 3], c = f[(i + 2) % 3];
      const Vec3 u = V[b] - V[a], v = V[c] - V[a];
      const double s = u.cross(v).norm();
      const double w = s > 0.0 ? std::max(0.0, 0.5 * u.dot(v) / s) : 0.0;  // half cot of the angle at a
      t.emplace_back(b, c, -w);
      t.emplace_back(c, b, -w);
      t.emplace_back(b, b, w);
      t.emplace_back(c, c, w);
    }
  L_.resize(n, n);
  L_.setFromTriplets(t.begin(), t.end());
  X_.resize(n, 3);
  B_.resize(n, 3);
}

bool ConformalFlow::step(std::vector<Vec3>& V, double delta) {
  const int n = static_cast<int>(V.size());
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(n);
  for (const Tri& f : *F_) {
    const double a = (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]).norm() / 6.0;
    for (int32_t v : f) mass[v] += a;
  }
  Eigen::SparseMatrix<double> A = delta * L_;
  for (int v = 0; v < n; ++v) {
    A.coeffRef(v, v) += mass[v];
    B_.row(v) = mass[v] * V[v].transpose();
  }
  solver_.compute(A);
  if (solver_.info() != Eigen::Success) return false;
  X_ = solver_.solve(B_);
  for (int v = 0; v < n; ++v) V[v] = X_.row(v).transpose();
  return true;
}

}  // namespace mm
