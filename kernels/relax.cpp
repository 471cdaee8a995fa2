// Sphere relaxation with exact validity (see relax.hpp for the invariant), serial and TBB paths.
#include "kernels/relax.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "kernels/predicates.hpp"

namespace mm {

void color_relax_graph(RelaxGraph& g, std::vector<int32_t>& row_of) {
  const int32_t n = static_cast<int32_t>(g.verts.size());
  for (int32_t i = 0; i < n; ++i) row_of[g.verts[i]] = i;
  std::vector<int32_t> color(n, -1), used;  // used[c] == i: colour c taken by a neighbour of row i
  int32_t ncolors = 0;
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) {
      const int32_t c = color[row_of[g.nbr[e]]];
      if (c >= 0) used[c] = i;
    }
    int32_t c = 0;
    while (c < ncolors && used[c] == i) ++c;
    if (c == ncolors) {
      ++ncolors;
      used.push_back(-1);
    }
    color[i] = c;
  }
  g.class_offset.assign(ncolors + 1, 0);
  for (int32_t i = 0; i < n; ++i) ++g.class_offset[color[i] + 1];
  for (int32_t c = 0; c < ncolors; ++c) g.class_offset[c + 1] += g.class_offset[c];
  std::vector<int32_t> fill(g.class_offset.begin(), g.class_offset.end() - 1);
  g.order.resize(n);
  for (int32_t i = 0; i < n; ++i) g.order[fill[color[i]]++] = i;
}

namespace {

inline bool star_positive(const Vec3& x, const std::vector<Vec3>& S, const int32_t* ring, int32_t d) {
  for (int32_t i = 0; i < d; ++i)
    if (orient_sphere(x, S[ring[i]], S[ring[i + 1 == d ? 0 : i + 1]]) <= 0) return false;
  return true;
}

inline Vec3 target_of(const std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d,
                      const RelaxParams& p) {
  Vec3 t = Vec3::Zero();
  if (p.target == RelaxTarget::Uniform) {
    for (int32_t i = 0; i < d; ++i) t += S[ring[i]];
    return t;
  }
  const std::vector<Vec3>& V = *p.V3;
  const Vec3& x = S[v];
  for (int32_t i = 0; i < d; ++i) {
    const int32_t a = ring[i], b = ring[i + 1 == d ? 0 : i + 1];
    const double sph = (S[a] - x).cross(S[b] - x).norm();
    const double flat = (V[a] - V[v]).cross(V[b] - V[v]).norm();
    const double w = sph / std::max(flat, 1e-300);
    t += w * (x + S[a] + S[b]);
  }
  return t;
}

}  // namespace

bool relax_vertex(std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d, const RelaxParams& p) {
  const Vec3 x = S[v];
  const Vec3 t = snap_to_sphere(target_of(S, v, ring, d, p));
  for (const double step : {1.0, 0.5, 0.25}) {
    const Vec3 c = step == 1.0 ? t : snap_to_sphere(x + step * (t - x));
    if (c != x && star_positive(c, S, ring, d)) {
      S[v] = c;
      return true;
    }
  }
  return false;
}

int64_t relax_sphere(std::vector<Vec3>& S, const RelaxGraph& g, const RelaxParams& p, const Exec& exec) {
  const int32_t ncolors = static_cast<int32_t>(g.class_offset.size()) - 1;
  std::vector<uint8_t> moved(g.verts.size(), 0);
  int64_t total = 0;
  for (int32_t sweep = 0; sweep < p.sweeps; ++sweep) {
    for (int32_t c = 0; c < ncolors; ++c) {
      // Rows of one class are pairwise non-adjacent: each move reads only its ring (other classes).
      auto body = [&](int32_t lo, int32_t hi) {
        for (int32_t o = lo; o < hi; ++o) {
          const int32_t i = g.order[o];
          moved[i] = relax_vertex(S, g.verts[i], &g.nbr[g.offset[i]], g.offset[i + 1] - g.offset[i], p);
        }
      };
      const int32_t lo = g.class_offset[c], hi = g.class_offset[c + 1];
      if (exec.serial)
        body(lo, hi);
      else
        tbb::parallel_for(tbb::blocked_range<int32_t>(lo, hi, 256),
                          [&](const tbb::blocked_range<int32_t>& r) { body(r.begin(), r.end()); });
    }
    for (uint8_t m : moved) total += m;
  }
  return total;
}

}  // namespace mm
