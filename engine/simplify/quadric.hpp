// Garland-Heckbert error quadrics ("Surface Simplification Using Quadric Error Metrics", 1997), shared by
// the QEM simplification of paper 3.2 (engine/simplify/simplify.cpp) and the two-ended simplification
// of the overlay metamesh (engine/metamesh/simplify_two_ended.cpp).
#pragma once
#include "engine/core/mesh.hpp"

namespace mm {

// Q(x) = x^T A x + 2 b.x + c with A symmetric: a = (A00, A01, A02, A11, A12, A22).
struct alignas(16) Quadric {
  double a[6] = {0, 0, 0, 0, 0, 0};
  double b[3] = {0, 0, 0};
  double c = 0;

  void add(const Quadric& q) {
    for (int i = 0; i < 6; ++i) a[i] += q.a[i];
    for (int i = 0; i < 3; ++i) b[i] += q.b[i];
    c += q.c;
  }
  double eval(const Vec3& x) const {
    const double ax = a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
    const double ay = a[1] * x[0] + a[3] * x[1] + a[4] * x[2];
    const double az = a[2] * x[0] + a[4] * x[1] + a[5] * x[2];
    return x[0] * ax + x[1] * ay + x[2] * az + 2 * (b[0] * x[0] + b[1] * x[1] + b[2] * x[2]) + c;
  }
};

// The area-weighted plane quadric of triangle (p0, p1, p2); adds its area to `area`.
inline Quadric plane_quadric(const Vec3& p0, const Vec3& p1, const Vec3& p2, double& area) {
  Vec3 n = (p1 - p0).cross(p2 - p0);
  const double len = n.norm();
  Quadric q;
  if (len == 0) return q;
  const double w = 0.5 * len;  // area weight
  area += w;
  n /= len;
  const double d = -n.dot(p0);
  q.a[0] = w * n[0] * n[0], q.a[1] = w * n[0] * n[1], q.a[2] = w * n[0] * n[2];
  q.a[3] = w * n[1] * n[1], q.a[4] = w * n[1] * n[2], q.a[5] = w * n[2] * n[2];
  q.b[0] = w * n[0] * d, q.b[1] = w * n[1] * d, q.b[2] = w * n[2] * d;
  q.c = w * d * d;
  return q;
}

}  // namespace mm
