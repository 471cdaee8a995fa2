#include "engine/gen/subdivide.hpp"

#include "engine/core/halfedges.hpp"

namespace mm {

TriMesh subdivide_midpoint(const TriMesh& mesh) {
  const Halfedges he = build_halfedges(mesh.F, mesh.num_vertices());
  TriMesh out;
  out.V = mesh.V;
  out.V.reserve(mesh.V.size() + mesh.F.size() * 3 / 2 + 1);
  std::vector<int32_t> mid(he.num_halfedges(), -1);
  for (int32_t h = 0; h < he.num_halfedges(); ++h) {
    const int32_t g = he.twin[h];
    if (g >= 0 && mid[g] >= 0) {
      mid[h] = mid[g];
      continue;
    }
    mid[h] = static_cast<int32_t>(out.V.size());
    out.V.push_back(0.5 * (mesh.V[he.from(h)] + mesh.V[he.to(h)]));
  }
  out.F.reserve(mesh.F.size() * 4);
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    const Tri& t = mesh.F[f];
    const int32_t m0 = mid[3 * f], m1 = mid[3 * f + 1], m2 = mid[3 * f + 2];  // edges 01, 12, 20
    out.F.push_back({t[0], m0, m2});
    out.F.push_back({t[1], m1, m0});
    out.F.push_back({t[2], m2, m1});
    out.F.push_back({m0, m1, m2});
  }
  return out;
}

}  // namespace mm
