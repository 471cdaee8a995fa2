// Two-ended simplification of the overlay; see simplify_two_ended.hpp.
//
// A dynamic halfedge mesh on flat arrays (as in engine/simplify/simplify.cpp: halfedge h = 3f + i from
// F[f][i] to F[f][i+1], twins, one outgoing halfedge and the degree per vertex), vertices renumbered
// along a Morton curve of their sphere positions. Every halfedge u -> v is a candidate collapse with its
// own cost.
//
// Passes (meshoptimizer's batching, made parallel): each vertex is queued with its cheapest open
// direction in a min-heap of (cost bits << 32 | halfedge) keys (so ties break by index); each pass pops
// them cheapest first and takes those whose stars are disjoint from those already taken (u and its ring
// unmarked), up to a share of the vertices. The taken collapses touch disjoint regions, so they are
// checked and applied side by side (TBB) with the same result in any order: the parallel path equals the
// serial loop bitwise. Their new faces may still meet each other: each accepted candidate is tested
// against the earlier ones side by side, and a short loop in pass order then refuses those that meet an
// earlier one that stays, as applying them one by one would. A refused direction stays refused until a
// collapse changes its neighbourhood (the 2-ring of the kept vertex); the run ends when no open candidate
// is left.
//
// Removed vertices are kept as points attached to faces (point lists per face), with the midpoints of the
// overlay edges along which an input bends: a collapse u -> v re-attaches the points of u's old star,
// and u itself, to the face of v's new fan whose wedge around v holds them on the sphere, and measures
// their distance to that face at both ends.
#include "engine/metamesh/simplify_two_ended.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "engine/check/closest_point.hpp"
#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/spatial_order.hpp"
#include "engine/core/timer.hpp"
#include "engine/metamesh/face_grid.hpp"
#include "engine/simplify/quadric.hpp"
#include "kernels/locate.hpp"
#include "kernels/predicates.hpp"
#include "kernels/tri_tri.hpp"

namespace mm {
namespace {

constexpr uint32_t kNoEntry = 0xffffffffu;  // a NaN pattern, never a cost
constexpr uint64_t kNoKey = ~uint64_t{0};
constexpr double kTrustedShape = 1e-3;      // faces whose normal is trusted for the old-fold bound
constexpr double kPassShare = 0.125;        // a pass takes at most this share of the live vertices
constexpr int32_t kMinPass = 256;

enum Outcome : uint8_t { kAccepted, kLink, kSphere, kShape, kFold, kError, kIntersect };

uint32_t cost_bits(double cost) {
  const float c = std::isfinite(cost) ? static_cast<float>(std::max(cost, 0.0)) : FLT_MAX;
  uint32_t b;
  std::memcpy(&b, &c, 4);
  return b;
}

double shape(const Vec3& p, const Vec3& q, const Vec3& r) {  // 4 sqrt(3) area / sum of squared edges
  const double e2 = (q - p).squaredNorm() + (r - q).squaredNorm() + (p - r).squaredNorm();
  return e2 > 0 ? 3.4641016151377544 * (q - p).cross(r - p).norm() / e2 : 0.0;
}

double unit_dot(const Vec3& n1, const Vec3& n2) {
  const double l = std::sqrt(n1.squaredNorm() * n2.squaredNorm());
  return l > 0 ? n1.dot(n2) / l : -1.0;
}

// unit_dot(n1, n2) >= t for t <= 0, without a root when the dot is not negative.
bool dot_at_least(const Vec3& n1, const Vec3& n2, double t) {
  const double d = n1.dot(n2);
  if (d >= 0) return n1.squaredNorm() > 0 && n2.squaredNorm() > 0;
  return d * d <= t * t * n1.squaredNorm() * n2.squaredNorm();
}

// Per-task buffers of one collapse's checks.
struct Scratch {
  std::vector<int32_t> fan;            // halfedge u -> a_i of each old face (u, a_i, a_i+1) that stays
  std::vector<int32_t> ring;           // v's ring, for the link condition
  std::vector<Vec3> spoke, plane[2];   // spoke plane normals on the sphere; new face unit normals
  std::vector<Vec3> side[2];           // in-plane edge normals of the new faces (inward)
  std::vector<std::pair<int32_t, int32_t>> moved;  // (point, fan index)
  std::vector<Tri> fresh;              // the new faces
  std::vector<int32_t> near;           // grid candidates
  std::vector<int32_t> conflicts;      // the pass's earlier accepted candidates whose new faces meet these
  std::vector<Vec3> lo, hi;            // the new faces' boxes
};

class TwoEnded {
 public:
  TwoEnded(const Overlay& o, const TwoEndedOptions& opt, const Exec& exec)
      : opt_(opt), exec_(exec), ends_(opt.one_ended ? 1 : 2) {
    for (int e = 0; e < 2; ++e) check_[e] = e < ends_ && opt.check_intersections[e];
    const int32_t n = static_cast<int32_t>(o.S.size());
    order_ = spatial_order(o.S, std::vector<uint8_t>(n, 1));
    std::vector<int32_t> inv(n);
    for (int32_t i = 0; i < n; ++i) inv[order_[i]] = i;
    S_.resize(n);
    for (int32_t i = 0; i < n; ++i) S_[i] = o.S[order_[i]];
    for (int e = 0; e < ends_; ++e) {  // one-ended: the target end is the source end, never read
      const std::vector<Vec3>& P = e ? o.target_pos : o.source_pos;
      Vec3 lo = P[0], hi = P[0];
      for (const Vec3& p : P) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      centre_[e] = 0.5 * (lo + hi);
      diag_[e] = std::max((hi - lo).norm(), 1e-300);
      P_[e].resize(n);
      for (int32_t i = 0; i < n; ++i) P_[e][i] = (P[order_[i]] - centre_[e]) / diag_[e];
      build_zone(e, opt.check_near[e]);
    }
    // Faces ordered by their smallest (Morton-ordered) corner, so that a star's faces are close in memory.
    {
      std::vector<int32_t> start(n + 1, 0);
      for (const Tri& t : o.F) ++start[std::min({inv[t[0]], inv[t[1]], inv[t[2]]}) + 1];
      for (int32_t v = 0; v < n; ++v) start[v + 1] += start[v];
      F_.resize(o.F.size());
      for (const Tri& t : o.F) {
        const Tri u = {inv[t[0]], inv[t[1]], inv[t[2]]};
        F_[start[std::min({u[0], u[1], u[2]})]++] = u;
      }
    }
    pinned_.assign(n, 0);
    for (int32_t v : opt.pinned)
      if (v >= 0 && v < n) pinned_[inv[v]] = 1;
    build_connectivity();
    attach_points();
    fdead_.assign(F_.size(), 0);
    mark_.assign(n, 0);

    // Quadrics per vertex (its faces' area-weighted planes), at both ends; then every halfedge's cost.
    double area[2] = {0, 0};
    for (int e = 0; e < ends_; ++e) {
      for (const Tri& t : F_) plane_quadric(P_[e][t[0]], P_[e][t[1]], P_[e][t[2]], area[e]);
      length_[e] = opt.length_weight * area[e] / static_cast<double>(F_.size());
      Q_[e].assign(n, Quadric{});
    }
    mm::for_range(exec, int32_t{0}, n, 4096, [&](int32_t lo, int32_t hi) {
      for (int32_t v = lo; v < hi; ++v) {
        const int32_t h0 = out_[v];
        int32_t h = h0;
        do {
          double unused = 0;
          for (int e = 0; e < ends_; ++e) Q_[e][v].add(plane_quadric(P_[e][v], P_[e][to(h)], P_[e][to(next(h))], unused));
          h = ccw(h);
        } while (h != h0);
      }
    });
    cost_.assign(twin_.size(), kNoEntry);
    refused_.assign(twin_.size(), 0);
    queued_.assign(n, kNoKey);
    hmark_.assign(twin_.size(), 0);
    mm::for_range(exec, int32_t{0}, static_cast<int32_t>(twin_.size()), 8192, [&](int32_t lo, int32_t hi) {
      for (int32_t h = lo; h < hi; ++h) cost_[h] = cost_of(h);
    });
    rebuild_grids(static_cast<int64_t>(F_.size()));
  }

  // Grids of the live faces with cells of 4 x the live faces' mean box extent (their longest box side),
  // built again whenever the mesh has lost a third of its faces since, or the entries inserted since
  // outnumber half the entries built, so that neither the cells outgrow the faces nor old entries pile
  // up. A query is a fan's box, a few faces wide. Cells of one face's extent made it visit up to 27
  // cells, each a hash probe and a cache miss, and listed every face in several cells: 3 x to 4 x took
  // 0.71-0.83 of that time (bench_metamesh_two_ended) and about half on the presimplification of a
  // 700k-vertex input, 6 x no less. The inserted entries are chains, a cache miss each: letting in twice
  // the built entries took a fifth more time there, a quarter no less. (Cells of the mean edge length,
  // from the area, were 1.5 x slower still on cow -> horse: the overlay's slivers are long, and each
  // covered dozens of cells.)
  void rebuild_grids(int64_t faces) {
    grid_faces_ = faces;
    both_ends([&](int e) {
      const double cell = 4.0 * mean_extent(e);
      const std::vector<Vec3>& P = P_[e];
      grid_[e].build(cell, static_cast<int32_t>(F_.size()), fdead_, [&](int32_t f, Vec3& lo, Vec3& hi) {
        const Tri& t = F_[f];
        lo = P[t[0]].cwiseMin(P[t[1]]).cwiseMin(P[t[2]]), hi = P[t[0]].cwiseMax(P[t[1]]).cwiseMax(P[t[2]]);
      });
      grid_[e].reserve_inserted(grid_[e].built());  // grids_stale() lets in half the built entries, then a pass
    });
  }

  // The zone of end e (TwoEndedOptions::check_near) in the internal coordinates, each box grown by 1e-6
  // (of the diagonal): a box the caller computes from the same positions in its own coordinates, within
  // rounding, meets the grown one.
  void build_zone(int e, const std::vector<std::pair<Vec3, Vec3>>& boxes) {
    zoned_[e] = check_[e] && !boxes.empty();
    if (!zoned_[e]) return;
    std::vector<std::pair<Vec3, Vec3>> b(boxes.size());
    double extent = 0.0;
    for (size_t i = 0; i < b.size(); ++i) {
      b[i].first = (((boxes[i].first - centre_[e]) / diag_[e]).array() - 1e-6).matrix();
      b[i].second = (((boxes[i].second - centre_[e]) / diag_[e]).array() + 1e-6).matrix();
      extent += (b[i].second - b[i].first).maxCoeff();
    }
    zone_[e].build(4.0 * extent / static_cast<double>(b.size()), static_cast<int32_t>(b.size()),
                   std::vector<uint8_t>(b.size(), 0), [&](int32_t i, Vec3& lo, Vec3& hi) {
                     lo = b[i].first, hi = b[i].second;
                   });
  }

  // A fan with box [lo, hi] at end e is checked for intersections: everywhere, or where it meets the zone.
  bool in_zone(int e, const Vec3& lo, const Vec3& hi) const {
    if (!zoned_[e]) return true;
    bool near = false;
    zone_[e].query(lo, hi, [&](int32_t) { near = true; });
    return near;
  }

  // f(e) for each end whose intersections are checked (its grid), the two side by side.
  template <class F>
  void both_ends(const F& f) {
    if (check_[0] && check_[1])
      mm::parallel_invoke(exec_, [&] { f(0); }, [&] { f(1); });
    else
      for (int e = 0; e < 2; ++e)
        if (check_[e]) f(e);
  }

  bool grids_stale(int64_t faces) const {
    if (3 * faces < 2 * grid_faces_) return true;
    for (int e = 0; e < 2; ++e)
      if (2 * grid_[e].inserted() > grid_[e].built()) return true;
    return false;
  }

  double mean_extent(int e) const {
    double sum = 0;
    int64_t live = 0;
    for (int32_t f = 0; f < static_cast<int32_t>(F_.size()); ++f)
      if (!fdead_[f]) {
        const Tri& t = F_[f];
        const Vec3 &a = P_[e][t[0]], &b = P_[e][t[1]], &c = P_[e][t[2]];
        sum += (a.cwiseMax(b).cwiseMax(c) - a.cwiseMin(b).cwiseMin(c)).maxCoeff(), ++live;
      }
    return std::max(sum / static_cast<double>(std::max<int64_t>(live, 1)), 1e-12);
  }

  void run(TwoEndedReport& r) {
    const int32_t n = static_cast<int32_t>(out_.size());
    int32_t alive = n;
    std::vector<int32_t> taken, again, open;
    for (int32_t v = 0; v < n; ++v) open.push_back(v);
    push(open, false);
    std::make_heap(heap_.begin(), heap_.end(), std::greater<>{});
    std::vector<uint64_t> deferred;
    std::vector<uint8_t> outcome;
    int64_t at_last_retry = -1;
    Timer phase;
    auto lap = [&phase](double& seconds) {
      seconds += phase.seconds();
      phase.reset();
    };
    for (;;) {
      // The cheapest open candidates whose stars are disjoint; the others wait for the next pass.
      ++tick_;
      taken.clear();
      deferred.clear();
      const size_t budget = std::max<size_t>(kMinPass, static_cast<size_t>(kPassShare * alive));
      while (!heap_.empty() && taken.size() < budget && deferred.size() < taken.size() + kMinPass) {
        std::pop_heap(heap_.begin(), heap_.end(), std::greater<>{});
        const uint64_t k = heap_.back();
        heap_.pop_back();
        const int32_t h = static_cast<int32_t>(k & 0xffffffffu), u = from(h);
        if (queued_[u] != k) continue;  // superseded
        if (!star_free(u)) {
          deferred.push_back(k);
          continue;
        }
        queued_[u] = kNoKey;
        mark_star(u);
        taken.push_back(h);
      }
      for (uint64_t k : deferred) {
        heap_.push_back(k);
        std::push_heap(heap_.begin(), heap_.end(), std::greater<>{});
      }
      if (taken.empty()) {
        // Every open candidate was refused: retry them all, a few times while that still helps.
        if (r.retries >= opt_.rounds || r.collapses == at_last_retry) break;
        at_last_retry = r.collapses;
        ++r.retries;
        std::fill(refused_.begin(), refused_.end(), 0);
        open.clear();
        for (int32_t v = 0; v < n; ++v)
          if (out_[v] >= 0) open.push_back(v);
        push(open, true);
        lap(r.seconds_requeue);
        continue;
      }
      ++r.passes;
      lap(r.seconds_choose);
      if (grids_stale(2 * static_cast<int64_t>(alive) - 4)) rebuild_grids(2 * static_cast<int64_t>(alive) - 4);
      lap(r.seconds_grids);
      // The checks side by side (their stars are disjoint; against the mesh as the pass found it), and
      // each accepted candidate's new faces against those of the accepted candidates before it. Then,
      // in order, a candidate is refused if one before it that stays accepted meets it: the result of
      // applying them one by one, each checked against those applied before it. The collapses touch
      // disjoint stars, so they are applied side by side.
      outcome.assign(taken.size(), kAccepted);
      if (scratch_.size() < taken.size()) scratch_.resize(taken.size());
      mm::for_range(exec_, size_t{0}, taken.size(), 16, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i) outcome[i] = check(taken[i], scratch_[i]);
      });
      lap(r.seconds_check);
      find_conflicts(taken, outcome);
      for (size_t i = 0; i < taken.size(); ++i)
        if (outcome[i] == kAccepted)
          for (int32_t c : scratch_[i].conflicts)
            if (outcome[c] == kAccepted) {
              outcome[i] = kIntersect;
              break;
            }
      mm::for_range(exec_, size_t{0}, taken.size(), 64, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i)
          if (outcome[i] == kAccepted) collapse(taken[i], scratch_[i]);
      });
      both_ends([&](int e) {  // each end's grid in pass order, the two side by side
        for (size_t i = 0; i < taken.size(); ++i)
          if (outcome[i] == kAccepted)
            for (int32_t x : scratch_[i].fan) insert(e, x / 3, grid_[e]);
      });
      lap(r.seconds_apply);
      dirty_.clear();
      again.clear();
      for (size_t i = 0; i < taken.size(); ++i) {
        const int32_t h = taken[i];
        switch (outcome[i]) {
          case kAccepted: ++r.collapses, --alive; break;
          case kLink: ++r.refused_link; break;
          case kSphere: ++r.refused_sphere; break;
          case kShape: ++r.refused_shape; break;
          case kFold: ++r.refused_fold; break;
          case kError: ++r.refused_error; break;
          case kIntersect: ++r.refused_intersection; break;
        }
        if (outcome[i] == kError) {  // its dearer directions would move the surface more: all wait
          around(from(h), [&](int32_t x) { refused_[x] = 1; });
          continue;
        }
        if (outcome[i] != kAccepted) {  // the vertex's next best direction
          refused_[h] = 1;
          again.push_back(from(h));
          continue;
        }
        // v's halfedges change cost and open again (the others wait for the next retry); v and its ring
        // choose their best direction again.
        const int32_t v = to(h);
        again.push_back(v);
        around(v, [&](int32_t x) {
          for (const int32_t y : {x, twin_[x]})  // once each: two kept vertices may be neighbours
            if (!hmark_[y]) hmark_[y] = 1, dirty_.push_back(y);
          again.push_back(to(x));
        });
      }
      mm::for_range(exec_, size_t{0}, dirty_.size(), 4096, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i) cost_[dirty_[i]] = cost_of(dirty_[i]);
      });
      for (int32_t h : dirty_) refused_[h] = 0, hmark_[h] = 0;
      ++tick_;
      open.clear();
      for (int32_t v : again)
        if (mark_[v] != tick_) mark_[v] = tick_, open.push_back(v);
      push(open, true);
      lap(r.seconds_requeue);
    }
  }

  // Queues each vertex u of `vs` (no repeats) with its cheapest open collapse (its outgoing halfedges
  // neither refused nor pinned) unless it is already queued so: the keys side by side, then the heap in
  // order, its order restored unless `sift` is false.
  void push(const std::vector<int32_t>& vs, bool sift) {
    keys_.resize(vs.size());
    mm::for_range(exec_, size_t{0}, vs.size(), 2048, [&](size_t lo, size_t hi) {
      for (size_t i = lo; i < hi; ++i) {
        uint64_t k = kNoKey;
        around(vs[i], [&](int32_t x) {
          if (!refused_[x] && cost_[x] != kNoEntry)
            k = std::min(k, (static_cast<uint64_t>(cost_[x]) << 32) | static_cast<uint32_t>(x));
        });
        keys_[i] = k;
      }
    });
    for (size_t i = 0; i < vs.size(); ++i) {
      const uint64_t k = keys_[i];
      if (queued_[vs[i]] == k) continue;
      queued_[vs[i]] = k;
      if (k == kNoKey) continue;
      heap_.push_back(k);
      if (sift) std::push_heap(heap_.begin(), heap_.end(), std::greater<>{});
    }
  }

  // Writes the result into o (vertices in their overlay order, faces in face order).
  void finish(Overlay& o, TwoEndedReport& r) const {
    const int32_t n = static_cast<int32_t>(order_.size());
    std::vector<int32_t> keep(n, -1);
    for (int32_t i = 0; i < n; ++i)
      if (out_[i] >= 0) keep[order_[i]] = 0;
    int32_t m = 0;
    for (int32_t& k : keep)
      if (k == 0) k = m++;
    auto compact = [&](auto& a) {
      for (size_t v = 0; v < keep.size(); ++v)
        if (keep[v] >= 0) a[keep[v]] = a[v];
      a.resize(m);
    };
    compact(o.source_pos), compact(o.source_vertex), compact(o.target_vertex);
    o.S.resize(m);  // released once S_ held its copy: rebuilt from S_, the same bits
    for (int32_t i = 0; i < n; ++i)
      if (out_[i] >= 0) o.S[keep[order_[i]]] = S_[i];
    if (ends_ == 2)
      compact(o.target_pos);
    else
      o.target_pos = o.source_pos;
    o.F.clear();
    for (size_t f = 0; f < F_.size(); ++f)
      if (!fdead_[f]) o.F.push_back({keep[order_[F_[f][0]]], keep[order_[F_[f][1]]], keep[order_[F_[f][2]]]});
    for (int32_t f = 0; f < static_cast<int32_t>(F_.size()); ++f)
      for (int32_t p = head_[f]; p >= 0; p = pnext_[p]) {
        const Tri& t = F_[f];
        for (int e = 0; e < ends_; ++e) {
          double& worst = e ? r.max_error_target : r.max_error_source;
          worst = std::max(worst, std::sqrt(point_triangle_distance2(pts_p_[e][p], P_[e][t[0]], P_[e][t[1]], P_[e][t[2]])));
        }
      }
    if (ends_ == 1) r.max_error_target = r.max_error_source;
    r.vertices = m;
    r.faces = static_cast<int64_t>(o.F.size());
  }

 private:
  int32_t from(int32_t h) const { return F_[h / 3][h % 3]; }
  int32_t to(int32_t h) const { return F_[h / 3][h % 3 == 2 ? 0 : h % 3 + 1]; }
  static int32_t next(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int32_t prev(int32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  int32_t ccw(int32_t h) const { return twin_[prev(h)]; }

  void build_connectivity() {
    const int32_t n = static_cast<int32_t>(S_.size()), nh = static_cast<int32_t>(3 * F_.size());
    std::vector<int32_t> start(n + 1, 0), out_h(nh);
    for (const Tri& t : F_)
      for (int i = 0; i < 3; ++i) ++start[t[i] + 1];
    for (int32_t v = 0; v < n; ++v) start[v + 1] += start[v];
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t h = 0; h < nh; ++h) out_h[fill[from(h)]++] = h;
    twin_.assign(nh, -1);
    out_.assign(n, -1);
    deg_.assign(n, 0);
    mm::for_range(exec_, int32_t{0}, n, 4096, [&](int32_t lo, int32_t hi) {
      for (int32_t a = lo; a < hi; ++a) {
        deg_[a] = start[a + 1] - start[a];
        for (int32_t k = start[a]; k < start[a + 1]; ++k) {
          const int32_t h = out_h[k], b = to(h);
          out_[a] = h;
          for (int32_t m = start[b]; m < start[b + 1]; ++m)
            if (to(out_h[m]) == a) twin_[h] = out_h[m];
        }
      }
    });
    for (int32_t h = 0; h < nh; ++h)
      if (twin_[h] < 0) throw Error("simplify_two_ended: the overlay is not closed");
  }

  // Points: every vertex (attached when it is removed), and the midpoints of the overlay edges along
  // which an input bends, attached from the start: they lie on the input surfaces at both ends (the
  // sphere midpoint projects to the chord midpoint), so a face cutting across an input crease is
  // measured there. An edge is flat at an end when its two faces' normals agree to 1e-9 there (both
  // well-shaped: a sliver's normal is noise). Stored in Morton order of their sphere positions, so the
  // points of a face are mostly memory neighbours. Their sphere and end positions are kept apart, and a
  // one-ended run keeps one end.
  void attach_points() {
    const int32_t n = static_cast<int32_t>(S_.size());
    const int32_t nh = static_cast<int32_t>(twin_.size());
    std::vector<uint8_t> bent(nh, 0);
    mm::for_range(exec_, int32_t{0}, nh, 8192, [&](int32_t lo, int32_t hi) {
      for (int32_t h = lo; h < hi; ++h) {
        if (h > twin_[h]) continue;
        bool flat = true;
        for (int e = 0; e < ends_ && flat; ++e)
          flat = face_shape(e, h / 3) >= kTrustedShape && face_shape(e, twin_[h] / 3) >= kTrustedShape &&
                 unit_dot(normal(e, h / 3, -1, -1), normal(e, twin_[h] / 3, -1, -1)) > 1 - 1e-9;
        bent[h] = !flat;
      }
    });
    // The caller's points' faces first, so that their queries and locations are gone before the rest
    // is built; then every point's sphere position (for the order), and its end positions read from
    // where they come from as the points are placed: no copy of the inputs is held beside them.
    std::vector<int32_t> caller_face(opt_.points.size());
    if (!opt_.points.empty()) {  // the caller's points, attached to the face holding them on the sphere
      const SphereLocator locator(S_, F_);
      std::vector<Vec3> q(opt_.points.size());
      for (size_t i = 0; i < q.size(); ++i) q[i] = opt_.points[i].s;
      std::vector<Location> at;
      locate(locator, q, at, exec_);
      for (size_t i = 0; i < q.size(); ++i) caller_face[i] = at[i].face;
    }
    std::vector<int32_t> mid;  // the bent halfedges
    mid.reserve(std::count(bent.begin(), bent.end(), 1));
    for (int32_t h = 0; h < nh; ++h)
      if (bent[h]) mid.push_back(h);
    const int32_t nb = static_cast<int32_t>(mid.size());
    const size_t m = n + mid.size() + opt_.points.size();
    std::vector<Vec3> all_s;
    all_s.reserve(m);  // at once: growing by doubling would hold two copies at a time
    all_s.assign(S_.begin(), S_.end());
    for (int32_t h : mid) all_s.push_back(snap_to_sphere(S_[from(h)] + S_[to(h)]));
    for (const TwoEndedPoint& x : opt_.points) all_s.push_back(x.s);
    auto end_position = [&](int e, int32_t i) -> Vec3 {
      if (i < n) return P_[e][i];
      if (i < n + nb) return 0.5 * (P_[e][from(mid[i - n])] + P_[e][to(mid[i - n])]);
      return (opt_.points[i - n - nb].p[e] - centre_[e]) / diag_[e];
    };
    const std::vector<int32_t> order = spatial_order(all_s, std::vector<uint8_t>(m, 1));
    pts_s_.resize(m);
    for (int e = 0; e < ends_; ++e) pts_p_[e].resize(m);
    vpt_.assign(n, -1);
    head_.assign(F_.size(), -1);
    pnext_.assign(m, -1);
    for (int32_t k = 0; k < static_cast<int32_t>(order.size()); ++k) {
      const int32_t i = order[k];
      pts_s_[k] = all_s[i];
      for (int e = 0; e < ends_; ++e) pts_p_[e][k] = end_position(e, i);
      const int32_t f = i < n ? -1 : i < n + nb ? mid[i - n] / 3 : caller_face[i - n - nb];
      if (i < n) vpt_[i] = k;
      if (f >= 0) {
        pnext_[k] = head_[f];
        head_[f] = k;
      }
    }
  }

  // Cost of collapsing from(h) into to(h): both ends' summed quadrics at the kept vertex, plus the
  // length term.
  uint32_t cost_of(int32_t h) const {
    const int32_t u = from(h), v = to(h);
    if (pinned_[u]) return kNoEntry;
    double c = 0;
    for (int e = 0; e < ends_; ++e) {
      Quadric q = Q_[e][u];
      q.add(Q_[e][v]);
      c += q.eval(P_[e][v]) + length_[e] * (P_[e][u] - P_[e][v]).squaredNorm();
    }
    return cost_bits(c);
  }

  bool star_free(int32_t u) const {
    if (mark_[u] == tick_) return false;
    int32_t x = out_[u];
    do {
      if (mark_[to(x)] == tick_) return false;
      x = ccw(x);
    } while (x != out_[u]);
    return true;
  }

  void mark_star(int32_t u) {
    mark_[u] = tick_;
    int32_t x = out_[u];
    do {
      mark_[to(x)] = tick_;
      x = ccw(x);
    } while (x != out_[u]);
  }

  template <class F>
  void around(int32_t v, F&& f) const {  // f(halfedge) for each halfedge out of v
    const int32_t h0 = out_[v];
    int32_t x = h0;
    do {
      f(x);
      x = ccw(x);
    } while (x != h0);
  }

  bool link_ok(int32_t h, Scratch& s) const {
    const int32_t u = from(h), v = to(h), g = twin_[h];
    if (deg_[u] + deg_[v] - 4 < 3) return false;
    if (deg_[to(next(h))] <= 3 || deg_[to(next(g))] <= 3) return false;
    s.ring.clear();
    for (int32_t x = ccw(ccw(g)), i = 3; i < deg_[v]; ++i, x = ccw(x)) s.ring.push_back(to(x));
    for (int32_t x = ccw(ccw(h)), i = 3; i < deg_[u]; ++i, x = ccw(x))
      if (std::find(s.ring.begin(), s.ring.end(), to(x)) != s.ring.end()) return false;
    return true;
  }

  double face_shape(int e, int32_t f) const {
    const Tri& t = F_[f];
    return shape(P_[e][t[0]], P_[e][t[1]], P_[e][t[2]]);
  }

  // The normal (not unit) of face f at end e, with vertex u read as v.
  Vec3 normal(int e, int32_t f, int32_t u, int32_t v) const {
    const Tri& t = F_[f];
    const Vec3& a = P_[e][t[0] == u ? v : t[0]];
    const Vec3& b = P_[e][t[1] == u ? v : t[1]];
    const Vec3& c = P_[e][t[2] == u ? v : t[2]];
    return (b - a).cross(c - a);
  }

  // The old dihedral across the edge between faces f1 and f2 at end e, as a unit-normal dot product; +1
  // when either is a sliver (its normal is noise), which grants nothing.
  double old_dot(int e, int32_t f1, int32_t f2) const {
    if (face_shape(e, f1) < kTrustedShape || face_shape(e, f2) < kTrustedShape) return 1.0;
    return unit_dot(normal(e, f1, -1, -1), normal(e, f2, -1, -1));
  }

  // The geometric checks of h = u -> v on v's new fan: the faces N_i = (v, a_i, a_i+1) replacing the old
  // O_i = (u, a_i, a_i+1), i < j (s.fan), the dying faces D1 = (u, v, y1) and D2 = (v, u, yj) gone.
  // A new edge may fold below fold_dot only where the old edge it replaces was folded at least as much
  // (an input's own sharp crease): spoke v - a_i replaces u - a_i, spoke v - y1 the edges u - y1 and
  // v - y1 around D1 (v - yj likewise), and rim a_i - a_i+1 keeps its outer face R_i.
  Outcome fan_check(int32_t h, Scratch& s) const {
    const int32_t u = from(h), v = to(h), g = twin_[h];
    const int32_t j = deg_[u] - 2, d1 = h / 3, d2 = g / 3;
    const int32_t x1 = twin_[next(h)] / 3, x2 = twin_[prev(g)] / 3;  // beyond v - y1 and v - yj
    s.fan.clear();
    for (int32_t i = 0, x = ccw(h); i < j; ++i, x = ccw(x)) s.fan.push_back(x);
    for (int32_t x : s.fan)
      if (orient_sphere(S_[v], S_[to(x)], S_[to(next(x))]) <= 0) return kSphere;
    for (int e = 0; e < ends_; ++e) {
      auto fold_ok = [&](const Vec3& n1, const Vec3& n2, auto&& old) {
        // (1e-6 of slack: along a straight crease the new dihedral is the old one, up to rounding)
        return dot_at_least(n1, n2, opt_.fold_dot) || unit_dot(n1, n2) >= std::min(opt_.fold_dot, old() - 1e-6);
      };
      double worst = 2.0;  // the worst-shaped face of u's old star, when first needed
      auto worst_old = [&] {
        if (worst > 1.0)
          for (int32_t x = h, i = 0; i < deg_[u]; ++i, x = ccw(x)) worst = std::min(worst, face_shape(e, x / 3));
        return worst;
      };
      Vec3 prev_n = normal(e, x1, u, v);
      for (int32_t i = 0; i < j; ++i) {
        const int32_t x = s.fan[i], o = x / 3;
        const Vec3 n = normal(e, o, u, v);
        const Vec3 &pv = P_[e][v], &pa = P_[e][to(x)], &pb = P_[e][to(next(x))];
        const double l2 = n.squaredNorm(), e2 = (pa - pv).squaredNorm() + (pb - pa).squaredNorm() + (pv - pb).squaredNorm();
        if (!(l2 > 0)) return kShape;
        if (12 * l2 < opt_.min_shape * opt_.min_shape * e2 * e2 && shape(pv, pa, pb) < worst_old()) return kShape;
        const bool spoke = fold_ok(prev_n, n, [&] {
          if (i > 0) return old_dot(e, s.fan[i - 1] / 3, o);
          return std::min(old_dot(e, d1, o), old_dot(e, x1, d1));
        });
        const int32_t r = twin_[next(x)] / 3;
        if (!spoke || !fold_ok(n, normal(e, r, u, v), [&] { return old_dot(e, o, r); })) return kFold;
        prev_n = n;
      }
      const int32_t last = s.fan[j - 1] / 3;
      if (!fold_ok(prev_n, normal(e, x2, u, v), [&] { return std::min(old_dot(e, last, d2), old_dot(e, d2, x2)); }))
        return kFold;
    }
    return kAccepted;
  }

  // The error check of h = u -> v: the points of u's old star, and u itself, are re-attached to the
  // face of v's new fan whose wedge around v holds them on the sphere and measured there at both ends;
  // false when one lies beyond the tolerance. The choice goes to s.moved.
  bool error_ok(int32_t h, Scratch& s) const {
    const int32_t u = from(h), v = to(h), j = static_cast<int32_t>(s.fan.size());
    const double tol2 = opt_.tolerance * opt_.tolerance;
    s.spoke.resize(j + 1);
    for (int32_t i = 0; i <= j; ++i) s.spoke[i] = S_[v].cross(S_[i < j ? to(s.fan[i]) : to(next(s.fan[j - 1]))]);
    for (int e = 0; e < ends_; ++e) {
      s.plane[e].resize(j);
      s.side[e].resize(3 * j);
      for (int32_t i = 0; i < j; ++i) {
        const Vec3 n = normal(e, s.fan[i] / 3, u, v).normalized();
        const Vec3 &p0 = P_[e][v], &p1 = P_[e][to(s.fan[i])], &p2 = P_[e][to(next(s.fan[i]))];
        s.plane[e][i] = n;
        s.side[e][3 * i] = n.cross(p1 - p0), s.side[e][3 * i + 1] = n.cross(p2 - p1), s.side[e][3 * i + 2] = n.cross(p0 - p2);
      }
    }
    s.moved.clear();
    auto attach = [&](int32_t p) {
      const Vec3& ps = pts_s_[p];
      int32_t face = -1;
      double s0 = ps.dot(s.spoke[0]);
      for (int32_t i = 0; i < j && face < 0; ++i) {
        const double s1 = ps.dot(s.spoke[i + 1]);
        if (s0 >= 0 && s1 <= 0) face = i;
        s0 = s1;
      }
      if (face < 0) face = best_wedge(ps, s.spoke);  // rounding at a spoke
      const int32_t a = to(s.fan[face]), b = to(next(s.fan[face]));
      for (int e = 0; e < ends_; ++e) {
        // The plane distance, which is the triangle distance when the point projects inside.
        const Vec3 &p0 = P_[e][v], &p1 = P_[e][a], &p2 = P_[e][b], &x = pts_p_[e][p];
        const double d = s.plane[e][face].dot(x - p0);
        if (d * d > tol2) return false;
        const Vec3* side = &s.side[e][3 * face];
        if ((side[0].dot(x - p0) < 0 || side[1].dot(x - p1) < 0 || side[2].dot(x - p2) < 0) &&
            point_triangle_distance2(x, p0, p1, p2) > tol2)
          return false;
      }
      s.moved.push_back({p, face});
      return true;
    };
    if (!attach(vpt_[u])) return false;
    for (int32_t x = h, i = 0; i < deg_[u]; ++i, x = ccw(x))
      for (int32_t p = head_[x / 3]; p >= 0; p = pnext_[p])
        if (!attach(p)) return false;
    return true;
  }

  // The fan face whose spoke signs the point violates least.
  static int32_t best_wedge(const Vec3& x, const std::vector<Vec3>& spoke) {
    int32_t best = 0;
    double best_w = -INFINITY;
    for (int32_t i = 0; i + 1 < static_cast<int32_t>(spoke.size()); ++i) {
      const double w = std::min(x.dot(spoke[i]), -x.dot(spoke[i + 1]));
      if (w > best_w) best_w = w, best = i;
    }
    return best;
  }

  // Every check but the one against this pass's other collapses.
  Outcome check(int32_t h, Scratch& s) const {
    if (!link_ok(h, s)) return kLink;
    const Outcome o = fan_check(h, s);
    if (o != kAccepted) return o;
    if (!error_ok(h, s)) return kError;
    return intersection_free(h, s) ? kAccepted : kIntersect;
  }

  void insert(int e, int32_t f, FaceGrid& grid) const {
    const Tri& t = F_[f];
    const Vec3 &a = P_[e][t[0]], &b = P_[e][t[1]], &c = P_[e][t[2]];
    grid.insert(f, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c));
  }

  // Some face of from(h)'s old star meets g (exact): a new face may meet g where the star it replaces
  // already did, so an input's own intersections stay, in pieces, without blocking the collapses there.
  bool star_meets(int32_t h, const Vec3* P, const Tri& g) const {
    int32_t x = h;
    for (int32_t i = 0; i < deg_[from(h)]; ++i, x = ccw(x)) {
      const Tri& t = F_[x / 3];
      if (!collinear(P[t[0]], P[t[1]], P[t[2]]) && faces_intersect(P, t, g)) return true;
    }
    return false;
  }

  // The new faces of h's fan at end e into s.fresh, their boxes into s.lo, s.hi, and the fan's box into
  // lo, hi; false if one is collinear.
  bool fan_faces(int32_t h, Scratch& s, const Vec3* P, Vec3& lo, Vec3& hi) const {
    const int32_t v = to(h), j = static_cast<int32_t>(s.fan.size());
    s.fresh.resize(j), s.lo.resize(j), s.hi.resize(j);
    lo = hi = P[v];
    for (int32_t i = 0; i < j; ++i) {
      const Tri& t = s.fresh[i] = {v, to(s.fan[i]), to(next(s.fan[i]))};
      if (collinear(P[t[0]], P[t[1]], P[t[2]])) return false;
      s.lo[i] = P[t[0]].cwiseMin(P[t[1]]).cwiseMin(P[t[2]]), s.hi[i] = P[t[0]].cwiseMax(P[t[1]]).cwiseMax(P[t[2]]);
      lo = lo.cwiseMin(s.lo[i]), hi = hi.cwiseMax(s.hi[i]);
    }
    return true;
  }

  // Some new face of h's fan (s.fresh, boxes s.lo, s.hi, fan box lo, hi) meets face g, which shares no
  // vertex with from(h), where no face of the old star met g already.
  bool fan_meets(int32_t h, const Scratch& s, const Vec3* P, const Vec3& lo, const Vec3& hi, const Tri& g) const {
    const Vec3 glo = P[g[0]].cwiseMin(P[g[1]]).cwiseMin(P[g[2]]), ghi = P[g[0]].cwiseMax(P[g[1]]).cwiseMax(P[g[2]]);
    if ((glo.array() > hi.array()).any() || (ghi.array() < lo.array()).any()) return false;
    bool tested = false;
    for (size_t i = 0; i < s.fresh.size(); ++i) {
      if ((glo.array() > s.hi[i].array()).any() || (ghi.array() < s.lo[i].array()).any()) continue;
      if (!tested) {
        tested = true;
        if (collinear(P[g[0]], P[g[1]], P[g[2]])) return false;  // a degenerate face meets nothing by this rule
      }
      if (faces_intersect(P, s.fresh[i], g)) return !star_meets(h, P, g);
    }
    return false;
  }

  // No face of v's new fan (s.fan) meets, at either end, a face outside u's old star other than by a
  // shared vertex or edge (unless a face of the old star met it too) (kernels/tri_tri.hpp
  // faces_intersect, CGAL's rule, exact), nor a non-adjacent face of the fan itself. The candidates come
  // from the grids (one per end; the fan itself only at an end left out of check_intersections).
  bool intersection_free(int32_t h, Scratch& s) const {
    const int32_t u = from(h), j = static_cast<int32_t>(s.fan.size());
    for (int e = 0; e < ends_; ++e) {
      const Vec3* P = P_[e].data();
      Vec3 lo, hi;
      if (!fan_faces(h, s, P, lo, hi)) return false;
      for (int32_t i = 0; i < j; ++i)
        for (int32_t k = i + 2; k < j; ++k)
          if (faces_intersect(P, s.fresh[i], s.fresh[k])) return false;
      if (!check_[e] || !in_zone(e, lo, hi)) continue;
      // Each face once: a per-thread stamp per face slot (faces are never added).
      thread_local std::vector<uint32_t> seen;
      thread_local uint32_t stamp = 0;
      if (seen.size() != F_.size()) seen.assign(F_.size(), 0), stamp = 0;
      if (++stamp == 0) std::fill(seen.begin(), seen.end(), 0), stamp = 1;
      s.near.clear();
      grid_[e].query(lo, hi, [&](int32_t f) {
        if (seen[f] != stamp) seen[f] = stamp, s.near.push_back(f);
      });
      for (int32_t f : s.near) {
        const Tri& g = F_[f];
        if (fdead_[f] || g[0] == u || g[1] == u || g[2] == u) continue;  // dead, or replaced by the fan
        if (fan_meets(h, s, P, lo, hi, g)) return false;
      }
    }
    return true;
  }

  // The accepted candidates of this pass (taken[i] with outcome[i] accepted) before candidate k whose
  // new faces meet one of k's at a checked end, into scratch_[k].conflicts. The fans of a pass share no
  // vertex (their stars are disjoint), and a candidate's old star stays as it is until it is applied,
  // so each test gives the same answer whichever collapses were applied before it. The pairs to test are
  // those whose fan boxes overlap (a sweep along x); few are, and fewer meet.
  void find_conflicts(const std::vector<int32_t>& taken, const std::vector<uint8_t>& outcome) {
    accepted_.clear();
    for (size_t i = 0; i < taken.size(); ++i) {
      scratch_[i].conflicts.clear();
      if (outcome[i] == kAccepted) accepted_.push_back(static_cast<int32_t>(i));
    }
    const size_t n = accepted_.size();
    for (int e = 0; e < 2; ++e) {
      if (!check_[e]) continue;
      const std::vector<Vec3>& P = P_[e];
      fan_lo_.resize(n), fan_hi_.resize(n);
      mm::for_range(exec_, size_t{0}, n, 256, [&](size_t lo, size_t hi) {
        for (size_t a = lo; a < hi; ++a) {
          const int32_t i = accepted_[a], h = taken[i];
          Vec3 l = P[to(h)], u = l;
          for (int32_t x : scratch_[i].fan) l = l.cwiseMin(P[to(x)]), u = u.cwiseMax(P[to(x)]);
          const Vec3& last = P[to(next(scratch_[i].fan.back()))];
          fan_lo_[a] = l.cwiseMin(last), fan_hi_[a] = u.cwiseMax(last);
        }
      });
      sweep_.resize(n);
      for (size_t a = 0; a < n; ++a) sweep_[a] = static_cast<int32_t>(a);
      std::sort(sweep_.begin(), sweep_.end(), [&](int32_t a, int32_t b) {
        return fan_lo_[a][0] != fan_lo_[b][0] ? fan_lo_[a][0] < fan_lo_[b][0] : a < b;
      });
      pairs_.clear();  // (later, earlier) as indices into accepted_
      for (size_t q = 0; q < n; ++q)
        for (size_t r = q + 1; r < n && fan_lo_[sweep_[r]][0] <= fan_hi_[sweep_[q]][0]; ++r) {
          const int32_t a = sweep_[q], b = sweep_[r];
          const bool apart =
              (fan_lo_[a].array() > fan_hi_[b].array()).any() || (fan_lo_[b].array() > fan_hi_[a].array()).any();
          if (!apart) pairs_.push_back(a < b ? std::pair{b, a} : std::pair{a, b});
        }
      std::sort(pairs_.begin(), pairs_.end());
      groups_.clear();  // where each later candidate's pairs start
      for (size_t q = 0; q < pairs_.size(); ++q)
        if (q == 0 || pairs_[q].first != pairs_[q - 1].first) groups_.push_back(static_cast<int32_t>(q));
      groups_.push_back(static_cast<int32_t>(pairs_.size()));
      mm::for_range(exec_, size_t{0}, groups_.size() - 1, 16, [&](size_t lo, size_t hi) {
        for (size_t g = lo; g < hi; ++g) {
          const int32_t k = accepted_[pairs_[groups_[g]].first];
          Scratch& s = scratch_[k];
          Vec3 flo, fhi;
          fan_faces(taken[k], s, P.data(), flo, fhi);  // none is collinear: the check passed
          for (int32_t q = groups_[g]; q < groups_[g + 1]; ++q) {
            const int32_t i = accepted_[pairs_[q].second], v = to(taken[i]);
            for (int32_t x : scratch_[i].fan)
              if (fan_meets(taken[k], s, P.data(), flo, fhi, {v, to(x), to(next(x))})) {
                s.conflicts.push_back(i);
                break;
              }
          }
        }
      });
    }
  }

  void collapse(int32_t h, const Scratch& s) {
    const int32_t u = from(h), v = to(h), g = twin_[h];
    const int32_t y1 = to(next(h)), yj = to(next(g));
    // The old star's point lists emptied, then refilled from the checks' choice.
    for (int32_t x = h, i = 0; i < deg_[u]; ++i, x = ccw(x)) head_[x / 3] = -1;
    for (const auto& [p, i] : s.moved) {
      const int32_t f = s.fan[i] / 3;
      pnext_[p] = head_[f];
      head_[f] = p;
    }
    int32_t x = h;
    do {
      F_[x / 3][x % 3] = v;
      x = ccw(x);
    } while (x != h);
    const int32_t t1 = twin_[next(h)], t2 = twin_[prev(h)];
    const int32_t t3 = twin_[next(g)], t4 = twin_[prev(g)];
    twin_[t1] = t2, twin_[t2] = t1;
    twin_[t3] = t4, twin_[t4] = t3;
    out_[v] = t2, out_[y1] = t1, out_[yj] = t3, out_[u] = -1;
    deg_[v] += deg_[u] - 4, --deg_[y1], --deg_[yj];
    fdead_[h / 3] = fdead_[g / 3] = 1;
    for (int32_t d : {h, next(h), prev(h), g, next(g), prev(g)}) cost_[d] = kNoEntry;
    queued_[u] = kNoKey;
    for (int e = 0; e < ends_; ++e) Q_[e][v].add(Q_[e][u]);
  }

  const TwoEndedOptions& opt_;
  const Exec& exec_;
  const int ends_;                   // the ends checked: 1 when one_ended
  bool check_[2] = {false, false};   // the exact intersection check, per end
  bool zoned_[2] = {false, false};   // ... only on fans that meet zone_[e] (TwoEndedOptions::check_near)
  FaceGrid zone_[2];
  Vec3 centre_[2];                   // each end's bounding-box centre and diagonal: P_ = (p - centre) / diag
  double diag_[2] = {1.0, 1.0};
  std::vector<int32_t> order_;  // internal vertex -> overlay vertex
  std::vector<Vec3> S_, P_[2];  // sphere; the ends (one when one-ended), centred and divided by their bbox diagonal
  std::vector<Quadric> Q_[2];
  double length_[2] = {0, 0};
  std::vector<Tri> F_;
  std::vector<int32_t> twin_, out_, deg_, head_, pnext_, vpt_, dirty_;
  std::vector<uint8_t> fdead_, pinned_, refused_;
  std::vector<uint32_t> cost_, mark_;
  std::vector<uint8_t> hmark_;  // halfedges in dirty_, cleared once their costs are new
  uint32_t tick_ = 0;
  // The min-heap of (cost bits << 32 | halfedge); each vertex's live key; push()'s keys.
  std::vector<uint64_t> heap_, queued_, keys_;
  std::vector<Vec3> pts_s_, pts_p_[2];  // the points: sphere; source end, target end (two-ended only)
  FaceGrid grid_[2];                        // per end: the live faces
  // find_conflicts(): the pass's accepted candidates, their fan boxes, their sweep order, the pairs
  std::vector<int32_t> accepted_, sweep_, groups_;
  std::vector<Vec3> fan_lo_, fan_hi_;
  std::vector<std::pair<int32_t, int32_t>> pairs_;
  int64_t grid_faces_ = 0;                  // faces at the last rebuild
  std::vector<Scratch> scratch_;            // per candidate of a pass
};

}  // namespace

TwoEndedEstimate estimate_two_ended(int64_t source_vertices, int64_t source_faces, int64_t target_vertices,
                                    int64_t target_faces) {
  const double edges_s = 1.5 * static_cast<double>(source_faces), edges_t = 1.5 * static_cast<double>(target_faces);
  TwoEndedEstimate e;
  e.overlay_vertices = source_vertices + target_vertices + std::llround(3.5 * std::sqrt(edges_s * edges_t));
  e.bytes = 2200.0 * static_cast<double>(e.overlay_vertices);
  return e;
}

TwoEndedReport simplify_two_ended(Overlay& o, const TwoEndedOptions& opt, const Exec& exec) {
  const Timer t;
  TwoEndedReport r;
  r.vertices_before = static_cast<int64_t>(o.S.size());
  TwoEnded s(o, opt, exec);
  // Copied into s, and written again by finish(): not held through the run (o is unspecified if the
  // run throws).
  std::vector<Tri>().swap(o.F);
  std::vector<Vec3>().swap(o.S);
  s.run(r);
  s.finish(o, r);
  r.seconds = t.seconds();
  return r;
}

}  // namespace mm
