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

// Exact sign computations, exposed for tests of the filter (same results as the functions above).
int orient_sphere_exact(const Vec3& a, const Vec3& b, const Vec3& c);
int orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// p / |p|, with coordinates below 1e-90 in magnitude flushed to 0 so that the predicates stay exact.
Vec3 snap_to_sphere(const Vec3& p);

}  // namespace mm
