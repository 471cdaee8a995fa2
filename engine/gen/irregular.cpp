// Irregular connectivity by random edge flips (Lawson-style flip on a static halfedge array, kept up to
// date in place) followed by a small random tangential jitter of every vertex.
// Invariant: a flip is applied only if both endpoints keep degree >= 3, the new edge does not exist yet
// (so the mesh stays a closed 2-manifold simplicial surface), the two faces are within ~20 degrees of
// flat before and after, and the new faces are well shaped; a jitter is applied only if every incident
// face keeps its normal within ~25 degrees and stays well shaped. Deterministic for a given seed.
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/gen/shapes.hpp"

namespace mm {

namespace {

struct SplitMix {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

Vec3 normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

// 4 sqrt(3) area / sum of squared edges: 1 for an equilateral triangle, 0 for a degenerate one.
double quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double s = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return s > 0 ? 2.0 * std::sqrt(3.0) * normal(a, b, c).norm() / s : 0.0;
}

double cosine(const Vec3& u, const Vec3& v) {
  const double d = u.norm() * v.norm();
  return d > 0 ? u.dot(v) / d : -1.0;
}

constexpr double kFlat = 0.94, kMinQuality = 0.15, kJitterCos = 0.9;

}  // namespace

TriMesh make_irregular(const TriMesh& mesh, uint64_t seed) {
  TriMesh out = mesh;
  const int32_t nv = out.num_vertices();
  Halfedges he = build_halfedges(out.F, nv);
  for (int32_t h = 0; h < he.num_halfedges(); ++h)
    if (he.twin[h] < 0) throw InputError("make_irregular: the mesh is open (halfedge " + std::to_string(h) + ")");
  for (int32_t v = 0; v < nv; ++v)
    if (he.out[v] < 0) throw InputError("make_irregular: vertex " + std::to_string(v) + " is unreferenced");
  std::vector<int32_t> deg(nv, 0);
  for (const Tri& t : out.F)
    for (int32_t v : t) ++deg[v];
  std::vector<Tri>& F = out.F;
  const std::vector<Vec3>& V = out.V;
  SplitMix rng{seed};

  const int32_t nh = he.num_halfedges();
  for (int32_t attempt = 0; attempt < nh; ++attempt) {
    const int32_t h = static_cast<int32_t>(rng.next() % uint64_t(nh)), g = he.twin[h];
    const int32_t f0 = h / 3, f1 = g / 3;
    const int32_t a = he.from(h), b = he.to(h), c = F[f0][(h % 3 + 2) % 3], d = F[f1][(g % 3 + 2) % 3];
    if (deg[a] <= 3 || deg[b] <= 3 || c == d) continue;
    bool exists = false;
    const int32_t h0 = he.out[c];
    int32_t k = h0;
    do {
      exists |= he.to(k) == d;
      k = he.ccw(k);
    } while (k != h0);
    if (exists) continue;
    const Vec3 n0 = normal(V[a], V[b], V[c]), n1 = normal(V[b], V[a], V[d]), m = n0 + n1;
    const Vec3 m0 = normal(V[c], V[a], V[d]), m1 = normal(V[d], V[b], V[c]);
    if (cosine(n0, n1) < kFlat || cosine(m0, m1) < kFlat || cosine(m0, m) < kFlat || cosine(m1, m) < kFlat)
      continue;
    if (quality(V[c], V[a], V[d]) < kMinQuality || quality(V[d], V[b], V[c]) < kMinQuality) continue;
    const int32_t t_bc = he.twin[Halfedges::next(h)], t_ca = he.twin[Halfedges::prev(h)];
    const int32_t t_ad = he.twin[Halfedges::next(g)], t_db = he.twin[Halfedges::prev(g)];
    F[f0] = {c, a, d};
    F[f1] = {d, b, c};
    const int32_t e0 = 3 * f0, e1 = 3 * f1;
    const int32_t pairs[5][2] = {{e0, t_ca}, {e0 + 1, t_ad}, {e0 + 2, e1 + 2}, {e1, t_db}, {e1 + 1, t_bc}};
    for (const auto& p : pairs) {
      he.twin[p[0]] = p[1];
      he.twin[p[1]] = p[0];
    }
    he.out[a] = e0 + 1;
    he.out[b] = e1 + 1;
    he.out[c] = e0;
    he.out[d] = e1;
    --deg[a], --deg[b], ++deg[c], ++deg[d];
  }

  // Tangential jitter, vertex by vertex, up to 15% of the shortest incident edge.
  std::vector<Vec3>& P = out.V;
  for (int32_t v = 0; v < nv; ++v) {
    const int32_t h0 = he.out[v];
    Vec3 nrm = Vec3::Zero();
    double shortest = 1e300;
    int32_t h = h0;
    do {
      nrm += normal(P[v], P[he.to(h)], P[he.to(Halfedges::next(h))]);
      shortest = std::min(shortest, (P[he.to(h)] - P[v]).norm());
      h = he.ccw(h);
    } while (h != h0);
    const double u1 = 2.0 * rng.uniform() - 1.0, u2 = 2.0 * rng.uniform() - 1.0;
    if (nrm.squaredNorm() == 0.0) continue;
    const Vec3 t1 = nrm.unitOrthogonal(), t2 = nrm.normalized().cross(t1);
    const Vec3 p = P[v] + 0.15 * shortest * (u1 * t1 + u2 * t2);
    bool ok = true;
    h = h0;
    do {
      const Vec3 &x = P[he.to(h)], &y = P[he.to(Halfedges::next(h))];
      ok &= cosine(normal(p, x, y), normal(P[v], x, y)) >= kJitterCos && quality(p, x, y) >= kMinQuality;
      h = he.ccw(h);
    } while (h != h0);
    if (ok) P[v] = p;
  }
  return out;
}

}  // namespace mm
