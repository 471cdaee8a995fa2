// Exact orientation predicates, Shewchuk 1997: floating-point filter, then the determinant as an exact
// sum of products (two_product), whose sign is decided by a compensated sum with an error bound, or,
// for (nearly) exact zeros, by an expansion. An expansion is a sum of doubles, non-overlapping and
// increasing in magnitude; its sign is the sign of its most significant non-zero component.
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

// Adds x into expansion e[0..n) in place (grow-expansion with zero elimination); returns the new length
// (at most n + 1).
inline int grow(double* e, int n, double x) {
  double q = x;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    double s, err;
    two_sum(q, e[i], s, err);
    if (err != 0.0) e[k++] = err;
    q = s;
  }
  if (q != 0.0) e[k++] = q;
  return k;
}

inline int sign_of(const double* e, int n) {
  for (int i = n - 1; i >= 0; --i)
    if (e[i] != 0.0) return e[i] > 0.0 ? 1 : -1;
  return 0;
}

// Appends the exact product s*a*b*c (s = +1 or -1) as 4 terms (none when a factor is zero).
inline int add_triple(double* t, int n, double s, double a, double b, double c) {
  if (a == 0.0 || b == 0.0 || c == 0.0) return n;
  double p, q;
  two_product(a, b, p, q);
  two_product(p, c, t[n], t[n + 1]);
  two_product(q, c, t[n + 2], t[n + 3]);
  for (int i = n; i < n + 4; ++i) t[i] *= s;
  return n + 4;
}

// Appends det[a b c] exactly as 24 terms.
inline int add_det(double* t, int n, const double* a, const double* b, const double* c) {
  n = add_triple(t, n, +1, a[0], b[1], c[2]);
  n = add_triple(t, n, -1, a[0], b[2], c[1]);
  n = add_triple(t, n, +1, a[1], b[2], c[0]);
  n = add_triple(t, n, -1, a[1], b[0], c[2]);
  n = add_triple(t, n, +1, a[2], b[0], c[1]);
  n = add_triple(t, n, -1, a[2], b[1], c[0]);
  return n;
}

// Sign of the exact sum of t[0..n) (n <= 192), in linear passes: first Sum2 (Ogita, Rump & Oishi,
// "Accurate sum and dot product", 2005: cascaded two_sum with the errors summed; |result - sum| <=
// u |sum| + gamma_{n-1}^2 sum |t_i|, Prop. 4.5), whose sign is the exact one when |result| exceeds the
// second term (taken with a margin: 1.1 (n u)^2 times the computed sum of magnitudes). That decides all
// but (nearly) exact zeros. Those are distilled: each pass replaces the terms by the two_sum cascade's
// errors and its sum, which add up to the same value exactly, until the sum outweighs all the errors (or
// everything is zero); after a few passes, an expansion decides.
inline int sign_of_sum(double* t, int n) {
  double s = 0.0, c = 0.0, mag = 0.0;
  for (int i = 0; i < n; ++i) {
    double e;
    two_sum(s, t[i], s, e);
    c += e;
    mag += std::abs(t[i]);
  }
  const double r = s + c, u = 0x1p-53 * n, bound = 1.1 * u * u * mag;
  if (r > bound) return 1;
  if (-r > bound) return -1;
  for (int pass = 0; pass < 6; ++pass) {
    int m = 0;  // one cascade, zeros dropped; t[m - 1] holds the sum
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      double e;
      two_sum(sum, t[i], sum, e);
      if (e != 0.0) t[m++] = e;
    }
    double rest = 0.0;
    for (int i = 0; i < m; ++i) rest += std::abs(t[i]);
    if (rest == 0.0 || std::abs(sum) > rest * (1.0 + 0x1p-50 * (m + 1))) return sum > 0.0 ? 1 : (sum < 0.0 ? -1 : 0);
    t[m++] = sum;
    n = m;
  }
  double e[193];
  int m = 0;
  for (int i = 0; i < n; ++i) m = grow(e, m, t[i]);
  return sign_of(e, m);
}

// Relative error bound of the double evaluation of a 3x3 determinant against its permanent.
constexpr double kDetBound = 1.2e-15;

}  // namespace

int orient_sphere_exact(const Vec3& a, const Vec3& b, const Vec3& c) {
  double t[24];
  return sign_of_sum(t, add_det(t, 0, a.data(), b.data(), c.data()));
}

int orient2d_exact(double ax, double ay, double bx, double by, double cx, double cy) {
  // (a - c) x (b - c) with each difference split exactly into hi + lo: 8 exact products, 16 terms.
  double d[4][2];
  two_sum(ax, -cx, d[0][0], d[0][1]);
  two_sum(by, -cy, d[1][0], d[1][1]);
  two_sum(ay, -cy, d[2][0], d[2][1]);
  two_sum(bx, -cx, d[3][0], d[3][1]);
  double t[16];
  int n = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {  // products with a zero tail add nothing (differences are often exact)
      if (d[0][i] != 0.0 && d[1][j] != 0.0) {
        two_product(d[0][i], d[1][j], t[n], t[n + 1]);
        n += 2;
      }
      if (d[2][i] != 0.0 && d[3][j] != 0.0) {
        two_product(-d[2][i], d[3][j], t[n], t[n + 1]);
        n += 2;
      }
    }
  return sign_of_sum(t, n);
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
  // A determinant with an all-zero row adds nothing (the differences are often exact: Sterbenz).
  bool zero[3];
  for (int r = 0; r < 3; ++r) zero[r] = lo[r][0] == 0.0 && lo[r][1] == 0.0 && lo[r][2] == 0.0;
  double t[8 * 24];
  int n = 0;
  for (int m = 0; m < 8; ++m)
    if (!((m & 1) && zero[0]) && !((m & 2) && zero[1]) && !((m & 4) && zero[2]))
      n = add_det(t, n, (m & 1) ? lo[0] : hi[0], (m & 2) ? lo[1] : hi[1], (m & 4) ? lo[2] : hi[2]);
  return sign_of_sum(t, n);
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
