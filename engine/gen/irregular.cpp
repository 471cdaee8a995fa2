// Irregular connectivity by random edge flips (flip.hpp) followed by a small random tangential jitter of
// every vertex.
// Invariant: a flip is applied only if it is legal (the mesh stays a closed simplicial 2-manifold), the
// two faces are within ~20 degrees of flat before and after, and the new faces are well shaped; a jitter
// is applied only if every incident face keeps its normal within ~25 degrees and stays well shaped.
// Deterministic for a given seed (own SplitMix64 generator, fixed visiting order).
#include "engine/gen/flip.hpp"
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

constexpr double kFlat = 0.94, kMinQuality = 0.15, kJitterCos = 0.9;

}  // namespace

TriMesh make_irregular(const TriMesh& mesh, uint64_t seed) {
  TriMesh out = mesh;
  FlipMesh fm = make_flip_mesh(out.F, out.num_vertices(), "make_irregular");
  const Halfedges& he = fm.he;
  std::vector<Vec3>& P = out.V;
  SplitMix rng{seed};

  const int32_t nh = he.num_halfedges();
  for (int32_t attempt = 0; attempt < nh; ++attempt) {
    const int32_t h = static_cast<int32_t>(rng.next() % uint64_t(nh));
    if (!flip_is_legal(fm, h)) continue;
    const Quad q = flip_quad(fm, h);
    const Vec3 n0 = tri_normal(P[q.a], P[q.b], P[q.c]), n1 = tri_normal(P[q.b], P[q.a], P[q.d]), m = n0 + n1;
    const Vec3 m0 = tri_normal(P[q.c], P[q.a], P[q.d]), m1 = tri_normal(P[q.d], P[q.b], P[q.c]);
    if (cosine(n0, n1) < kFlat || cosine(m0, m1) < kFlat || cosine(m0, m) < kFlat || cosine(m1, m) < kFlat)
      continue;
    if (tri_quality(P[q.c], P[q.a], P[q.d]) < kMinQuality || tri_quality(P[q.d], P[q.b], P[q.c]) < kMinQuality)
      continue;
    flip_edge(fm, h);
  }

  // Tangential jitter, vertex by vertex, up to 15% of the shortest incident edge.
  for (int32_t v = 0; v < out.num_vertices(); ++v) {
    const int32_t h0 = he.out[v];
    Vec3 nrm = Vec3::Zero();
    double shortest = 1e300;
    int32_t h = h0;
    do {
      nrm += tri_normal(P[v], P[he.to(h)], P[he.to(Halfedges::next(h))]);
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
      ok &= cosine(tri_normal(p, x, y), tri_normal(P[v], x, y)) >= kJitterCos && tri_quality(p, x, y) >= kMinQuality;
      h = he.ccw(h);
    } while (h != h0);
    if (ok) P[v] = p;
  }
  return out;
}

}  // namespace mm
