// Lawson edge flip on a static halfedge array, see flip.hpp.
#include "engine/gen/flip.hpp"

#include <string>

#include "engine/core/error.hpp"

namespace mm {

FlipMesh make_flip_mesh(std::vector<Tri>& F, int32_t num_vertices, const std::string& what) {
  FlipMesh m;
  m.F = &F;
  m.he = build_halfedges(F, num_vertices);
  for (int32_t h = 0; h < m.he.num_halfedges(); ++h)
    if (m.he.twin[h] < 0) throw InputError(what + ": the mesh is open (halfedge " + std::to_string(h) + ")");
  for (int32_t v = 0; v < num_vertices; ++v)
    if (m.he.out[v] < 0) throw InputError(what + ": vertex " + std::to_string(v) + " is unreferenced");
  if (build_vertex_rings(m.he, num_vertices).nbr.size() != m.he.twin.size())
    throw InputError(what + ": a vertex joins several fans (non-manifold)");
  m.deg.assign(num_vertices, 0);
  for (const Tri& t : F)
    for (int32_t v : t) ++m.deg[v];
  return m;
}

Quad flip_quad(const FlipMesh& m, int32_t h) {
  const int32_t g = m.he.twin[h];
  const std::vector<Tri>& F = *m.F;
  return {m.he.from(h), m.he.to(h), F[h / 3][(h % 3 + 2) % 3], F[g / 3][(g % 3 + 2) % 3]};
}

bool flip_is_legal(const FlipMesh& m, int32_t h) {
  const Quad q = flip_quad(m, h);
  if (m.deg[q.a] <= 3 || m.deg[q.b] <= 3 || q.c == q.d) return false;
  const int32_t h0 = m.he.out[q.c];
  int32_t k = h0;
  do {
    if (m.he.to(k) == q.d) return false;
    k = m.he.ccw(k);
  } while (k != h0);
  return true;
}

void flip_edge(FlipMesh& m, int32_t h) {
  const Quad q = flip_quad(m, h);
  Halfedges& he = m.he;
  const int32_t g = he.twin[h], f0 = h / 3, f1 = g / 3;
  const int32_t t_bc = he.twin[Halfedges::next(h)], t_ca = he.twin[Halfedges::prev(h)];
  const int32_t t_ad = he.twin[Halfedges::next(g)], t_db = he.twin[Halfedges::prev(g)];
  (*m.F)[f0] = {q.c, q.a, q.d};
  (*m.F)[f1] = {q.d, q.b, q.c};
  const int32_t e0 = 3 * f0, e1 = 3 * f1;
  const int32_t pairs[5][2] = {{e0, t_ca}, {e0 + 1, t_ad}, {e0 + 2, e1 + 2}, {e1, t_db}, {e1 + 1, t_bc}};
  for (const auto& p : pairs) {
    he.twin[p[0]] = p[1];
    he.twin[p[1]] = p[0];
  }
  he.out[q.a] = e0 + 1;
  he.out[q.b] = e1 + 1;
  he.out[q.c] = e0;
  he.out[q.d] = e1;
  --m.deg[q.a], --m.deg[q.b], ++m.deg[q.c], ++m.deg[q.d];
}

}  // namespace mm
