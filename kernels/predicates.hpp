// Exact orientation predicates (adaptive: a floating-point filter, then exact expansion arithmetic
// after Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates",
// 1997). Every validity decision of the sphere map, the warp and the metamesh goes through these.
//
// Exactness holds for finite inputs whose triple products neither overflow nor underflow; points on the
// unit sphere stored through snap_to_sphere() satisfy this (coordinates are 0 or >= 1e-90 in magnitude).
#pragma once
#include "engine/core/mesh.hpp"

namespace mm {

// Sign (+1, 0, -1) of det[a b c] = a . (b x c). For unit vectors a, b, c: +1 when the spherical
// triangle (a, b, c) is counter-clockwise seen from outside the sphere.
int orient_sphere(const Vec3& a, const Vec3& b, const Vec3& c);

// Sign of det[a-d, b-d, c-d]: +1 when d lies on the side opposite to the normal (b-a) x (c-a) of
// triangle (a, b, c). A closed, outward-oriented mesh is star-shaped about d when every face gives +1.
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Sign of (a - c) x (b - c) for points of the plane: +1 when (a, b, c) is counter-clockwise. Inline
// filter (Shewchuk's orient2d bound (3 + 16u) u, taken as 4e-16), then orient2d_exact.
int orient2d_exact(double ax, double ay, double bx, double by, double cx, double cy);
inline int orient2d(double ax, double ay, double bx, double by, double cx, double cy) {
  const double l = (ax - cx) * (by - cy), r = (ay - cy) * (bx - cx);
  const double det = l - r, bound = 4e-16 * ((l < 0 ? -l : l) + (r < 0 ? -r : r));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient2d_exact(ax, ay, bx, by, cx, cy);
}

// Exact sign computations, exposed for tests of the filter (same results as the functions above).
int orient_sphere_exact(const Vec3& a, const Vec3& b, const Vec3& c);
int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// p / |p|, with coordinates below 1e-90 in magnitude flushed to 0 so that the predicates stay exact.
Vec3 snap_to_sphere(const Vec3& p);

}  // namespace mm
