// The exact overlay of two spherical embeddings; see overlay.hpp. Steps: locate every vertex of each
// embedding in the other (Embree rays confirmed exactly, kernels/locate.hpp) and classify it exactly
// (inside a face, inside an edge, at a vertex); trace every edge of each through the other
// (kernels/arc_trace.hpp); number the nodes and chain them along every edge; triangulate the cells
// (overlay_cells.cpp); place every node by central projection.
#include "engine/metamesh/overlay.hpp"

#include <algorithm>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/core/timer.hpp"
#include "engine/metamesh/overlay_graph.hpp"
#include "kernels/locate.hpp"
#include "kernels/predicates.hpp"

namespace mm {
namespace {

double det3(const Vec3& a, const Vec3& b, const Vec3& c) { return a.dot(b.cross(c)); }

// The point of mesh3d at sphere location loc (eq. (6) with the central-projection barycentrics).
Vec3 at(const Location& loc, const TriMesh& mesh3d) {
  const Tri& t = mesh3d.F[loc.face];
  return loc.b[0] * mesh3d.V[t[0]] + loc.b[1] * mesh3d.V[t[1]] + loc.b[2] * mesh3d.V[t[2]];
}

// Chains of the source edges (crossings numbered in their order), then of the target edges, whose
// crossings are found again by their source edge among those already numbered on that target edge.
void build_chains(OverlayGraph& g, const ArcEvents& ea, const ArcEvents& eb) {
  const ArcMesh &A = *g.A, &B = *g.B;
  const int32_t na = A.num_edges(), nb = B.num_edges();
  g.chain_a_offset.resize(na + 1);
  g.chain_a.clear();
  g.chain_a.reserve(ea.code.size() + 2 * static_cast<size_t>(na));
  for (int32_t a = 0; a < na; ++a) {
    g.chain_a_offset[a] = static_cast<int64_t>(g.chain_a.size());
    g.chain_a.push_back(A.ends[a][0]);
    for (int64_t k = ea.offset[a]; k < ea.offset[a + 1]; ++k) {
      const int32_t c = ea.code[k];
      if (c & 1) {
        g.chain_a.push_back(g.node_of_b[c >> 1]);
      } else {
        const int32_t id = static_cast<int32_t>(g.crossing_edges.size());
        g.crossing_edges.push_back({a, c >> 1});
        g.crossing_at.push_back({static_cast<int32_t>(g.chain_a.size() - g.chain_a_offset[a]), -1});
        g.chain_a.push_back(g.first_crossing + id);
      }
    }
    g.chain_a.push_back(A.ends[a][1]);
  }
  g.chain_a_offset[na] = static_cast<int64_t>(g.chain_a.size());
  const int32_t nc = static_cast<int32_t>(g.crossing_edges.size());
  g.num_nodes = g.first_crossing + nc;

  // The crossings of each target edge (CSR by target edge), to find them again from the other side.
  std::vector<int32_t> start(nb + 1, 0), by_b(nc);
  for (const auto& e : g.crossing_edges) ++start[e[1] + 1];
  for (int32_t b = 0; b < nb; ++b) start[b + 1] += start[b];
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t c = 0; c < nc; ++c) by_b[fill[g.crossing_edges[c][1]]++] = c;
  }
  g.chain_b_offset.resize(nb + 1);
  g.chain_b.clear();
  g.chain_b.reserve(eb.code.size() + 2 * static_cast<size_t>(nb));
  for (int32_t b = 0; b < nb; ++b) {
    g.chain_b_offset[b] = static_cast<int64_t>(g.chain_b.size());
    g.chain_b.push_back(g.node_of_b[B.ends[b][0]]);
    int32_t found = 0;
    for (int64_t k = eb.offset[b]; k < eb.offset[b + 1]; ++k) {
      const int32_t c = eb.code[k];
      if (c & 1) {
        g.chain_b.push_back(c >> 1);  // a source vertex inside the target edge
        continue;
      }
      int32_t id = -1;
      for (int32_t m = start[b]; m < start[b + 1]; ++m)
        if (g.crossing_edges[by_b[m]][0] == (c >> 1)) id = by_b[m];
      if (id < 0 || g.crossing_at[id][1] >= 0)
        throw Error("overlay: target edge " + std::to_string(b) + " crosses source edge " + std::to_string(c >> 1) +
                    " on one side of the trace only (inconsistent predicates)");
      g.crossing_at[id][1] = static_cast<int32_t>(g.chain_b.size() - g.chain_b_offset[b]);
      g.chain_b.push_back(g.first_crossing + id);
      ++found;
    }
    if (found != start[b + 1] - start[b])
      throw Error("overlay: target edge " + std::to_string(b) + " has " + std::to_string(start[b + 1] - start[b]) +
                  " crossings from the source side and " + std::to_string(found) + " from its own");
    g.chain_b.push_back(g.node_of_b[B.ends[b][1]]);
  }
  g.chain_b_offset[nb] = static_cast<int64_t>(g.chain_b.size());
}

}  // namespace

Overlay build_overlay(const TriMesh& source3d, const std::vector<Vec3>& S_src, const TriMesh& target3d,
                      const std::vector<Vec3>& S_tgt, const Exec& exec) {
  if (S_src.size() != source3d.V.size() || S_tgt.size() != target3d.V.size())
    throw Error("build_overlay: " + std::to_string(S_src.size()) + " and " + std::to_string(S_tgt.size()) +
                " sphere positions for inputs of " + std::to_string(source3d.V.size()) + " and " +
                std::to_string(target3d.V.size()) + " vertices");
  const Timer total;
  Timer t;
  Overlay o;
  OverlayReport& r = o.report;
  const int32_t na = source3d.num_vertices(), nb = target3d.num_vertices();
  r.source_vertices = na;
  r.target_vertices = nb;

  // Where each vertex lies in the other embedding (the locators validate both embeddings).
  const SphereLocator loc_a(S_src, source3d.F), loc_b(S_tgt, target3d.F);
  std::vector<Location> la, lb;
  mm::parallel_invoke(exec, [&] { locate(loc_b, S_src, la, exec); }, [&] { locate(loc_a, S_tgt, lb, exec); });
  const ArcMesh A = make_arc_mesh(S_src, source3d.F), B = make_arc_mesh(S_tgt, target3d.F);
  OverlayGraph g;
  g.A = &A;
  g.B = &B;
  g.a_in_b.resize(na);
  g.b_in_a.resize(nb);
  mm::for_range(exec, int32_t{0}, na, 4096, [&](int32_t lo, int32_t hi) {
    for (int32_t i = lo; i < hi; ++i) g.a_in_b[i] = classify(B, S_src[i], la[i].face);
  });
  mm::for_range(exec, int32_t{0}, nb, 4096, [&](int32_t lo, int32_t hi) {
    for (int32_t j = lo; j < hi; ++j) g.b_in_a[j] = classify(A, S_tgt[j], lb[j].face);
  });
  g.node_of_b.resize(nb);
  int32_t next = na;
  for (int32_t j = 0; j < nb; ++j) {
    const Where& w = g.b_in_a[j];
    if (w.kind == Where::Vertex) {
      if (g.a_in_b[w.id].kind != Where::Vertex || g.a_in_b[w.id].id != j)
        throw Error("overlay: target vertex " + std::to_string(j) + " is at source vertex " + std::to_string(w.id) +
                    " but not the other way round (inconsistent predicates)");
      g.node_of_b[j] = w.id;
      ++r.coincident_vertices;
    } else {
      g.node_of_b[j] = next++;
      r.vertices_on_edges += w.kind == Where::Edge;
    }
  }
  for (const Where& w : g.a_in_b) r.vertices_on_edges += w.kind == Where::Edge;
  g.first_crossing = next;
  r.seconds_locate = t.seconds();

  t.reset();
  ArcEvents ea, eb;
  trace_arcs(B, S_src, A.ends, g.a_in_b, ea, exec);
  trace_arcs(A, S_tgt, B.ends, g.b_in_a, eb, exec);
  build_chains(g, ea, eb);
  r.crossings = static_cast<int64_t>(g.crossing_edges.size());
  r.seconds_trace = t.seconds();

  t.reset();
  const int32_t n = g.num_nodes;
  o.S.resize(n);
  o.source_pos.resize(n);
  o.target_pos.resize(n);
  o.source_vertex.assign(n, -1);
  o.target_vertex.assign(n, -1);
  mm::for_range(exec, int32_t{0}, na, 4096, [&](int32_t lo, int32_t hi) {
    for (int32_t i = lo; i < hi; ++i) {
      o.S[i] = S_src[i];
      o.source_pos[i] = source3d.V[i];
      o.target_pos[i] = at(la[i], target3d);
      o.source_vertex[i] = i;
    }
  });
  mm::for_range(exec, int32_t{0}, nb, 4096, [&](int32_t lo, int32_t hi) {
    for (int32_t j = lo; j < hi; ++j) {
      const int32_t v = g.node_of_b[j];
      o.target_vertex[v] = j;
      if (v < na) continue;
      o.S[v] = S_tgt[j];
      o.source_pos[v] = at(lb[j], source3d);
      o.target_pos[v] = target3d.V[j];
    }
  });
  // A crossing of source arc (u, v) and target arc (p, q) is at lambda on the chord uv where its plane
  // meets the plane of pq, and at mu on the chord pq: the central projections onto both faces.
  mm::for_range(exec, int32_t{0}, static_cast<int32_t>(r.crossings), 4096, [&](int32_t lo, int32_t hi) {
    for (int32_t c = lo; c < hi; ++c) {
      const auto [ea_, eb_] = g.crossing_edges[c];
      const int32_t a0 = A.ends[ea_][0], a1 = A.ends[ea_][1], b0 = B.ends[eb_][0], b1 = B.ends[eb_][1];
      const Vec3 &u = S_src[a0], &v = S_src[a1], &p = S_tgt[b0], &q = S_tgt[b1];
      const double du = det3(p, q, u), dv = det3(p, q, v), dp = det3(u, v, p), dq = det3(u, v, q);
      const double lambda = std::clamp(du / (du - dv), 0.0, 1.0), mu = std::clamp(dp / (dp - dq), 0.0, 1.0);
      const int32_t node = g.first_crossing + c;
      o.S[node] = snap_to_sphere((1 - lambda) * u + lambda * v);
      o.source_pos[node] = (1 - lambda) * source3d.V[a0] + lambda * source3d.V[a1];
      o.target_pos[node] = (1 - mu) * target3d.V[b0] + mu * target3d.V[b1];
    }
  });
  o.F = overlay_cells(g, o.S, exec);
  r.seconds_cells = t.seconds();
  r.vertices = n;
  r.faces = static_cast<int64_t>(o.F.size());
  r.seconds_total = total.seconds();
  return o;
}

void validate(const Overlay& o, const Exec& exec) {
  const size_t n = o.S.size();
  if (o.source_pos.size() != n || o.target_pos.size() != n || o.source_vertex.size() != n ||
      o.target_vertex.size() != n)
    throw Error("overlay: per-vertex arrays of different sizes");
  for (size_t f = 0; f < o.F.size(); ++f)
    for (int32_t v : o.F[f])
      if (v < 0 || static_cast<size_t>(v) >= n)
        throw Error("overlay: face " + std::to_string(f) + " has vertex " + std::to_string(v) + " out of range");
  for (size_t v = 0; v < n; ++v)
    if (!o.source_pos[v].allFinite() || !o.target_pos[v].allFinite())
      throw Error("overlay: vertex " + std::to_string(v) + " has a non-finite position");
  if (2 * static_cast<int64_t>(n) - 4 != static_cast<int64_t>(o.F.size()))
    throw Error("overlay: " + std::to_string(n) + " vertices and " + std::to_string(o.F.size()) +
                " faces: not a closed genus-0 triangulation");
  const Halfedges he = build_halfedges(o.F, static_cast<int32_t>(n));  // throws on a non-manifold edge
  for (size_t h = 0; h < he.twin.size(); ++h)
    if (he.twin[h] < 0) throw Error("overlay: open at an edge of face " + std::to_string(h / 3));
  const SphereValidity s = validate_sphere_embedding(o.S, o.F, exec);
  if (!s.ok()) throw Error("overlay: invalid spherical embedding: " + s.summary());
}

}  // namespace mm
