// Sphere relaxation with exact validity (see relax.hpp for the invariant), serial and TBB paths.
#include "kernels/relax.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <thread>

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

void relax_graph(const SplitMesh& m, RelaxGraph& g, std::vector<int32_t>& row_of, const Exec& exec) {
  g.verts.clear();
  for (int32_t v = 0; v < static_cast<int32_t>(m.out.size()); ++v)
    if (m.out[v] >= 0) g.verts.push_back(v);
  split_mesh_rings(m, g.verts, g.offset, g.nbr, exec);
  color_relax_graph(g, row_of);
}

namespace {

constexpr double kSliver = 1e-4;     // squared sine of about 0.6 degrees
constexpr double kEqualShare = 0.1;  // RelaxTarget::Area: weight of equal shares in each face's target

inline bool star_positive(const Vec3& x, const std::vector<Vec3>& S, const int32_t* ring, int32_t d) {
  for (int32_t i = 0; i < d; ++i)
    if (orient_sphere(x, S[ring[i]], S[ring[i + 1 == d ? 0 : i + 1]]) <= 0) return false;
  return true;
}

// Twice the 3D area of face (v, a, b): the weight of the Area target.
inline double face_area3(const std::vector<Vec3>& V, int32_t v, int32_t a, int32_t b) {
  return (V[a] - V[v]).cross(V[b] - V[v]).norm();
}

// Uniform: the ring centroid. Area: in the gnomonic (central) projection onto the tangent plane at v,
// where the star's edges stay straight and face areas are linear in the position q of v, the
// least-squares q giving each face (v, a_i, a_i+1) its share of the star's area proportional to its 3D
// area, regularized toward the ring centroid (the uniform target where the projection is unsafe).
inline void target_of(const std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d,
                      const RelaxParams& p, const double* area3, Vec3& t) {
  t = Vec3::Zero();
  for (int32_t i = 0; i < d; ++i) t += S[ring[i]];
  if (p.target == RelaxTarget::Uniform) return;
  const std::vector<Vec3>& V = *p.V3;
  const Vec3& x = S[v];
  const Vec3 e1 = (S[ring[0]] - S[ring[0]].dot(x) * x).normalized();
  const Vec3 e2 = x.cross(e1);
  constexpr int kMax = 64;
  if (d > kMax) return;
  double px[kMax], py[kMax], w[kMax];
  double wsum = 0.0, csum = 0.0, cx = 0.0, cy = 0.0;
  for (int32_t i = 0; i < d; ++i) {
    const Vec3& a = S[ring[i]];
    const double h = a.dot(x);
    if (!(h > 1e-3)) return;
    px[i] = a.dot(e1) / h;
    py[i] = a.dot(e2) / h;
    cx += px[i];
    cy += py[i];
    w[i] = area3 ? area3[i] : face_area3(V, v, ring[i], ring[i + 1 == d ? 0 : i + 1]);
    wsum += w[i];
  }
  cx /= d;
  cy /= d;
  if (!(wsum > 0.0)) return;
  // 2 A_i(q) = c_i + g_i . q with c_i = cross(p_i, p_i+1), g_i = perp(p_i+1 - p_i).
  double gxx = 0, gxy = 0, gyy = 0, bx = 0, by = 0;
  for (int32_t i = 0; i < d; ++i) csum += px[i] * py[(i + 1) % d] - py[i] * px[(i + 1) % d];
  for (int32_t i = 0; i < d; ++i) {
    const int32_t n = (i + 1) % d;
    const double c = px[i] * py[n] - py[i] * px[n];
    const double gx = -(py[n] - py[i]), gy = px[n] - px[i];
    // Shares blended with equal ones: coarse levels have needle faces in 3D, whose tiny targets would
    // pull their spherical triangles flat onto great circles.
    const double share = (1.0 - kEqualShare) * w[i] / wsum + kEqualShare / d;
    const double target = csum * share, rhs = target - c;
    const double iw = target > 0.0 ? 1.0 / target : 0.0;  // relative error: small faces are not sacrificed
    gxx += iw * gx * gx;
    gxy += iw * gx * gy;
    gyy += iw * gy * gy;
    bx += iw * gx * rhs;
    by += iw * gy * rhs;
  }
  const double mu = p.area_regularization * (gxx + gyy) / d;
  gxx += mu;
  gyy += mu;
  bx += mu * cx;
  by += mu * cy;
  const double det = gxx * gyy - gxy * gxy;
  if (!(det > 0.0)) return;
  const double qx = (gyy * bx - gxy * by) / det, qy = (gxx * by - gxy * bx) / det;
  t = x + qx * e1 + qy * e2;
}

// Squared sine of the smallest angle of the chord triangle (x, a, b) seen along x: the normal's radial
// part (det(x, a, b)) in place of its length, so that a large triangle whose corners lie near one great
// circle, flat on the sphere but well-shaped as a chord triangle, scores near 0 too.
inline double face_quality(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 da = a - x, db = b - x, e = b - a;
  const double la = da.squaredNorm(), lb = db.squaredNorm(), le = e.squaredNorm();
  const double h = da.cross(db).dot(x);
  return h * h * std::min({la, lb, le}) / (la * lb * le);
}

// No face of the star becomes a sliver, and none already below the floor gets worse: floor_i =
// min(quality before the move at x, kSliver). Per face, so that one sliver in a star does not license
// others (with a star-wide floor, slivers spread over many sweeps until stars go numerically flat). A
// quality of at least kSliver is at least the floor, so floor_i is computed (into floor, kept from try to
// try; negative: not yet) only for a face that would fall below kSliver.
inline bool keeps_quality(const Vec3& c, const Vec3& x, const std::vector<Vec3>& S, const int32_t* ring, int32_t d,
                          double* floor) {
  for (int32_t i = 0; i < d; ++i) {
    const Vec3 &a = S[ring[i]], &b = S[ring[i + 1 == d ? 0 : i + 1]];
    const double q = face_quality(c, a, b);
    if (q >= kSliver) continue;
    if (floor[i] < 0.0) floor[i] = std::min(face_quality(x, a, b), kSliver);
    if (!(q >= floor[i])) return false;
  }
  return true;
}

// relax_vertex, with the Area target's face weights precomputed (area3, or null).
bool move_vertex(std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d, const RelaxParams& p,
                 const double* area3) {
  constexpr int32_t kMax = 64;
  if (d > kMax) return false;  // such hubs keep their place
  const Vec3 x = S[v];
  Vec3 t;
  target_of(S, v, ring, d, p, area3, t);
  t = snap_to_sphere(t);
  double floor[kMax];
  std::fill(floor, floor + d, -1.0);
  double step = 1.0;
  for (int32_t halvings = 0; halvings < p.max_halvings; ++halvings, step *= 0.5) {
    const Vec3 c = step == 1.0 ? t : snap_to_sphere(x + step * (t - x));
    if (c != x && keeps_quality(c, x, S, ring, d, floor) && star_positive(c, S, ring, d)) {
      S[v] = c;
      return true;
    }
  }
  return false;
}

// The Area target's face weights of every row's ring (at g.nbr's indices): they depend on the 3D mesh
// alone, so they are computed once per call instead of once per sweep. Empty for the Uniform target.
std::vector<double> ring_areas(const RelaxGraph& g, const RelaxParams& p, const Exec& exec) {
  std::vector<double> w;
  if (p.target != RelaxTarget::Area) return w;
  w.resize(g.nbr.size());
  const int32_t n = static_cast<int32_t>(g.verts.size());
  mm::for_range(exec, int32_t(0), n, 1024, [&](int32_t lo, int32_t hi) {
    for (int32_t i = lo; i < hi; ++i) {
      const int32_t *ring = &g.nbr[g.offset[i]], d = g.offset[i + 1] - g.offset[i];
      for (int32_t k = 0; k < d; ++k)
        w[g.offset[i] + k] = face_area3(*p.V3, g.verts[i], ring[k], ring[k + 1 == d ? 0 : k + 1]);
    }
  });
  return w;
}

// Waits until done >= target: spins, then yields; calls stalled() once if that took longer than kStall,
// which on this work means the thread finishing the awaited item lost its core (an item is ~10-200 us).
constexpr std::chrono::microseconds kStall{1000};
template <class Stalled>
void wait_for(const std::atomic<int64_t>& done, int64_t target, Stalled&& stalled) {
  if (done.load(std::memory_order_acquire) >= target) return;
  for (int spins = 0; spins < 64; ++spins)
    if (done.load(std::memory_order_acquire) >= target) return;
  const auto start = std::chrono::steady_clock::now();
  bool told = false;
  while (done.load(std::memory_order_acquire) < target) {
    std::this_thread::yield();
    if (!told && std::chrono::steady_clock::now() - start > kStall) told = true, stalled();
  }
}

// The parallel path's schedule: every sweep's classes cut into chunks of rows, and all the (sweep, class,
// chunk) items in one sequence that the threads claim in order (`next`). An item starts once every item
// of the classes before its class is done: `done` counts the finished items, and an item of a later class
// cannot finish before its own class may start, so done >= first (the class's first item) means that
// items 0 .. first - 1 have all finished. So the classes run in order and a class's chunks side by side,
// with no TBB loop per class (a small level's classes of 20 rows, a thousand sweeps of them, are too short
// for one). Threads spin only on items already claimed by running threads, and a thread that arrives late
// or not at all leaves the others to claim everything: no wait can deadlock. Another process may take a
// core from a thread in the middle of an item (a busy machine): the others then wait at the next class
// for a whole time slice, thousands of times on the small levels (armadillo's relaxation took 1.39-2.81
// s beside one busy loop, 0.54 s on one thread). So a thread that waited over kStall goes on alone: the
// other lanes stop claiming, and it claims the rest of the items. Who moves which row does not change
// the result.
int64_t relax_in_pipeline(std::vector<Vec3>& S, const RelaxGraph& g, const RelaxParams& p,
                          const std::vector<double>& area3, const Exec& exec) {
  struct Item {
    int32_t lo, hi, first;  // rows order[lo .. hi); `first`: its class's first item within the sweep
  };
  std::vector<Item> items;
  int64_t total = 0;
  with_threads(exec, [&] {
    const int32_t lanes = tbb::this_task_arena::max_concurrency();
    for (size_t c = 0; c + 1 < g.class_offset.size(); ++c) {
      const int32_t lo = g.class_offset[c], hi = g.class_offset[c + 1];
      const int32_t chunk = std::clamp((hi - lo) / (4 * lanes), 8, 64);
      const int32_t first = static_cast<int32_t>(items.size());
      for (int32_t x = lo; x < hi; x += chunk) items.push_back({x, std::min(hi, x + chunk), first});
    }
    const int64_t per_sweep = static_cast<int64_t>(items.size()), count = per_sweep * p.sweeps;
    std::atomic<int64_t> next{0}, done{0}, moves{0};
    std::atomic<int32_t> alone{-1};  // the lane that goes on alone after a stalled wait
    mm::parallel_for(tbb::blocked_range<int32_t>(0, lanes, 1), [&](const tbb::blocked_range<int32_t>& r) {
      for (int32_t lane = r.begin(); lane < r.end(); ++lane) {
        int64_t moved = 0;
        for (int64_t i;;) {
          const int32_t a = alone.load(std::memory_order_relaxed);
          if ((a >= 0 && a != lane) || (i = next.fetch_add(1, std::memory_order_relaxed)) >= count) break;
          const Item& it = items[i % per_sweep];
          const int64_t first = i - i % per_sweep + it.first;
          wait_for(done, first, [&] {
            int32_t none = -1;
            alone.compare_exchange_strong(none, lane);
          });
          for (int32_t o = it.lo; o < it.hi; ++o) {
            const int32_t row = g.order[o];
            moved += move_vertex(S, g.verts[row], &g.nbr[g.offset[row]], g.offset[row + 1] - g.offset[row], p,
                                 area3.empty() ? nullptr : &area3[g.offset[row]]);
          }
          done.fetch_add(1, std::memory_order_release);
        }
        moves.fetch_add(moved, std::memory_order_relaxed);
      }
    });
    total = moves.load();
  });
  return total;
}

}  // namespace

bool relax_vertex(std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d, const RelaxParams& p) {
  return move_vertex(S, v, ring, d, p, nullptr);
}

int64_t relax_sphere(std::vector<Vec3>& S, const RelaxGraph& g, const RelaxParams& p, const Exec& exec) {
  assert(g.offset.size() == g.verts.size() + 1 && g.order.size() == g.verts.size() && !g.class_offset.empty() &&
         g.class_offset.back() == static_cast<int32_t>(g.verts.size()) && "color_relax_graph first");
  assert(p.target != RelaxTarget::Area || (p.V3 && p.V3->size() == S.size()));
  // Rows of one class are pairwise non-adjacent: each move reads only its ring (other classes), so a
  // class's rows may move in any order, or side by side.
  const std::vector<double> area3 = ring_areas(g, p, exec);
  if (!exec.serial) return relax_in_pipeline(S, g, p, area3, exec);
  int64_t total = 0;
  for (int32_t sweep = 0; sweep < p.sweeps; ++sweep)
    for (int32_t o = 0; o < static_cast<int32_t>(g.order.size()); ++o) {
      const int32_t i = g.order[o];
      total += move_vertex(S, g.verts[i], &g.nbr[g.offset[i]], g.offset[i + 1] - g.offset[i], p,
                           area3.empty() ? nullptr : &area3[g.offset[i]]);
    }
  return total;
}

}  // namespace mm
