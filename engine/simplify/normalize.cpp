// Paper 3.1: PCA pose normalization [Jolliffe 2002], computed on the surface (not on the vertex cloud),
// so the result does not depend on how the surface is sampled by vertices.
//
// Centroid c = area-weighted mean of the triangles' centroids (the surface's centre of mass).
// Covariance C = (1/A) sum_t int_t (x-c)(x-c)^T dA, integrated exactly per triangle:
//   int_t x x^T dA = A_t/12 (a a^T + b b^T + c c^T + s s^T), s = a+b+c.
// Axes: eigenvectors of C by decreasing eigenvalue become the rows of R (onto x, y, z).
// Sign rule (deterministic, invariant under rigid motion and uniform scale of the input):
//   for axes 0 and 1, the third moment m3 = int (e.(x-c))^3 dA (exact per triangle:
//   A_t/10 * h3(u1,u2,u3), h3 the complete homogeneous symmetric polynomial of degree 3 of the vertex
//   coordinates u_i along e) is made non-negative. When |m3| <= 1e-9 * sigma^3 * A (a symmetric
//   shape: no invariant sign exists), the eigenvector's largest-magnitude component (first one on a tie)
//   is made positive instead. Axis 2 is then R0 x R1, so det R = +1.
// Scale: the farthest vertex from c lands at distance 1.
// Invariant: apply() maps the mesh into the unit ball with its centroid at the origin; invert(apply(p)) = p.
#include "engine/simplify/normalize.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "engine/core/error.hpp"

namespace mm {

PoseTransform pca_pose(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  if (V.empty() || F.empty()) throw Error("pca_pose: empty mesh");
  double area = 0;
  Vec3 c = Vec3::Zero();
  const Vec3 o = V[F[0][0]];  // local origin for accuracy
  for (const Tri& t : F) {
    const Vec3 a = V[t[0]] - o, b = V[t[1]] - o, d = V[t[2]] - o;
    const double A = 0.5 * (b - a).cross(d - a).norm();
    area += A;
    c += A * (a + b + d) / 3.0;
  }
  if (!(area > 0)) throw Error("pca_pose: mesh has zero surface area");
  c /= area;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const Tri& t : F) {
    const Vec3 a = V[t[0]] - o - c, b = V[t[1]] - o - c, d = V[t[2]] - o - c;
    const double A = 0.5 * (b - a).cross(d - a).norm();
    const Vec3 s = a + b + d;
    M += (A / 12.0) * (a * a.transpose() + b * b.transpose() + d * d.transpose() + s * s.transpose());
  }
  M /= area;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  PoseTransform T;
  T.center = c + o;
  for (int i = 0; i < 2; ++i) {
    Vec3 e = eig.eigenvectors().col(2 - i);
    double m3 = 0;
    for (const Tri& t : F) {
      const double u1 = e.dot(V[t[0]] - T.center), u2 = e.dot(V[t[1]] - T.center),
                   u3 = e.dot(V[t[2]] - T.center);
      const double A = 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
      const double h3 = u1 * u1 * u1 + u2 * u2 * u2 + u3 * u3 * u3 +
                        u1 * u1 * (u2 + u3) + u2 * u2 * (u1 + u3) + u3 * u3 * (u1 + u2) + u1 * u2 * u3;
      m3 += A / 10.0 * h3;
    }
    const double sigma = std::sqrt(std::max(eig.eigenvalues()[2 - i], 0.0));
    bool flip = m3 < 0;
    if (std::abs(m3) <= 1e-9 * sigma * sigma * sigma * area) {
      int big = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(e[k]) > std::abs(e[big])) big = k;
      flip = e[big] < 0;
    }
    if (flip) e = -e;
    T.R.row(i) = e.transpose();
  }
  T.R.row(2) = T.R.row(0).cross(T.R.row(1));
  double far = 0;
  for (const Vec3& p : V) far = std::max(far, (T.R * (p - T.center)).squaredNorm());
  T.scale = 1.0 / std::sqrt(far);
  return T;
}

void apply_pose(const PoseTransform& T, std::vector<Vec3>& V) {
  for (Vec3& p : V) p = T.apply(p);
}

}  // namespace mm
