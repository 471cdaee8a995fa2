// Exact orientation predicates, Shewchuk 1997: floating-point filter, then exact expansions.
// An expansion is a sum of doubles, non-overlapping and increasing in magnitude; its sign is the sign
// of its most significant non-zero component.
#include "kernels/predicates.hpp"

#include <cmath>

namespace mm {
namespace {

// a + b = s + e exactly.
inline void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bv = s - a;
  const double av = s - bv;
  e = (a - av) + (b - bv);
}

// a * b = p + e exactly (fused multiply-add).
inline void two_product(double a, double b, double& p, double& e) {
  p = a * b;
  e = std::fma(a, b, -p);
}

// Adds x into expansion e[0..n) in place (grow-expansion); returns the new length (n + 1).
inline int grow(double* e, int n, double x) {
  double q = x;
  for (int i = 0; i < n; ++i) {
    double s, err;
    two_sum(q, e[i], s, err);
    e[i] = err;
    q = s;
  }
  e[n] = q;
  return n + 1;
}

inline int sign_of(const double* e, int n) {
  for (int i = n - 1; i >= 0; --i)
    if (e[i] != 0.0) return e[i] > 0.0 ? 1 : -1;
  return 0;
}

// Adds the exact product s*a*b*c (s = +1 or -1) into expansion e.
inline int add_triple(double* e, int n, double s, double a, double b, double c) {
  double p, q;
  two_product(a, b, p, q);
  double p1, e1, p2, e2;
  two_product(p, c, p1, e1);
  two_product(q, c, p2, e2);
  n = grow(e, n, s * e2);
  n = grow(e, n, s * p2);
  n = grow(e, n, s * e1);
  return grow(e, n, s * p1);
}

// Adds det[a b c] exactly into e (24 components).
inline int add_det(double* e, int n, const double* a, const double* b, const double* c) {
  n = add_triple(e, n, +1, a[0], b[1], c[2]);
  n = add_triple(e, n, -1, a[0], b[2], c[1]);
  n = add_triple(e, n, +1, a[1], b[2], c[0]);
  n = add_triple(e, n, -1, a[1], b[0], c[2]);
  n = add_triple(e, n, +1, a[2], b[0], c[1]);
  n = add_triple(e, n, -1, a[2], b[1], c[0]);
  return n;
}

// Relative error bound of the double evaluation of a 3x3 determinant against its permanent.
constexpr double kDetBound = 1.2e-15;

}  // namespace

int orient_sphere_exact(const Vec3& a, const Vec3& b, const Vec3& c) {
  double e[24];
  const int n = add_det(e, 0, a.data(), b.data(), c.data());
  return sign_of(e, n);
}

int orient_sphere(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double m1 = b[1] * c[2], m2 = b[2] * c[1];
  const double m3 = b[2] * c[0], m4 = b[0] * c[2];
  const double m5 = b[0] * c[1], m6 = b[1] * c[0];
  const double det = a[0] * (m1 - m2) + a[1] * (m3 - m4) + a[2] * (m5 - m6);
  const double perm = std::abs(a[0]) * (std::abs(m1) + std::abs(m2)) +
                      std::abs(a[1]) * (std::abs(m3) + std::abs(m4)) +
                      std::abs(a[2]) * (std::abs(m5) + std::abs(m6));
  const double bound = kDetBound * perm;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient_sphere_exact(a, b, c);
}

int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  // a-d = ah + al exactly per coordinate; det is trilinear, so it is the sum of 8 determinants.
  double hi[3][3], lo[3][3];
  const Vec3* p[3] = {&a, &b, &c};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) two_sum((*p[r])[k], -d[k], hi[r][k], lo[r][k]);
  double e[8 * 24];
  int n = 0;
  for (int m = 0; m < 8; ++m)
    n = add_det(e, n, (m & 1) ? lo[0] : hi[0], (m & 2) ? lo[1] : hi[1], (m & 4) ? lo[2] : hi[2]);
  return sign_of(e, n);
}

int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = a - d, v = b - d, w = c - d;
  const double m1 = v[1] * w[2], m2 = v[2] * w[1];
  const double m3 = v[2] * w[0], m4 = v[0] * w[2];
  const double m5 = v[0] * w[1], m6 = v[1] * w[0];
  const double det = u[0] * (m1 - m2) + u[1] * (m3 - m4) + u[2] * (m5 - m6);
  const double perm = std::abs(u[0]) * (std::abs(m1) + std::abs(m2)) +
                      std::abs(u[1]) * (std::abs(m3) + std::abs(m4)) +
                      std::abs(u[2]) * (std::abs(m5) + std::abs(m6));
  // The differences add one rounding each: Shewchuk's orient3d bound is (7 + 56u) u ~ 7.8e-16.
  const double bound = 2.0e-15 * perm;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient3d_exact(a, b, c, d);
}

Vec3 snap_to_sphere(const Vec3& p) {
  Vec3 q = p / p.norm();
  for (int k = 0; k < 3; ++k)
    if (std::abs(q[k]) < 1e-90) q[k] = 0.0;
  return q;
}

}  // namespace mm
