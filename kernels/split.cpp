// Paper 3.3.3: vertex split placement on the sphere (candidate grid of Figure 4, exact validity).
//
// Why positive new faces suffice. Before the split the embedding is valid: faces are positive
// spherical triangles (minor-arc edges) covering the sphere exactly once, so the faces of k that the
// split gives to r, T_old = sum_m (k, y_m, y_m+1), cover the star polygon Q = (k, y_1, ..., y_j) once
// and nothing else (covering function w_old = indicator of Q). The new faces are the cone from r,
// T_new = (r, k, y_1) + sum_m (r, y_m, y_m+1) + (r, y_j, k). Both 2-chains have the same boundary
// k->y_1->...->y_j->k (the edges from r cancel), so their covering functions differ by a constant c.
// A positive triangle with vertex r never covers points near -r (it lies on r's side of the great
// circle through its other two vertices), so w_new = 0 near -r, and c = -w_old(-r) is 0 or -1. If it
// were -1, w_new would be -1 on the faces of k that stay outside Q (k keeps at least one face), which
// is impossible for a sum of positive triangles. So c = 0: the new faces tile exactly Q, the rest of
// the mesh is untouched, and the embedding stays valid (all faces positive, degree 1). Such an r lies
// strictly inside Q (w_new >= 1 around r and r is on no edge of Q), so it coincides with no vertex.
// Such positions exist: Q's kernel contains the points near k inside Q's angle at k, because k sees
// every edge (y_m, y_m+1) positively (the old faces) and both edges at k from inside.
#include "kernels/split.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "kernels/predicates.hpp"

namespace mm {
namespace {

constexpr int kLevels = 8;  // 3 levels of 1-to-4 subdivision: 8 segments per edge

// Squared sine of the smallest angle of the chord triangle (r, a, b) seen along r (the normal's radial
// part det(r, a, b) in place of its length: near 0 also for a large triangle flat on a great circle), or
// -1 if it is not positive in double arithmetic (the exact test comes later).
inline double quality(const Vec3& r, const Vec3& a, const Vec3& b) {
  const Vec3 da = a - r, db = b - r, e = b - a;
  const double h = da.cross(db).dot(r);
  if (!(h > 0.0)) return -1.0;
  const double la = da.squaredNorm(), lb = db.squaredNorm(), le = e.squaredNorm();
  const double prod = la * lb * le;
  if (!(prod > 0.0)) return -1.0;
  return h * h * std::min({la, lb, le}) / prod;
}

// Min over the new faces around r, stopping early once below `floor`.
inline double min_quality(const Vec3& r, const std::vector<Vec3>& P, double floor) {
  const size_t n = P.size();
  double q = 1e300;
  for (size_t i = 0; i < n && q > floor; ++i) q = std::min(q, quality(r, P[i], P[i + 1 == n ? 0 : i + 1]));
  return q;
}

// Kernel of Q in the gnomonic projection at k (great circles map to lines, orientation is kept for
// points in k's open hemisphere): a bounding square clipped by the left half-plane of every edge of Q.
// Candidates: the kernel's vertex centroid and the midpoints toward each kernel vertex; the valid one
// with the best minimum angle wins.
bool kernel_search(const std::vector<Vec3>& P, std::vector<double>& poly, std::vector<double>& tmp, Vec3& r) {
  const Vec3& k = P[0];
  const Vec3 e1 = (P[1] - P[1].dot(k) * k).normalized();
  const Vec3 e2 = k.cross(e1);
  const size_t n = P.size();
  auto px = [&](size_t i, double& x, double& y) {
    const double h = P[i].dot(k);
    x = P[i].dot(e1) / h;
    y = P[i].dot(e2) / h;
    return h > 1e-6;
  };
  double box = 0.0;
  for (size_t i = 1; i < n; ++i) {
    double x, y;
    if (!px(i, x, y)) return false;
    box = std::max({box, std::abs(x), std::abs(y)});
  }
  poly = {-box, -box, box, -box, box, box, -box, box};
  for (size_t i = 0; i < n && !poly.empty(); ++i) {
    double ax = 0, ay = 0, bx = 0, by = 0;
    if (i > 0) px(i, ax, ay);
    if (i + 1 < n) px(i + 1, bx, by);
    const double dx = bx - ax, dy = by - ay;
    auto side = [&](double x, double y) { return dx * (y - ay) - dy * (x - ax); };
    tmp.clear();
    const size_t m = poly.size() / 2;
    for (size_t v = 0; v < m; ++v) {
      const size_t w = (v + 1) % m;
      const double x0 = poly[2 * v], y0 = poly[2 * v + 1], x1 = poly[2 * w], y1 = poly[2 * w + 1];
      const double s0 = side(x0, y0), s1 = side(x1, y1);
      if (s0 > 0) tmp.insert(tmp.end(), {x0, y0});
      if ((s0 > 0) != (s1 > 0) && s0 != s1) {
        const double t = s0 / (s0 - s1);
        tmp.insert(tmp.end(), {x0 + t * (x1 - x0), y0 + t * (y1 - y0)});
      }
    }
    poly.swap(tmp);
  }
  const size_t m = poly.size() / 2;
  if (m < 3) return false;
  double cx = 0, cy = 0;
  for (size_t v = 0; v < m; ++v) {
    cx += poly[2 * v];
    cy += poly[2 * v + 1];
  }
  cx /= double(m);
  cy /= double(m);
  double best = -1.0;
  bool found = false;
  for (size_t v = 0; v <= m; ++v) {
    const double x = v == m ? cx : 0.5 * (cx + poly[2 * v]), y = v == m ? cy : 0.5 * (cy + poly[2 * v + 1]);
    const Vec3 c = snap_to_sphere(k + x * e1 + y * e2);
    const double q = min_quality(c, P, best);
    if (q > best && split_position_valid(c, P)) {
      best = q;
      r = c;
      found = true;
    }
  }
  return found;
}

bool bisector_search(const std::vector<Vec3>& P, Vec3& r) {
  const Vec3& k = P[0];
  const Vec3 u1 = (P[1] - P[1].dot(k) * k).normalized();
  const Vec3 u2 = (P.back() - P.back().dot(k) * k).normalized();
  const Vec3 w = k.cross(u1);  // left of u1: the inside of Q at k
  double theta = std::atan2(u2.dot(w), u2.dot(u1));
  if (theta <= 0.0) theta += 2.0 * std::numbers::pi;
  double reach = 1e300;
  for (size_t i = 1; i < P.size(); ++i) reach = std::min(reach, (P[i] - k).norm());
  // The valid candidate with the best minimum angle: the first valid one at halving distances would
  // often sit a few ulps from k and leave slivers that no later split can resolve.
  double best = -2.0;  // quality() is -1 when double arithmetic cannot see the face as positive
  for (const double frac : {0.5, 0.25, 0.75, 0.125, 0.875}) {
    const double phi = frac * theta;
    const Vec3 d = std::cos(phi) * u1 + std::sin(phi) * w;
    for (double s = 0.5 * reach; s > 0.0; s *= 0.5) {
      const Vec3 c = snap_to_sphere(k + s * d);
      if (c == k) break;
      const double q = min_quality(c, P, best);
      if (q > best && split_position_valid(c, P)) {
        best = q;
        r = c;
      }
    }
  }
  return best > -2.0;
}

}  // namespace

bool split_position_valid(const Vec3& r, const std::vector<Vec3>& P) {
  const size_t n = P.size();
  for (size_t i = 0; i < n; ++i)
    if (orient_sphere(r, P[i], P[i + 1 == n ? 0 : i + 1]) <= 0) return false;
  return true;
}

double best_star_position(const std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d,
                          SplitScratch& scratch, Vec3& x) {
  std::vector<Vec3>& P = scratch.P;
  P.resize(d);
  for (int32_t m = 0; m < d; ++m) P[m] = S[ring[m]];
  const Vec3& K = S[v];
  x = K;
  double best = min_quality(K, P, -1.0);
  for (int32_t m = 0; m < d; ++m) {  // fan triangle (v, a_m, a_m+1)
    const Vec3& A = P[m];
    const Vec3& B = P[m + 1 == d ? 0 : m + 1];
    for (int a = 1; a < kLevels; ++a)
      for (int b = 1; a + b < kLevels; ++b) {
        const Vec3 c = snap_to_sphere(double(a) * K + double(kLevels - a - b) * A + double(b) * B);
        const double q = min_quality(c, P, best);
        if (q > best && split_position_valid(c, P)) {
          best = q;
          x = c;
        }
      }
  }
  return best;
}

SplitPlacement place_split_vertex(const std::vector<Vec3>& S, int32_t k, const int32_t* y, int32_t j,
                                  SplitScratch& scratch, Vec3& r) {
  assert(k >= 0 && static_cast<size_t>(k) < S.size() && j >= 2);
  std::vector<Vec3>& P = scratch.P;
  P.resize(j + 1);
  P[0] = S[k];
  for (int32_t m = 0; m < j; ++m) P[m + 1] = S[y[m]];

  double best = 0.0;  // only strictly positive quality is acceptable
  bool found = false;
  const Vec3& K = P[0];
  for (int32_t m = 1; m < j; ++m) {  // fan triangle (k, y_m, y_m+1) = (P[0], P[m], P[m+1])
    const Vec3& A = P[m];
    const Vec3& B = P[m + 1];
    for (int a = 1; a < kLevels; ++a)
      for (int b = 1; a + b < kLevels; ++b) {
        const int c = kLevels - a - b;                          // c >= 1
        const Vec3 x = snap_to_sphere(double(a) * K + double(c) * A + double(b) * B);
        const double q = min_quality(x, P, best);
        if (q > best && split_position_valid(x, P)) {
          best = q;
          r = x;
          found = true;
        }
      }
  }
  if (found) return SplitPlacement::Grid;
  if (kernel_search(P, scratch.poly, scratch.tmp, r)) return SplitPlacement::Kernel;
  return bisector_search(P, r) ? SplitPlacement::Bisector : SplitPlacement::None;
}

}  // namespace mm
