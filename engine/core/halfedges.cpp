#include "engine/core/halfedges.hpp"

#include <string>

#include "engine/core/error.hpp"

namespace mm {

Halfedges build_halfedges(const std::vector<Tri>& F, int32_t num_vertices) {
  const int32_t nh = static_cast<int32_t>(3 * F.size());
  Halfedges he;
  he.F = &F;
  he.twin.assign(nh, -1);
  he.out.assign(num_vertices, -1);

  // Outgoing halfedges per vertex, CSR, with their end vertices beside them: the searches below then
  // read two short contiguous runs per halfedge instead of a face each.
  std::vector<int32_t> start(num_vertices + 1, 0);
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i) ++start[t[i] + 1];
  for (int32_t v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  std::vector<int32_t> fill(start.begin(), start.end() - 1), outgoing(nh), dest(nh);
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t k = fill[he.from(h)]++;
    outgoing[k] = h;
    dest[k] = he.to(h);
  }

  for (int32_t h = 0; h < nh; ++h) {
    const int32_t a = he.from(h), b = he.to(h);
    int found = 0;
    for (int32_t k = start[b]; k < start[b + 1]; ++k)
      if (dest[k] == a) {
        he.twin[h] = outgoing[k];
        ++found;
      }
    int same = 0;
    for (int32_t k = start[a]; k < start[a + 1]; ++k) same += dest[k] == b;
    if (found > 1 || same > 1)
      throw Error("edge (" + std::to_string(a) + ", " + std::to_string(b) +
                  ") is non-manifold or inconsistently oriented");
  }
  // Prefer, for boundary vertices, the outgoing halfedge whose clockwise neighbour is missing.
  for (int32_t h = 0; h < nh; ++h) {
    const int32_t v = he.from(h);
    if (he.out[v] < 0 || he.twin[h] < 0) he.out[v] = h;
  }
  return he;
}

VertexRings build_vertex_rings(const Halfedges& he, int32_t num_vertices) {
  VertexRings r;
  r.offset.assign(num_vertices + 1, 0);
  r.nbr.reserve(he.num_halfedges());
  for (int32_t v = 0; v < num_vertices; ++v) {
    const int32_t h0 = he.out[v];
    if (h0 >= 0) {
      int32_t h = h0;
      do {
        r.nbr.push_back(he.to(h));
        h = he.ccw(h);
      } while (h >= 0 && h != h0);
      if (h < 0) throw Error("vertex " + std::to_string(v) + " is on a boundary");
    }
    r.offset[v + 1] = static_cast<int32_t>(r.nbr.size());
  }
  return r;
}

}  // namespace mm
