// Relaxation of a warped embedding with pinned vertices (see relax_pinned.hpp).
#include "engine/warp/relax_pinned.hpp"

#include "engine/core/halfedges.hpp"
#include "kernels/relax.hpp"

namespace mm {

int64_t relax_pinned(std::vector<Vec3>& S, const std::vector<Vec3>& V3, const std::vector<Tri>& F,
                     const std::vector<int32_t>& pinned, int32_t sweeps, const Exec& exec) {
  if (sweeps <= 0) return 0;
  const int32_t nv = static_cast<int32_t>(S.size());
  const VertexRings R = build_vertex_rings(build_halfedges(F, nv), nv);
  std::vector<uint8_t> pin(nv, 0);
  for (int32_t v : pinned) pin[v] = 1;
  RelaxGraph g;
  g.offset.push_back(0);
  for (int32_t v = 0; v < nv; ++v) {
    if (pin[v]) continue;
    g.verts.push_back(v);
    g.nbr.insert(g.nbr.end(), R.nbr.begin() + R.offset[v], R.nbr.begin() + R.offset[v + 1]);
    g.offset.push_back(static_cast<int32_t>(g.nbr.size()));
  }
  std::vector<int32_t> row_of(nv);
  color_relax_graph(g, row_of);
  RelaxParams p;
  p.sweeps = sweeps;
  p.target = RelaxTarget::Area;
  p.V3 = &V3;
  return relax_sphere(S, g, p, exec);
}

}  // namespace mm
