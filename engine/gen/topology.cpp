// Invariant: the checks use only exact combinatorics (halfedge twins, union-find) plus the two geometric
// thresholds documented in topology.hpp.
#include "engine/gen/topology.hpp"

#include <numeric>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"

namespace mm {

namespace {
int32_t find_root(std::vector<int32_t>& parent, int32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}
}  // namespace

std::vector<int32_t> face_components(const std::vector<Tri>& F, int32_t num_vertices, int32_t* count) {
  std::vector<int32_t> parent(num_vertices);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Tri& t : F) {
    const int32_t r0 = find_root(parent, t[0]);
    for (int i = 1; i < 3; ++i) {
      const int32_t r = find_root(parent, t[i]);
      if (r != r0) parent[r] = r0;
    }
  }
  std::vector<int32_t> id(num_vertices, -1), comp(F.size());
  int32_t n = 0;
  for (size_t f = 0; f < F.size(); ++f) {
    const int32_t r = find_root(parent, F[f][0]);
    if (id[r] < 0) id[r] = n++;
    comp[f] = id[r];
  }
  *count = n;
  return comp;
}

TriMesh keep_largest_component(const TriMesh& mesh) {
  int32_t n = 0;
  const std::vector<int32_t> comp = face_components(mesh.F, mesh.num_vertices(), &n);
  std::vector<int64_t> size(n, 0);
  for (int32_t c : comp) ++size[c];
  int32_t best = 0;
  for (int32_t c = 1; c < n; ++c)
    if (size[c] > size[best]) best = c;
  std::vector<int32_t> map(mesh.V.size(), -1);
  for (size_t f = 0; f < mesh.F.size(); ++f)
    if (comp[f] == best)
      for (int32_t v : mesh.F[f]) map[v] = 0;
  TriMesh out;
  for (size_t v = 0; v < mesh.V.size(); ++v)
    if (map[v] == 0) {
      map[v] = static_cast<int32_t>(out.V.size());
      out.V.push_back(mesh.V[v]);
    }
  for (size_t f = 0; f < mesh.F.size(); ++f)
    if (comp[f] == best) out.F.push_back({map[mesh.F[f][0]], map[mesh.F[f][1]], map[mesh.F[f][2]]});
  return out;
}

double signed_volume(const TriMesh& mesh) {
  double vol = 0.0;
  for (const Tri& t : mesh.F) vol += mesh.V[t[0]].dot(mesh.V[t[1]].cross(mesh.V[t[2]]));
  return vol / 6.0;
}

void require_closed_genus0(const TriMesh& mesh, const std::string& what) {
  const std::string at = what + ": ";
  if (mesh.F.empty()) throw Error(at + "no faces");
  const Halfedges he = build_halfedges(mesh.F, mesh.num_vertices());
  int64_t open = 0;
  for (int32_t g : he.twin) open += g < 0;
  if (open > 0) throw Error(at + std::to_string(open) + " boundary halfedges");
  int32_t n = 0;
  face_components(mesh.F, mesh.num_vertices(), &n);
  if (n != 1) throw Error(at + std::to_string(n) + " components");
  for (int32_t h : he.out)
    if (h < 0) throw Error(at + "unreferenced vertex");
  // A vertex joining several fans has a ring shorter than its outgoing halfedges.
  if (build_vertex_rings(he, mesh.num_vertices()).nbr.size() != he.twin.size())
    throw Error(at + "non-manifold vertex (several fans)");
  const int64_t chi = int64_t(mesh.V.size()) - int64_t(he.twin.size()) / 2 + int64_t(mesh.F.size());
  if (chi != 2) throw Error(at + "Euler characteristic " + std::to_string(chi) + ", not 2");
  const double d = bbox_diagonal(mesh.V), min_area = 1e-12 * d * d;
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    const Tri& t = mesh.F[f];
    const double area = 0.5 * (mesh.V[t[1]] - mesh.V[t[0]]).cross(mesh.V[t[2]] - mesh.V[t[0]]).norm();
    if (!(area > min_area)) throw Error(at + "face " + std::to_string(f) + " is degenerate");
  }
  if (!(signed_volume(mesh) > 0.0)) throw Error(at + "volume is not positive (faces inward)");
}

}  // namespace mm
