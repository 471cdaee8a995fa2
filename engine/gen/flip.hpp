// Edge flips on a closed, manifold triangle mesh whose halfedge array (engine/core/halfedges.hpp) is kept
// up to date in place (Lawson flip). Shared by the irregularizer and the surface refinement.
// Invariant: a legal flip keeps the mesh a closed simplicial 2-manifold with consistent orientation.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "engine/core/halfedges.hpp"

namespace mm {

struct FlipMesh {
  std::vector<Tri>* F = nullptr;
  Halfedges he;             // he.F points at *F; he.out stays valid after every flip
  std::vector<int32_t> deg;  // vertex degrees
};

// Throws mm::InputError (naming `what`) unless F is closed, manifold and references every vertex.
FlipMesh make_flip_mesh(std::vector<Tri>& F, int32_t num_vertices, const std::string& what);

// The two faces of halfedge h: (a, b, c) and (b, a, d).
struct Quad {
  int32_t a, b, c, d;
};
Quad flip_quad(const FlipMesh& m, int32_t h);

// Flipping h keeps a simplicial manifold: a and b keep degree >= 3, c != d, and edge c-d is absent.
bool flip_is_legal(const FlipMesh& m, int32_t h);

// Triangle measures for the acceptance tests of flips and vertex moves.
inline Vec3 tri_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }
// 4 sqrt(3) area / sum of squared edges: 1 for an equilateral triangle, 0 for a degenerate one.
inline double tri_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double s = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return s > 0 ? 2.0 * std::sqrt(3.0) * tri_normal(a, b, c).norm() / s : 0.0;
}
inline double cosine(const Vec3& u, const Vec3& v) {
  const double d = u.norm() * v.norm();
  return d > 0 ? u.dot(v) / d : -1.0;
}

// Replaces edge a-b by c-d: faces become (c, a, d) and (d, b, c), in the same face slots.
void flip_edge(FlipMesh& m, int32_t h);

}  // namespace mm
