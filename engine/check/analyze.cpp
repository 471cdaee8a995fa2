// Mesh statistics (see analyze.hpp for the definitions). Linear time: one pass over vertices, one over
// faces, two counting sorts of the halfedges by (low, high) endpoint, union-find over face corners (fans)
// and over vertices (components). All buffers are flat and allocated once per call.
#include "engine/check/analyze.hpp"

#include <cmath>
#include <sstream>

namespace mm {
namespace {

int32_t find_root(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Joins the sets of a and b; the smaller root wins, so the result does not depend on call order.
void unite(std::vector<int32_t>& parent, int32_t a, int32_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a < b) parent[b] = a;
  else if (b < a) parent[a] = b;
}

std::string edge_str(const std::array<int32_t, 2>& e) {
  std::ostringstream s;
  s << "(" << e[0] << ", " << e[1] << ")";
  return s.str();
}

std::string face_str(const Tri& t) {
  std::ostringstream s;
  s << "(" << t[0] << ", " << t[1] << ", " << t[2] << ")";
  return s.str();
}

std::string vec_str(const Vec3& p) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

std::string plural(int64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

void describe(const TriMesh& mesh, MeshStats& s) {
  auto& P = s.problems;
  if (s.vertices == 0) P.push_back("empty mesh: no vertices (" + plural(s.faces, "face", "faces") + ")");
  else if (s.faces == 0)
    P.push_back("not a triangle mesh: no faces (" + plural(s.vertices, "vertex", "vertices") + ")");
  if (s.nonfinite_vertices > 0)
    P.push_back("non-finite coordinates: " + plural(s.nonfinite_vertices, "vertex", "vertices") +
                ", e.g. vertex " + std::to_string(s.nonfinite_example) + " = " +
                vec_str(mesh.V[s.nonfinite_example]));
  if (s.out_of_range_faces > 0)
    P.push_back("vertex index out of range: " + plural(s.out_of_range_faces, "face", "faces") +
                ", e.g. face " + std::to_string(s.out_of_range_example) + " = " +
                face_str(mesh.F[s.out_of_range_example]) + " with " +
                plural(s.vertices, "vertex", "vertices"));
  if (s.degenerate_faces > 0)
    P.push_back("degenerate faces (repeated vertex or zero area): " + std::to_string(s.degenerate_faces) +
                ", e.g. face " + std::to_string(s.degenerate_example) + " = " +
                face_str(mesh.F[s.degenerate_example]));
  if (s.unreferenced_vertices > 0)
    s.notes.push_back(plural(s.unreferenced_vertices, "unreferenced vertex", "unreferenced vertices") +
                      " (used by no face; dropped for morphing)");
  if (s.boundary_edges > 0)
    P.push_back("open mesh: " + plural(s.boundary_edges, "boundary edge", "boundary edges") +
                ", e.g. edge " + edge_str(s.boundary_example));
  if (s.nonmanifold_edges > 0)
    P.push_back("non-manifold mesh: " + plural(s.nonmanifold_edges, "edge", "edges") +
                " shared by more than two faces, e.g. edge " + edge_str(s.nonmanifold_example) + " in " +
                std::to_string(s.nonmanifold_example_faces) + " faces");
  if (s.nonmanifold_vertices > 0)
    P.push_back("non-manifold vertices: " + std::to_string(s.nonmanifold_vertices) + ", e.g. vertex " +
                std::to_string(s.nonmanifold_vertex_example) + " is non-manifold: " +
                std::to_string(s.nonmanifold_vertex_fans) + " separate fans");
  if (s.inconsistent_edges > 0)
    P.push_back("inconsistent orientation: " + plural(s.inconsistent_edges, "edge", "edges") +
                " used twice in the same direction, e.g. edge " + edge_str(s.inconsistent_example));
  if (s.components > 1)
    P.push_back(std::to_string(s.components) + " components (a morph input must be one connected surface)");
  if (s.genus > 0)
    P.push_back("genus " + std::to_string(s.genus) + " (closed, manifold, Euler characteristic " +
                std::to_string(s.euler) + "); a morph input must have genus 0");
  const double diag = (s.bbox_max - s.bbox_min).norm();
  if (P.empty() && !(std::abs(s.volume) > kFlatVolume * diag * diag * diag)) {
    std::ostringstream v;
    v.precision(9);
    v << s.volume;
    P.push_back("encloses no volume: signed volume " + v.str() +
                " (closed and genus 0, but its faces fold onto each other, e.g. two vertices at one point)");
  }
  if (P.empty() && s.volume < 0) {
    std::ostringstream v;
    v.precision(9);
    v << s.volume;
    s.notes.push_back("inside-out: signed volume " + v.str() + " < 0 (faces oriented inward; flipped for morphing)");
  }
}

}  // namespace

MeshStats analyze_mesh(const TriMesh& mesh) {
  MeshStats s;
  const auto& V = mesh.V;
  const auto& F = mesh.F;
  const int32_t n = static_cast<int32_t>(V.size());
  const int32_t m = static_cast<int32_t>(F.size());
  s.vertices = n;
  s.faces = m;

  // Vertices: finiteness and bounding box.
  std::vector<uint8_t> finite(n, 1);
  bool any = false;
  for (int32_t v = 0; v < n; ++v) {
    if (!V[v].allFinite()) {
      finite[v] = 0;
      if (s.nonfinite_vertices++ == 0) s.nonfinite_example = v;
      continue;
    }
    s.bbox_min = any ? s.bbox_min.cwiseMin(V[v]) : V[v];
    s.bbox_max = any ? s.bbox_max.cwiseMax(V[v]) : V[v];
    any = true;
  }
  const double diag = (s.bbox_max - s.bbox_min).norm();
  const double tiny_area = 1e-30 * diag * diag;
  const Vec3 center = 0.5 * (s.bbox_min + s.bbox_max);

  // Faces: range, repeated indices, area, volume. topo[f]: the face takes part in edge topology.
  std::vector<uint8_t> referenced(n, 0), topo(m, 0);
  int64_t topo_faces = 0;
  for (int32_t f = 0; f < m; ++f) {
    const Tri& t = F[f];
    if (t[0] < 0 || t[0] >= n || t[1] < 0 || t[1] >= n || t[2] < 0 || t[2] >= n) {
      if (s.out_of_range_faces++ == 0) s.out_of_range_example = f;
      continue;
    }
    referenced[t[0]] = referenced[t[1]] = referenced[t[2]] = 1;
    const bool repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
    bool zero_area = false;
    if (finite[t[0]] && finite[t[1]] && finite[t[2]]) {
      const Vec3 a = V[t[0]] - center, b = V[t[1]] - center, c = V[t[2]] - center;
      const double area = 0.5 * (b - a).cross(c - a).norm();
      s.area += area;
      s.volume += a.dot(b.cross(c)) / 6.0;
      zero_area = area <= tiny_area;
    }
    if (repeated || zero_area)
      if (s.degenerate_faces++ == 0) s.degenerate_example = f;
    if (!repeated) {
      topo[f] = 1;
      ++topo_faces;
    }
  }
  for (int32_t v = 0; v < n; ++v) s.unreferenced_vertices += !referenced[v];

  // Halfedges h = 3f+i of topology faces, sorted by (low, high) endpoint with two stable counting sorts.
  auto lo_hi = [&](int32_t h, int32_t& lo, int32_t& hi) {
    const int32_t a = F[h / 3][h % 3], b = F[h / 3][(h % 3 + 1) % 3];
    lo = a < b ? a : b;
    hi = a < b ? b : a;
  };
  std::vector<int32_t> count(static_cast<size_t>(n) + 1), by_hi(3 * topo_faces), by_lo(3 * topo_faces);
  {
    int32_t lo, hi;
    for (int32_t f = 0; f < m; ++f)
      if (topo[f])
        for (int i = 0; i < 3; ++i) lo_hi(3 * f + i, lo, hi), ++count[hi + 1];
    for (int32_t v = 0; v < n; ++v) count[v + 1] += count[v];
    for (int32_t f = 0; f < m; ++f)
      if (topo[f])
        for (int i = 0; i < 3; ++i) lo_hi(3 * f + i, lo, hi), by_hi[count[hi]++] = 3 * f + i;
    std::fill(count.begin(), count.end(), 0);
    for (int32_t h : by_hi) lo_hi(h, lo, hi), ++count[lo + 1];
    for (int32_t v = 0; v < n; ++v) count[v + 1] += count[v];
    for (int32_t h : by_hi) lo_hi(h, lo, hi), by_lo[count[lo]++] = h;
  }

  // Edge classification; corners (h is the corner of from(h), next(h) that of to(h)) of two faces sharing
  // an edge are joined, so that each set of corners at a vertex is one fan.
  std::vector<int32_t> corner(3 * static_cast<size_t>(m));
  for (size_t c = 0; c < corner.size(); ++c) corner[c] = static_cast<int32_t>(c);
  auto next = [](int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; };
  const size_t H = by_lo.size();
  for (size_t k = 0; k < H;) {
    int32_t lo, hi, lo2, hi2;
    lo_hi(by_lo[k], lo, hi);
    size_t e = k + 1;
    while (e < H && (lo_hi(by_lo[e], lo2, hi2), lo2 == lo && hi2 == hi)) ++e;
    const int32_t uses = static_cast<int32_t>(e - k);
    ++s.edges;
    if (uses == 1) {
      if (s.boundary_edges++ == 0) s.boundary_example = {lo, hi};
    } else if (uses > 2) {
      if (s.nonmanifold_edges++ == 0) s.nonmanifold_example = {lo, hi}, s.nonmanifold_example_faces = uses;
    } else {
      const int32_t h = by_lo[k], g = by_lo[k + 1];
      const int32_t ha = F[h / 3][h % 3], ga = F[g / 3][g % 3];
      if (ha == ga) {  // same direction
        if (s.inconsistent_edges++ == 0) s.inconsistent_example = {lo, hi};
        unite(corner, h, g);
        unite(corner, next(h), next(g));
      } else {
        unite(corner, h, next(g));
        unite(corner, next(h), g);
      }
    }
    k = e;
  }

  // Fans per vertex: one root corner per fan.
  std::vector<int32_t> fans(n, 0);
  for (int32_t f = 0; f < m; ++f)
    if (topo[f])
      for (int i = 0; i < 3; ++i)
        if (find_root(corner, 3 * f + i) == 3 * f + i) ++fans[F[f][i]];
  for (int32_t v = 0; v < n; ++v)
    if (fans[v] > 1 && s.nonmanifold_vertices++ == 0)
      s.nonmanifold_vertex_example = v, s.nonmanifold_vertex_fans = fans[v];

  // Components of the referenced vertices (reusing the fan counts as the parent array).
  std::vector<int32_t>& parent = fans;
  for (int32_t v = 0; v < n; ++v) parent[v] = v;
  for (int32_t f = 0; f < m; ++f) {
    const Tri& t = F[f];
    if (t[0] < 0 || t[0] >= n || t[1] < 0 || t[1] >= n || t[2] < 0 || t[2] >= n) continue;
    unite(parent, t[0], t[1]);
    unite(parent, t[0], t[2]);
  }
  for (int32_t v = 0; v < n; ++v) s.components += referenced[v] && find_root(parent, v) == v;

  s.euler = (s.vertices - s.unreferenced_vertices) - s.edges + topo_faces;
  s.closed_manifold = topo_faces > 0 && s.boundary_edges == 0 && s.nonmanifold_edges == 0 &&
                      s.nonmanifold_vertices == 0 && s.inconsistent_edges == 0;
  if (s.closed_manifold) s.genus = (2 * s.components - s.euler) / 2;

  describe(mesh, s);
  s.valid_morph_input = s.problems.empty();
  return s;
}

}  // namespace mm
