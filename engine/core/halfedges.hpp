// Static halfedge connectivity of an oriented triangle mesh (pmp / geometry-central style, flat arrays).
// Halfedge h = 3*f + i runs from F[f][i] to F[f][(i+1)%3]; twin[h] is the opposite halfedge (-1 on a
// boundary). Around a vertex, twin[prev(h)] is the next outgoing halfedge counter-clockwise.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

struct Halfedges {
  const std::vector<Tri>* F = nullptr;
  std::vector<int32_t> twin;  // size 3*|F|
  std::vector<int32_t> out;   // one outgoing halfedge per vertex, -1 for an unreferenced vertex;
                              // on a boundary vertex, a boundary halfedge (the most clockwise one)

  static int32_t face(int32_t h) { return h / 3; }
  static int32_t next(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int32_t prev(int32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  int32_t from(int32_t h) const { return (*F)[h / 3][h % 3]; }
  int32_t to(int32_t h) const { return (*F)[h / 3][(h % 3 + 1) % 3]; }
  // Next outgoing halfedge of from(h), counter-clockwise; -1 when a boundary is hit.
  int32_t ccw(int32_t h) const { return twin[prev(h)]; }
  int32_t num_halfedges() const { return static_cast<int32_t>(twin.size()); }
};

// Builds the connectivity. Throws mm::Error if an edge is used by more than two faces, or twice in the
// same direction (inconsistent orientation). The caller validates inputs first for precise messages.
Halfedges build_halfedges(const std::vector<Tri>& F, int32_t num_vertices);

// Vertex one-rings in counter-clockwise order, compressed (CSR): the neighbours of v are
// nbr[offset[v] .. offset[v+1]). Requires a closed mesh.
struct VertexRings {
  std::vector<int32_t> offset;  // size |V|+1
  std::vector<int32_t> nbr;

  int32_t degree(int32_t v) const { return offset[v + 1] - offset[v]; }
};

VertexRings build_vertex_rings(const Halfedges& he, int32_t num_vertices);

}  // namespace mm
