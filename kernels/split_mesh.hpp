// Paper 3.3.3 support: dynamic halfedge connectivity that vertex splits update in place (flat arrays,
// preallocated for the final face count: a split appends two faces, or writes them to given slots, and
// never allocates).
// Invariant: after every split the arrays describe a closed, consistently oriented 2-manifold; halfedge
// h = 3*f + i runs from F[f][i] to F[f][(i+1)%3], twin[h] is its opposite, out[v] is one outgoing
// halfedge of v (-1 while v is not in the mesh), and twin[prev(h)] is the next outgoing one CCW.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct SplitMesh {
  std::vector<Tri> F;
  std::vector<int32_t> twin;
  std::vector<int32_t> out;

  static int32_t next(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int32_t prev(int32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  int32_t from(int32_t h) const { return F[h / 3][h % 3]; }
  int32_t to(int32_t h) const { return F[h / 3][(h % 3 + 1) % 3]; }
  int32_t ccw(int32_t h) const { return twin[prev(h)]; }
};

// Builds the structure from a closed mesh's faces over `num_vertices` vertex slots (unreferenced slots
// get out = -1), reserving room for `final_faces` faces. Throws mm::Error when the faces are not a
// closed, consistently oriented 2-manifold.
SplitMesh make_split_mesh(const std::vector<Tri>& F, int32_t num_vertices, size_t final_faces);

// Vertex split undoing an edge collapse (CollapseRecord convention): r (not in the mesh) is inserted
// with ring k, y[0..j): the faces (k, y_m, y_m+1) become (r, y_m, y_m+1) and the faces (r, k, y_1) and
// (r, y_j, k) are appended. Requires j >= 2 and those faces of k to exist (a faithful replay).
void split_vertex(SplitMesh& m, int32_t r, int32_t k, const int32_t* y, int32_t j);

// The same with the two new faces written to slots `face` and `face + 1` of F (and their halfedges'
// twins), which the caller has sized: splits of disjoint footprints can then run side by side, each
// with the slots of its place in the replay. Touches only the faces around k and the two new ones.
void split_vertex(SplitMesh& m, int32_t r, int32_t k, const int32_t* y, int32_t j, int32_t face);

// CCW one-rings of the vertices in `verts` (CSR, rows in the order of `verts`).
void split_mesh_rings(const SplitMesh& m, const std::vector<int32_t>& verts, std::vector<int32_t>& offset,
                      std::vector<int32_t>& nbr);

// The same under exec: on the parallel path the degrees side by side, then the rows side by side into
// their places (the same arrays).
void split_mesh_rings(const SplitMesh& m, const std::vector<int32_t>& verts, std::vector<int32_t>& offset,
                      std::vector<int32_t>& nbr, const Exec& exec);

}  // namespace mm
