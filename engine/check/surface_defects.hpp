// Surface defects of a triangle mesh: folded edges and self-intersecting face pairs. A morph mesh is
// correct only if it is a clean surface, and a Hausdorff distance cannot tell (at t = 0 every vertex of
// the pseudo-metamesh lies on the source surface, yet many of its faces fold over their neighbours), so
// these are measured on every morph and by `metamorph info`. The hot loops are kernels/defects.hpp; the
// exact face test is kernels/tri_tri.hpp.
//
// What is counted:
// - folded edge: an edge used by exactly two faces (boundary and non-manifold edges are not interior)
//   whose two faces' unit normals, each (b - a) x (c - a) of its own corners in its own order, have a
//   dot product below dot_threshold. A face with an exactly zero cross product has no normal, and its
//   edges are not counted.
// - self-intersecting pair: CGAL's Polygon_mesh_processing::self_intersections (5.5), exactly. Two faces
//   sharing an edge (two vertex indices) count only when folded flat onto each other (coplanar, the far
//   corners on the same side of the edge); sharing one vertex index, when they meet anywhere else; and
//   otherwise when the closed triangles meet at all (touching at a point, or at coincident vertices of
//   different indices, counts). A degenerate face (its corners exactly collinear, repeated indices
//   included) counts once, as the pair (f, f), and is not tested against other faces.
// Both are exact functions of the mesh (orient3d-based), identical on the serial and the parallel path
// and for any thread count. Exactness assumes coordinates whose triple products neither overflow nor
// underflow (kernels/predicates.hpp).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// The default fold threshold: normals more than about 154 degrees apart.
constexpr double kFoldDotThreshold = -0.9;

// Interior edges whose two faces' unit normals have a dot product below dot_threshold (the surface turns
// back on itself). Throws mm::Error when a face index is out of range.
int64_t count_folded_edges(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                           double dot_threshold = kFoldDotThreshold);

// Pairs of distinct faces that intersect anywhere other than at a shared vertex or a shared edge, plus one
// pair (f, f) per degenerate face (see above). If `pairs` is given it receives the pairs (i < j, and
// (f, f) for a degenerate face f), sorted. Throws mm::Error when a face index is out of range or a
// vertex of a face is not finite.
int64_t count_self_intersections(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                                 std::vector<std::pair<int32_t, int32_t>>* pairs = nullptr);

struct SurfaceDefects {
  int64_t folded_edges = 0;
  int64_t self_intersecting_pairs = 0;
};

// Both, with the default threshold.
SurfaceDefects surface_defects(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec);

}  // namespace mm
