// Flip + smooth + project refinement, see refine.hpp.
#include "engine/gen/refine.hpp"

#include <algorithm>

#include "engine/gen/flip.hpp"

namespace mm {

namespace {
constexpr double kFlat = 0.94, kKeepNormal = 0.9, kGoodEnough = 0.3;
}  // namespace

void refine_on_surface(TriMesh& mesh, const Implicit& fn, int passes) {
  FlipMesh fm = make_flip_mesh(mesh.F, mesh.num_vertices(), "refine_on_surface");
  const Halfedges& he = fm.he;
  std::vector<Vec3>& P = mesh.V;
  const int32_t nh = he.num_halfedges();
  for (int pass = 0; pass < passes; ++pass) {
    for (int32_t h = 0; h < nh; ++h) {
      if (!flip_is_legal(fm, h)) continue;
      const Quad q = flip_quad(fm, h);
      const Vec3 &a = P[q.a], &b = P[q.b], &c = P[q.c], &d = P[q.d];
      const double before = std::min(tri_quality(a, b, c), tri_quality(b, a, d));
      const double after = std::min(tri_quality(c, a, d), tri_quality(d, b, c));
      if (after <= 1.05 * before) continue;
      const Vec3 n0 = tri_normal(a, b, c), n1 = tri_normal(b, a, d), m = n0 + n1;
      const Vec3 m0 = tri_normal(c, a, d), m1 = tri_normal(d, b, c);
      if (cosine(n0, n1) < kFlat || cosine(m0, m) < kFlat || cosine(m1, m) < kFlat) continue;
      flip_edge(fm, h);
    }
    for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
      const int32_t h0 = he.out[v];
      Vec3 centroid = Vec3::Zero(), nrm = Vec3::Zero();
      double worst = 1.0, edge = 0.0;
      int n = 0;
      int32_t h = h0;
      do {
        const Vec3 &x = P[he.to(h)], &y = P[he.to(Halfedges::next(h))];
        centroid += x;
        nrm += tri_normal(P[v], x, y);
        worst = std::min(worst, tri_quality(P[v], x, y));
        edge += (x - P[v]).norm();
        ++n;
        h = he.ccw(h);
      } while (h != h0);
      if (nrm.squaredNorm() == 0.0) continue;
      nrm.normalize();
      Vec3 step = centroid / n - P[v];
      step -= step.dot(nrm) * nrm;
      Vec3 p = P[v] + 0.5 * step;
      // One Newton step towards the zero set along the (central-difference) gradient.
      const double eps = 1e-3 * edge / n, f = fn.value(p);
      Vec3 g;
      for (int k = 0; k < 3; ++k) {
        Vec3 e = Vec3::Zero();
        e[k] = eps;
        g[k] = (fn.value(p + e) - fn.value(p - e)) / (2.0 * eps);
      }
      if (g.squaredNorm() > 1e-6) p -= f / g.squaredNorm() * g;
      bool ok = true;
      double new_worst = 1.0;
      h = h0;
      do {
        const Vec3 &x = P[he.to(h)], &y = P[he.to(Halfedges::next(h))];
        ok &= cosine(tri_normal(p, x, y), tri_normal(P[v], x, y)) >= kKeepNormal;
        new_worst = std::min(new_worst, tri_quality(p, x, y));
        h = he.ccw(h);
      } while (h != h0);
      if (ok && new_worst >= std::min(worst, kGoodEnough)) P[v] = p;
    }
  }
}

}  // namespace mm
