// Exact intersection tests of closed triangles and segments in 3D, by orientation predicates only
// (kernels/predicates.hpp; the plane-side rejection of Guigue & Devillers, "Fast and robust triangle-
// triangle overlap test using orientation predicates", 2003), and the face rule of CGAL's
// Polygon_mesh_processing::self_intersections (CGAL 5.5, self_intersections.h, do_faces_intersect).
//
// Every decision is exact: no epsilon, no constructed point. Coplanar configurations are decided in the
// projection that CGAL's coplanar_orientation uses (the first of xy, yz, xz in which the reference
// triangle is not collinear), which is one-to-one on the plane.
#pragma once
#include "engine/core/mesh.hpp"

namespace mm {

// a, b, c collinear (the cross product (b - a) x (c - a) is exactly zero; coincident points included).
bool collinear(const Vec3& a, const Vec3& b, const Vec3& c);

// The closed triangle (a, b, c), not collinear, meets the closed segment (p, q), p != q.
bool triangle_segment_intersect(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, const Vec3& q);

// The closed triangles t and u, neither collinear, have a common point.
bool triangles_intersect(const Vec3 (&t)[3], const Vec3 (&u)[3]);

// CGAL's rule for two distinct faces f, g of a mesh, neither collinear (indices into V):
// - sharing an edge (two vertex indices): they intersect only when all four corners are coplanar and the
//   two opposite corners lie on the same side of the shared edge (folded flat onto each other);
// - sharing one vertex index: when the edge of either opposite the shared vertex meets the other face;
// - otherwise: when the closed triangles meet (touching at a point counts).
// Faces sharing all three indices are taken as sharing their first edge.
bool faces_intersect(const Vec3* V, const Tri& f, const Tri& g);

}  // namespace mm
