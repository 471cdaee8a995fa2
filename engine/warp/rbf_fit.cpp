// Paper 3.4, eq. (2)-(4): dense RBF interpolation system, solved with full-pivot LU (see rbf_fit.hpp).
#include "engine/warp/rbf_fit.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <sstream>

#include "engine/core/error.hpp"

namespace mm {

namespace {

// True when the controls span 3D affinely: the smallest singular value of the centred controls is over 1% of
// the largest (nearer to one plane the linear polynomial would be ill-conditioned and swing wildly).
bool affinely_full(const std::vector<Vec3>& c) {
  if (c.size() < 4) return false;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : c) mean += p;
  mean /= static_cast<double>(c.size());
  Eigen::MatrixXd X(c.size(), 3);
  for (size_t i = 0; i < c.size(); ++i) X.row(i) = (c[i] - mean).transpose();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(X).singularValues();
  return sv[2] > 1e-2 * sv[0];
}

}  // namespace

void rbf_fit(const std::vector<Vec3>& c, const std::vector<Vec3>& d, RbfField& f, int degree) {
  const int n = static_cast<int>(c.size());
  const int np = degree >= 1 && affinely_full(c) ? 4 : 1;  // polynomial terms: [1 x y z] or [1]
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + np, n + np);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n + np, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) M(i, j) = rbf_phi((c[i] - c[j]).norm() / f.radius);
    M(i, n) = M(n, i) = 1.0;
    for (int k = 1; k < np; ++k) M(i, n + k) = M(n + k, i) = c[i][k - 1];
    rhs.row(i) = d[i].transpose();
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  const Eigen::MatrixXd X = lu.solve(rhs);
  const double res = (M * X - rhs).norm(), scale = rhs.norm() + 1e-300;
  if (!lu.isInvertible() || !(res <= 1e-8 * scale + 1e-14)) {
    std::ostringstream s;
    s << "RBF fit: singular system for " << n << " control points (radius " << f.radius
      << "): two controls coincide or nearly so (relative residual " << res / scale << ")";
    throw SingularFit(s.str());
  }
  f.centers = c;
  f.alpha.resize(n);
  for (int i = 0; i < n; ++i) f.alpha[i] = X.row(i).transpose();
  f.a0 = X.row(n).transpose();
  f.A.setZero();
  f.linear = np == 4;
  if (np == 4)
    for (int k = 0; k < 3; ++k) f.A.col(k) = X.row(n + 1 + k).transpose();  // A p = sum_k p_k a_k
  rbf_build_cells(f);
}

}  // namespace mm
