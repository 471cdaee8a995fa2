// Arc tracing through a spherical triangulation (see kernels/arc_trace.hpp): the walk of one arc and the
// serial reference loop.
#include "kernels/arc_trace.hpp"

#include <string>

#include "engine/core/error.hpp"
#include "kernels/arc_trace_walk.hpp"
#include "kernels/predicates.hpp"

namespace mm {

ArcMesh make_arc_mesh(const std::vector<Vec3>& S, const std::vector<Tri>& F) {
  ArcMesh M;
  M.S = &S;
  M.F = &F;
  const int32_t nv = static_cast<int32_t>(S.size()), nh = static_cast<int32_t>(3 * F.size());
  // Outgoing halfedges per vertex (CSR), then each edge once, from its smaller end.
  std::vector<int32_t> start(nv + 1, 0), out_h(nh);
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i) ++start[t[i] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  for (int32_t h = 0; h < nh; ++h) out_h[fill[M.from(h)]++] = h;
  M.twin.assign(nh, -1);
  M.edge.assign(nh, -1);
  M.out.assign(nv, -1);
  M.ends.reserve(nh / 2);
  for (int32_t a = 0; a < nv; ++a)
    for (int32_t k = start[a]; k < start[a + 1]; ++k) {
      const int32_t h = out_h[k], b = M.to(h);
      M.out[a] = h;
      if (b < a) continue;
      for (int32_t m = start[b]; m < start[b + 1]; ++m)
        if (M.to(out_h[m]) == a) {
          const int32_t g = out_h[m];
          M.twin[h] = g, M.twin[g] = h;
          M.edge[h] = M.edge[g] = M.num_edges();
          M.ends.push_back({a, b});
          break;
        }
    }
  for (int32_t h = 0; h < nh; ++h)
    if (M.twin[h] < 0) throw Error("make_arc_mesh: the mesh is not closed (halfedge " + std::to_string(h) + ")");
  return M;
}

Where classify(const ArcMesh& M, const Vec3& q, int32_t face) {
  const Tri& t = (*M.F)[face];
  const std::vector<Vec3>& S = *M.S;
  int zero[3], nz = 0;
  for (int i = 0; i < 3; ++i) {
    const int s = orient_sphere(S[t[i]], S[t[i == 2 ? 0 : i + 1]], q);
    if (s < 0) throw Error("classify: the point is not in face " + std::to_string(face));
    if (s == 0) zero[nz++] = i;
  }
  if (nz == 0) return {Where::Face, face};
  if (nz == 1) return {Where::Edge, 3 * face + zero[0]};
  if (nz == 3) throw Error("classify: face " + std::to_string(face) + " is degenerate");
  // Edges i and i+1 (mod 3) share corner i+1.
  const int corner = (zero[0] == 0 && zero[1] == 2) ? 0 : zero[1];
  return {Where::Vertex, t[corner]};
}

int64_t trace_arc(const ArcMesh& M, const Vec3& u, const Vec3& v, const Where& wu, const Where& wv,
                  std::vector<int32_t>* code) {
  return walk_arc(M, u, v, wu, wv, [&](int32_t c) {
    if (code) code->push_back(c);
  });
}

void trace_arcs_serial(const ArcMesh& M, const std::vector<Vec3>& P,
                       const std::vector<std::array<int32_t, 2>>& arcs, const std::vector<Where>& where,
                       ArcEvents& out) {
  out.offset.assign(arcs.size() + 1, 0);
  out.code.clear();
  for (size_t i = 0; i < arcs.size(); ++i) {
    const auto [a, b] = arcs[i];
    trace_arc(M, P[a], P[b], where[a], where[b], &out.code);
    out.offset[i + 1] = static_cast<int64_t>(out.code.size());
  }
}

}  // namespace mm
