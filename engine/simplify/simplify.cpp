// Paper 3.2: QEM edge-collapse simplification (Garland and Heckbert 1997) restricted to mesh edges.
//
// Structure: a dynamic halfedge mesh on flat arrays (halfedge h = 3f+i from F[f][i] to F[f][i+1], twin,
// one outgoing halfedge and the degree per vertex); a collapse kills two faces, relinks four twins and
// renames the removed vertex in its fan. Quadrics are the area-weighted face plane quadrics summed per
// vertex. Two phases: batch passes while the mesh has more than kBatchFloor vertices (the live
// edges sorted by cost, radix, once per pass, and taken in that order, skipping edges re-costed during the
// pass; meshoptimizer's idea, with exact costs for every untouched edge), then a queue. The queue is a
// binary min-heap of 64-bit keys (float cost bits << 32 | halfedge; cost ties break
// by halfedge index, so runs are deterministic) with lazy deletion and lazy re-keying. Each halfedge has a
// slot: `cost`, the edge's current cost if h is the edge's canonical halfedge (else none), and `queued`,
// the key of its one live heap entry (else none). Entries are versioned by that key: a popped entry whose
// key differs from `queued` is superseded. A re-costed edge is pushed only when its cost drops below its
// queued key; when it grew, the old entry stays and is re-pushed with the current cost when popped. A
// popped live entry that fails the checks is parked; the parked entries are re-queued when the heap runs
// dry, and the run ends when a whole re-queue round yields no collapse. Internally vertices are numbered
// along a Morton curve (the loop is bound by memory latency); record and result use the input numbering.
// On the parallel path the edges' costs are computed side by side (the first ones, and the re-costed ones
// before each batch pass and before the queue): each edge's alone, so the result is the serial one bit
// for bit; so is each batch pass's sorted snapshot (a stable radix sort, chunks side by side). With
// SimplifyOptions::chunked, on a mesh of 65536 vertices or more, the first batch passes run in chunks of
// the vertices side by side (below);
// the serial path runs the same chunks one after the other, so its result is the parallel one too.
//
// A collapse of edge (r -> k) into position p is accepted only if
//   - link condition: the common neighbours of r and k are exactly the two opposite vertices;
//   - degrees stay >= 3 (k's new degree deg r + deg k - 4, the opposite vertices lose one each);
//   - (geometric mode) no face of the two fans turns by more than acos(kMinCos) = 72.5 degrees (flips and
//     folds) and none gets a quality 4 sqrt(3) area / sum(edge^2) below kMinQuality = 0.02 (needles);
//   - at least max(min_vertices, target_vertices, 4) vertices remain.
// The link condition keeps the mesh a closed, 2-manifold genus-0 simplicial surface at every step.
// Placement: the quadric minimiser when the 3x3 system is well conditioned (|det A| > 1e-9 (tr A / 3)^3)
// and lies within |ab| of the edge midpoint, else the best of the two endpoints and the midpoint.
//
// Error rule (paper's T_err over `window` collapses): after every block of `window` collapses the block's
// start M' is compared with its end M'':
//   MSE(M', M'') = (1 / |V(M')|) sum over vertices v of M' of d(v, M'')^2,
// where d is 0 for a vertex untouched by the block and, for a vertex removed or moved in the block, the
// exact distance from its M' position to the fan (incident faces) in M'' of the vertex that now
// represents it (the end of its removed -> kept chain): an upper bound of the distance to M'' that
// only looks at the changed region, so the cost is O(window * degree). When MSE > T_err the block is
// undone (positions from the record, connectivity by vertex splits) and the result is M', the last
// version before the variation became important; last_mse reports the failing block's figure. A run
// that ends inside a block (target, floor, no valid collapse) judges that shorter block the same way.
//
// simplify_further adds a topology-only fallback: when the geometric checks leave no valid collapse, it
// keeps collapsing with only the link and degree conditions (geometry does not matter on that path).
// Every genus-0 closed triangulation except the tetrahedron has an edge satisfying the link condition
// (Steinitz), so a tetrahedron is always reachable.
#include "engine/simplify/simplify.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/spatial_order.hpp"
#include "engine/simplify/quadric.hpp"

namespace mm {
namespace {

constexpr double kMinCos = 0.3;       // faces may turn by up to acos(0.3) = 72.5 degrees
constexpr double kMinQuality = 0.02;  // 4 sqrt(3) area / sum(edge^2); 1 for an equilateral triangle
// Batch passes run down to kBatchFloor vertices (whatever the target, so that a run to N vertices is a
// prefix of every run to fewer where no chunk's cap binds), each taking at most half of the vertices
// above it, while that is at least kMinBatch. Measured on Armadillo and horse at 2000 and 500
// vertices: Hausdorff within 1.25x of CGAL's; batching further down, or whole passes, broke that bound
// at 2000 vertices.
constexpr int32_t kBatchFloor = 5000;
constexpr int32_t kMinBatch = 64;
// Chunked batch passes (the parallel QEM, SimplifyOptions::chunked): a mesh of at least kChunkedMesh
// vertices is cut into chunks of consecutive internal (Morton) numbers, max(kChunkMin, n / kMaxChunks)
// each, fixed for the run.
// While at least kChunkedFloor vertices live, a pass runs each chunk's own edges side by side, in cost
// order up to the pass's cost bound (the cost of the sorted edge at rank (edges per collapse of the last
// pass) x goal, so that about `goal` collapse) and at most the chunk's share of the vertices above the
// target. A chunk takes only collapses whose two rings lie in it: their stars are disjoint from every
// other chunk's, so the chunks' collapses commute, their records merged in chunk order are one valid
// sequence, and the result does not depend on the schedule. The edges across chunks, and those deferred
// for a ring outside, follow in one sequence in cost order up to the same bound. The error rule judges
// each chunk's collapses in blocks of `window`; a failing block undoes itself and every later chunk's
// part of the pass. Measured on the 1M-vertex armadillo and horse at 100000, 50000, 20000, 10000, 2000
// and 500 vertices (plain QEM): Hausdorff 0.26-1.51x the plain passes', higher in 8 of 12, so it is an
// option; paper-size meshes stay on the plain passes whatever it says.
constexpr int32_t kChunkMin = 8192;
constexpr int32_t kMaxChunks = 32;
constexpr int32_t kChunkedMesh = 65536;   // smaller meshes: the plain passes only
constexpr int32_t kChunkedFloor = 32768;  // below it the plain passes: the last ones decide the quality

// Placement for an edge with endpoint positions pa, pb and summed quadric q; returns the cost.
double place(const Quadric& q, const Vec3& pa, const Vec3& pb, Vec3& x) {
  const double* a = q.a;
  const double c00 = a[3] * a[5] - a[4] * a[4], c01 = a[2] * a[4] - a[1] * a[5],
               c02 = a[1] * a[4] - a[2] * a[3];
  const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
  const double tr = (a[0] + a[3] + a[5]) / 3;
  if (std::abs(det) > 1e-9 * tr * tr * tr) {
    const double c11 = a[0] * a[5] - a[2] * a[2], c12 = a[1] * a[2] - a[0] * a[4],
                 c22 = a[0] * a[3] - a[1] * a[1];
    const double* b = q.b;
    const Vec3 s(-(c00 * b[0] + c01 * b[1] + c02 * b[2]) / det,
                 -(c01 * b[0] + c11 * b[1] + c12 * b[2]) / det,
                 -(c02 * b[0] + c12 * b[1] + c22 * b[2]) / det);
    if ((s - 0.5 * (pa + pb)).squaredNorm() <= (pa - pb).squaredNorm()) {
      x = s;
      return std::max(q.c + b[0] * s[0] + b[1] * s[1] + b[2] * s[2], 0.0);  // Q(s) = c + b.s as A s = -b
    }
  }
  const Vec3 mid = 0.5 * (pa + pb);
  const double ea = q.eval(pa), eb = q.eval(pb), em = q.eval(mid);
  if (ea <= eb && ea <= em) {
    x = pa;
    return std::max(ea, 0.0);
  }
  x = eb <= em ? pb : mid;
  return std::max(std::min(eb, em), 0.0);
}

double point_triangle_d2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Ericson, Real-Time Collision Detection 5.1.5.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ap - ab * (d1 / (d1 - d3))).squaredNorm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ap - ac * (d2 / (d2 - d6))).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return (bp - (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))).squaredNorm();
  const double den = 1 / (va + vb + vc);
  return (ap - ab * (vb * den) - ac * (vc * den)).squaredNorm();
}

constexpr uint32_t kNoEntry = 0xffffffffu;  // a NaN pattern, never a cost
constexpr uint32_t kDirty = 0xfffffffeu;    // batch passes: cost to compute at the next snapshot
constexpr size_t kNone = ~size_t{0};

uint32_t cost_bits(double cost) {
  const float c = std::isfinite(cost) ? static_cast<float>(cost) : FLT_MAX;  // cost >= 0
  uint32_t b;
  std::memcpy(&b, &c, 4);
  return b;
}

// Twins of the halfedges of a closed, consistently oriented mesh (the input is validated).
std::vector<int32_t> build_twins(const std::vector<Tri>& F, int32_t nv) {
  const int32_t nh = static_cast<int32_t>(3 * F.size());
  std::vector<int32_t> start(nv + 1, 0), out_h(nh), out_to(nh), twin(nh, -1);
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i) ++start[t[i] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  for (int32_t f = 0; f < static_cast<int32_t>(F.size()); ++f)
    for (int i = 0; i < 3; ++i) {
      const int32_t k = fill[F[f][i]]++;
      out_h[k] = 3 * f + i;
      out_to[k] = F[f][i == 2 ? 0 : i + 1];
    }
  for (int32_t a = 0; a < nv; ++a)  // each edge once, from its smaller end; both halfedges at once
    for (int32_t k = start[a]; k < start[a + 1]; ++k) {
      const int32_t b = out_to[k];
      if (b < a) continue;
      for (int32_t m = start[b]; m < start[b + 1]; ++m)
        if (out_to[m] == a) {
          twin[out_h[k]] = out_h[m];
          twin[out_h[m]] = out_h[k];
          break;
        }
    }
  for (int32_t h = 0; h < nh; ++h)
    if (twin[h] < 0) throw Error("simplify: the mesh is not closed (halfedge " + std::to_string(h) + ")");
  return twin;
}

// The dynamic mesh works in its own vertex numbering (spatial_order) and face order (by smallest
// corner); the record and the result are written in the input's numbering.
class Collapser {
  // Where a collapse writes its record, collapse lists, marks' tick and vertex count: the run's own
  // (main_), or a chunk's in a chunked pass, merged into the run's after it.
  struct Lane {
    CollapseRecord* rec;
    std::vector<int32_t>*rem, *kept;
    size_t rec0;  // rec's size at rem[0]
    uint32_t tick;
    int32_t* alive;
  };
  struct Chunk {  // a chunk's pass, its buffers kept from pass to pass
    CollapseRecord rec;
    std::vector<int32_t> rem, kept;
    std::vector<uint64_t> deferred;  // its edges met with a ring outside it, in cost order
    int32_t removed = 0;             // minus the vertices it removed (its lane's count)
    int32_t done = 0;
    size_t failed = 0;               // its failing block's start (kNone: none)
    double mse = 0.0;
  };

 public:
  Collapser(SimplifyResult& s, const std::vector<Tri>& F, const SimplifyOptions& opt, const Exec& exec)
      : s_(s), rec0_(s.record.size()), exec_(exec), record_(opt.record) {
    const std::vector<int32_t>& pinned = opt.pinned;
    const int32_t n_in = static_cast<int32_t>(s.V.size());
    {
      std::vector<uint8_t> used(n_in, 0);
      for (const Tri& t : F) used[t[0]] = used[t[1]] = used[t[2]] = 1;
      order_ = spatial_order(s.V, used);
    }
    const int32_t nv = static_cast<int32_t>(order_.size());
    s.alive.assign(n_in, 0);  // finish() sets the live ones
    {
      std::vector<int32_t> inv(n_in, -1), start(nv + 1, 0);
      P_.resize(nv);
      for (int32_t i = 0; i < nv; ++i) inv[order_[i]] = i, P_[i] = s.V[order_[i]];
      for (const Tri& t : F) ++start[std::min({inv[t[0]], inv[t[1]], inv[t[2]]}) + 1];
      for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
      F_.resize(F.size());
      for (const Tri& t : F) {
        const Tri u = {inv[t[0]], inv[t[1]], inv[t[2]]};
        F_[start[std::min({u[0], u[1], u[2]})]++] = u;
      }
    }
    twin_ = build_twins(F_, nv);
    if (!pinned.empty()) {
      std::vector<int32_t> inv(n_in, -1);
      for (int32_t i = 0; i < nv; ++i) inv[order_[i]] = i;
      pinned_.assign(nv, 0);
      for (int32_t v : pinned)
        if (v >= 0 && v < n_in && inv[v] >= 0) pinned_[inv[v]] = 1;
    }
    out_.assign(nv, -1);
    for (int32_t h = 0; h < static_cast<int32_t>(twin_.size()); ++h) out_[from(h)] = h;
    deg_.assign(nv, 0);
    Q_.assign(nv, Quadric{});
    double area = 0.0;
    for (const Tri& t : F_) {
      const Quadric q = plane_quadric(P_[t[0]], P_[t[1]], P_[t[2]], area);
      for (int i = 0; i < 3; ++i) {
        ++deg_[t[i]];
        Q_[t[i]].add(q);
      }
    }
    length_ = opt.length_weight * area / static_cast<double>(std::max<size_t>(F_.size(), 1));
    fdead_.assign(F_.size(), 0);
    slot_.assign(twin_.size(), Slot{});
    mark_.assign(nv, 0);
    removed_at_.assign(nv, -1);
    alive_count_ = nv;
    chunk_size_ = std::max(kChunkMin, (nv + kMaxChunks - 1) / kMaxChunks);
    chunks_ = opt.chunked && nv >= kChunkedMesh ? (nv + chunk_size_ - 1) / chunk_size_ : 1;
    if (chunks_ > 1) {
      chunk_alive_.assign(chunks_, 0);
      for (int32_t v = 0; v < nv; ++v) ++chunk_alive_[v / chunk_size_];
      chunk_.resize(chunks_);
    }
    CollapseRecord& rec = s.record;
    if (record_) {
      for (auto* v : {&rec.removed, &rec.kept}) v->reserve(v->size() + nv);
      for (auto* v : {&rec.removed_pos, &rec.kept_before, &rec.kept_after}) v->reserve(v->size() + nv);
      rec.ring_offset.reserve(rec.ring_offset.size() + nv);
      rec.ring.reserve(rec.ring.size() + 7 * static_cast<size_t>(nv));
    }
    rem_.reserve(nv), kept_.reserve(nv);
    mm::for_range(exec_, int32_t(0), static_cast<int32_t>(twin_.size()), 4096, [&](int32_t lo, int32_t hi) {
      for (int32_t h = lo; h < hi; ++h)
        if (h < twin_[h]) slot_[h].cost = cost_of(h);
    });
  }

  // Runs collapses until a stop rule fires; returns why.
  StopReason run(const SimplifyOptions& opt, bool topology_fallback) {
    const int32_t floor = std::max({opt.min_vertices, opt.target_vertices, 4});
    const bool rule = opt.use_error_rule && opt.window > 0;
    size_t block_start = s_.record.size();
    int32_t block_vertices = alive_count_;
    bool geometric = true;
    int32_t collapses_since_refill = 1;
    StopReason stop = StopReason::TargetReached;  // the target or the min_vertices floor
    // After each collapse: the error rule at a block boundary; true when it stops the run.
    auto rule_stops = [&] {
      if (!rule || static_cast<int32_t>(s_.record.size() - block_start) != opt.window) return false;
      s_.last_mse = block_mse(block_start, block_vertices, main_);
      if (s_.last_mse > opt.max_error) {
        undo_block(block_start);
        return true;
      }
      block_start = s_.record.size();
      block_vertices = alive_count_;
      return false;
    };
    // Batch passes while far above the floor: the live edges sorted by cost once per pass and taken in
    // that order, skipping those re-costed by an earlier collapse of the pass (their entry is stale),
    // at most half of the vertices above kBatchFloor per pass. Edges not re-costed keep their exact
    // cost, so the order differs from the heap's only near this pass's collapses.
    batching_ = true;
    int32_t done = 0;
    // The keys in order, skipping those re-costed since, up to `limit` collapses of the pass; true when
    // the error rule stops the run.
    auto take = [&](const std::vector<uint64_t>& keys, int32_t limit) {
      for (size_t i = 0; i < keys.size() && done < limit && alive_count_ > floor; ++i) {
        const int32_t h = static_cast<int32_t>(keys[i] & 0xffffffffu);
        if (slot_[h].cost != static_cast<uint32_t>(keys[i] >> 32) || !try_collapse(h, true, main_)) continue;
        ++done;
        if (rule_stops()) return true;
      }
      return false;
    };
    while (alive_count_ > floor && (alive_count_ - kBatchFloor) / 2 >= kMinBatch) {
      snapshot();
      const int32_t goal = (alive_count_ - kBatchFloor) / 2;
      done = 0;
      if (chunks_ > 1 && alive_count_ >= kChunkedFloor) {
        const size_t failed = chunked_pass(goal, floor, opt, done);
        if (failed != kNone) {
          undo_block(failed);
          return StopReason::ErrorThreshold;
        }
        block_start = s_.record.size();  // the chunks judged their own blocks
        block_vertices = alive_count_;
        if (take(border_, std::numeric_limits<int32_t>::max())) return StopReason::ErrorThreshold;
      } else if (take(snap_, goal)) {
        return StopReason::ErrorThreshold;
      }
      if (done == 0) break;
    }
    batching_ = false;
    clean();
    build_heap();
    while (alive_count_ > floor) {
      if (heap_.empty()) {
        if (collapses_since_refill == 0) {
          if (!topology_fallback || !geometric) {
            stop = StopReason::NoValidCollapse;
            break;
          }
          geometric = false;
        }
        refill();
        collapses_since_refill = 0;
        continue;
      }
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>{});
      const uint64_t e = heap_.back();
      heap_.pop_back();
      if (!heap_.empty()) __builtin_prefetch(&slot_[heap_[0] & 0xffffffffu]);  // the next pop's slot
      const int32_t h = static_cast<int32_t>(e & 0xffffffffu);
      const uint32_t c = static_cast<uint32_t>(e >> 32);
      Slot& sl = slot_[h];
      if (sl.queued != c) continue;  // superseded
      if (sl.cost != c) {            // edge gone (kNoEntry) or its cost grew: re-key
        sl.queued = kNoEntry;
        if (sl.cost != kNoEntry) push(sl.cost, h);
        continue;
      }
      sl.queued = kNoEntry;
      if (!try_collapse(h, geometric, main_)) {
        parked_.push_back(e);
        continue;
      }
      ++collapses_since_refill;
      if (rule_stops()) return StopReason::ErrorThreshold;
    }
    if (rule && s_.record.size() > block_start) {  // the unfinished last block is judged too
      const double mse = block_mse(block_start, block_vertices, main_);
      if (mse > opt.max_error) {
        s_.last_mse = mse;
        undo_block(block_start);
        return StopReason::ErrorThreshold;
      }
    }
    return stop;
  }

  // Writes positions, liveness, the live faces (in internal face order) and the count into the result.
  void finish() {
    for (int32_t i = 0; i < static_cast<int32_t>(order_.size()); ++i) {
      s_.V[order_[i]] = P_[i];
      s_.alive[order_[i]] = out_[i] >= 0;
    }
    s_.F.clear();
    for (size_t f = 0; f < F_.size(); ++f)
      if (!fdead_[f]) s_.F.push_back({order_[F_[f][0]], order_[F_[f][1]], order_[F_[f][2]]});
    s_.vertices = alive_count_;
  }

 private:
  int32_t from(int32_t h) const { return F_[h / 3][h % 3]; }
  int32_t to(int32_t h) const { return F_[h / 3][h % 3 == 2 ? 0 : h % 3 + 1]; }
  static int32_t next(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int32_t prev(int32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  int32_t ccw(int32_t h) const { return twin_[prev(h)]; }

  static uint64_t key(uint32_t c, int32_t h) { return (static_cast<uint64_t>(c) << 32) | static_cast<uint32_t>(h); }

  // The edge's quadric: the endpoints' plane quadrics, plus length_ (|x - a|^2 + |x - b|^2) when the
  // length term is on (memoryless: current positions).
  Quadric edge_quadric(int32_t a, int32_t b) const {
    Quadric q = Q_[a];
    q.add(Q_[b]);
    if (length_ > 0.0) {
      const Vec3 &pa = P_[a], &pb = P_[b];
      q.a[0] += 2 * length_, q.a[3] += 2 * length_, q.a[5] += 2 * length_;
      for (int i = 0; i < 3; ++i) q.b[i] -= length_ * (pa[i] + pb[i]);
      q.c += length_ * (pa.squaredNorm() + pb.squaredNorm());
    }
    return q;
  }

  uint32_t cost_of(int32_t h) const {
    const int32_t a = from(h), b = to(h);
    const Quadric q = edge_quadric(a, b);
    Vec3 x;
    return cost_bits(place(q, P_[a], P_[b], x));
  }

  void push(uint32_t c, int32_t h) {
    slot_[h].queued = c;
    heap_.push_back(key(c, h));
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>{});
  }

  // Re-costs the edge of h, making h its canonical halfedge; queues it unless its queued key is <= the
  // new cost (kNoEntry is above every cost).
  void update(int32_t h) {
    slot_[twin_[h]].cost = kNoEntry;
    if (batching_) {  // re-costed once, at the next snapshot, however often touched in this pass
      slot_[h].cost = kDirty;
      return;
    }
    const uint32_t c = cost_of(h);
    slot_[h].cost = c;
    if (slot_[h].queued > c) push(c, h);
  }

  // Costs of the edges touched since the last snapshot.
  void clean() {
    mm::for_range(exec_, int32_t(0), static_cast<int32_t>(slot_.size()), 4096, [&](int32_t lo, int32_t hi) {
      for (int32_t h = lo; h < hi; ++h)
        if (slot_[h].cost == kDirty) slot_[h].cost = cost_of(h);
    });
  }

  // snap_: the keys of the live edges (their canonical halfedge's cost), ascending. LSD radix sort of
  // the 32 cost bits in 4 passes over keys listed in halfedge order (ties stay in halfedge order).
  void snapshot() {
    clean();
    if (!exec_.serial) return snapshot_side_by_side();
    snap_.clear();
    for (int32_t h = 0; h < static_cast<int32_t>(slot_.size()); ++h)
      if (slot_[h].cost != kNoEntry) snap_.push_back(key(slot_[h].cost, h));
    snap_tmp_.resize(snap_.size());
    for (int shift = 32; shift < 64; shift += 8) {
      std::array<uint32_t, 257> count{};
      for (uint64_t k : snap_) ++count[((k >> shift) & 255) + 1];
      for (int i = 0; i < 256; ++i) count[i + 1] += count[i];
      for (uint64_t k : snap_) snap_tmp_[count[(k >> shift) & 255]++] = k;
      snap_.swap(snap_tmp_);
    }
  }

  // The parallel path's snapshot: the same keys in the same order. Chunks of the halfedges list their
  // live keys side by side into their places; each radix pass counts the chunks' digits side by side,
  // and each chunk then scatters its keys in order behind those of the chunks before it with the same
  // digit, so the passes stay stable.
  void snapshot_side_by_side() {
    constexpr size_t kChunk = 1 << 16;
    const size_t nh = slot_.size(), nc = (nh + kChunk - 1) / kChunk;
    chunk_at_.assign(nc + 1, 0);
    mm::for_range(exec_, size_t{0}, nc, 1, [&](size_t lo, size_t hi) {
      for (size_t c = lo; c < hi; ++c) {
        uint32_t n = 0;
        for (size_t h = c * kChunk; h < std::min(nh, (c + 1) * kChunk); ++h) n += slot_[h].cost != kNoEntry;
        chunk_at_[c + 1] = n;
      }
    });
    for (size_t c = 0; c < nc; ++c) chunk_at_[c + 1] += chunk_at_[c];
    snap_.resize(chunk_at_[nc]);
    mm::for_range(exec_, size_t{0}, nc, 1, [&](size_t lo, size_t hi) {
      for (size_t c = lo; c < hi; ++c) {
        size_t at = chunk_at_[c];
        for (size_t h = c * kChunk; h < std::min(nh, (c + 1) * kChunk); ++h)
          if (slot_[h].cost != kNoEntry) snap_[at++] = key(slot_[h].cost, static_cast<int32_t>(h));
      }
    });
    const size_t n = snap_.size(), kc = (n + kChunk - 1) / kChunk;
    snap_tmp_.resize(n);
    digit_at_.resize(256 * kc);
    for (int shift = 32; shift < 64; shift += 8) {
      mm::for_range(exec_, size_t{0}, kc, 1, [&](size_t lo, size_t hi) {
        for (size_t c = lo; c < hi; ++c) {
          uint32_t* count = &digit_at_[256 * c];
          std::fill(count, count + 256, 0u);
          for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) ++count[(snap_[i] >> shift) & 255];
        }
      });
      uint32_t at = 0;
      for (int d = 0; d < 256; ++d)
        for (size_t c = 0; c < kc; ++c) {
          const uint32_t m = digit_at_[256 * c + d];
          digit_at_[256 * c + d] = at;
          at += m;
        }
      mm::for_range(exec_, size_t{0}, kc, 1, [&](size_t lo, size_t hi) {
        for (size_t c = lo; c < hi; ++c) {
          uint32_t* next = &digit_at_[256 * c];
          for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
            snap_tmp_[next[(snap_[i] >> shift) & 255]++] = snap_[i];
        }
      });
      snap_.swap(snap_tmp_);
    }
  }

  int32_t chunk_of_edge(int32_t h) const {
    const int32_t a = from(h) / chunk_size_;
    return a == to(h) / chunk_size_ ? a : chunks_;
  }

  // snap_ grouped by chunk (stable: each group in cost order), the edges across chunks last; bucket_at_
  // receives the groups' bounds. Blocks of the list count and scatter side by side.
  void group_by_chunk() {
    constexpr size_t kBlock = 1 << 16;
    const size_t n = snap_.size(), nb = (n + kBlock - 1) / kBlock, groups = chunks_ + 1;
    digit_at_.assign(groups * nb, 0);
    mm::for_range(exec_, size_t{0}, nb, 1, [&](size_t lo, size_t hi) {
      for (size_t b = lo; b < hi; ++b)
        for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
          ++digit_at_[groups * b + chunk_of_edge(static_cast<int32_t>(snap_[i] & 0xffffffffu))];
    });
    bucket_at_.assign(groups + 1, 0);
    uint32_t at = 0;
    for (size_t g = 0; g < groups; ++g) {
      bucket_at_[g] = at;
      for (size_t b = 0; b < nb; ++b) {
        const uint32_t m = digit_at_[groups * b + g];
        digit_at_[groups * b + g] = at;
        at += m;
      }
    }
    bucket_at_[groups] = at;
    snap_tmp_.resize(n);
    mm::for_range(exec_, size_t{0}, nb, 1, [&](size_t lo, size_t hi) {
      for (size_t b = lo; b < hi; ++b) {
        uint32_t* next = &digit_at_[groups * b];
        for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
          snap_tmp_[next[chunk_of_edge(static_cast<int32_t>(snap_[i] & 0xffffffffu))]++] = snap_[i];
      }
    });
    snap_.swap(snap_tmp_);
  }

  // Both rings of edge h's ends lie in chunk c (then so does the whole star a collapse of h touches).
  bool rings_in(int32_t h, int32_t c) const {
    for (const int32_t start : {h, twin_[h]}) {
      int32_t x = start;
      do {
        if (to(x) / chunk_size_ != c) return false;
        x = ccw(x);
      } while (x != start);
    }
    return true;
  }

  // One chunk's part of a chunked pass: its edges in cost order up to cost `top` and at most `cap`
  // collapses, in its own lane.
  void run_chunk(int32_t c, uint32_t top, int32_t cap, int32_t pass_vertices, uint32_t tick,
                 const SimplifyOptions& opt) {
    Chunk& ch = chunk_[c];
    for (auto* v : {&ch.rec.removed, &ch.rec.kept, &ch.rec.ring}) v->clear();
    for (auto* v : {&ch.rec.removed_pos, &ch.rec.kept_before, &ch.rec.kept_after}) v->clear();
    ch.rec.ring_offset.assign(1, 0);
    ch.rem.clear(), ch.kept.clear(), ch.deferred.clear();
    ch.removed = 0, ch.done = 0, ch.failed = kNone;
    Lane ln{&ch.rec, &ch.rem, &ch.kept, 0, tick, &ch.removed};
    const bool rule = opt.use_error_rule && opt.window > 0;
    size_t block = 0;
    auto fails = [&] {  // the block from `block` on, judged as the run's are
      ch.mse = block_mse(block, pass_vertices, ln);
      if (ch.mse > opt.max_error) return ch.failed = block, true;
      block = ch.rec.size();
      return false;
    };
    for (uint32_t i = bucket_at_[c]; i < bucket_at_[c + 1] && ch.done < cap; ++i) {
      const int32_t h = static_cast<int32_t>(snap_[i] & 0xffffffffu);
      const uint32_t cost = static_cast<uint32_t>(snap_[i] >> 32);
      if (cost > top) break;
      if (slot_[h].cost != cost) continue;
      if (!rings_in(h, c)) {
        ch.deferred.push_back(snap_[i]);
        continue;
      }
      if (!try_collapse(h, true, ln)) continue;
      ++ch.done;
      if (rule && static_cast<int32_t>(ch.rec.size() - block) == opt.window && fails()) return;
    }
    if (rule && ch.rec.size() > block) fails();
  }

  // A chunked batch pass of about `goal` collapses: the edges as cheap as the (rank_per_collapse_ goal)-th
  // of the sorted snapshot (the sorted edges per collapse of the last chunked pass, 3 at first), each
  // chunk's side by side (at most its share of the vertices above `floor`, by its live ones), merged
  // into the run in chunk order; border_ then receives the rest of the pass in cost order (the deferred
  // edges and the edges across chunks). Returns the record index of the first failing block of the error rule
  // (kNone: none), adds the chunks' collapses to done.
  size_t chunked_pass(int32_t goal, int32_t floor, const SimplifyOptions& opt, int32_t& done) {
    if (snap_.empty()) return kNone;
    const size_t rank = std::min(snap_.size() - 1, static_cast<size_t>(rank_per_collapse_ * goal));
    const uint32_t top = static_cast<uint32_t>(snap_[rank] >> 32);
    group_by_chunk();
    const int32_t pass_vertices = alive_count_;
    const uint32_t tick = main_.tick;
    main_.tick += 2 * static_cast<uint32_t>(snap_.size()) + 2 * static_cast<uint32_t>(chunks_);
    mm::for_range(exec_, int32_t{0}, chunks_, 1, [&](int32_t lo, int32_t hi) {
      for (int32_t c = lo; c < hi; ++c) {
        const int32_t cap =
            static_cast<int32_t>(static_cast<int64_t>(pass_vertices - floor) * chunk_alive_[c] / pass_vertices);
        // Each edge takes at most one tick (its link test), each block one: disjoint ranges per chunk.
        run_chunk(c, top, cap, pass_vertices, tick + 2 * bucket_at_[c] + 2 * static_cast<uint32_t>(c), opt);
      }
    });
    size_t failed = kNone;
    CollapseRecord& rec = s_.record;
    for (Chunk& ch : chunk_) {
      if (failed == kNone && ch.failed != kNone) failed = rec.size() + ch.failed, s_.last_mse = ch.mse;
      for (size_t i = 0; i < ch.rem.size(); ++i) removed_at_[ch.rem[i]] = static_cast<int32_t>(rem_.size() + i);
      rem_.insert(rem_.end(), ch.rem.begin(), ch.rem.end());
      kept_.insert(kept_.end(), ch.kept.begin(), ch.kept.end());
      rec.removed.insert(rec.removed.end(), ch.rec.removed.begin(), ch.rec.removed.end());
      rec.kept.insert(rec.kept.end(), ch.rec.kept.begin(), ch.rec.kept.end());
      rec.removed_pos.insert(rec.removed_pos.end(), ch.rec.removed_pos.begin(), ch.rec.removed_pos.end());
      rec.kept_before.insert(rec.kept_before.end(), ch.rec.kept_before.begin(), ch.rec.kept_before.end());
      rec.kept_after.insert(rec.kept_after.end(), ch.rec.kept_after.begin(), ch.rec.kept_after.end());
      const int32_t base = static_cast<int32_t>(rec.ring.size());
      rec.ring.insert(rec.ring.end(), ch.rec.ring.begin(), ch.rec.ring.end());
      for (size_t i = 1; i < ch.rec.ring_offset.size(); ++i) rec.ring_offset.push_back(base + ch.rec.ring_offset[i]);
      alive_count_ += ch.removed;
      done += ch.done;
    }
    border_.clear();
    for (const Chunk& ch : chunk_) border_.insert(border_.end(), ch.deferred.begin(), ch.deferred.end());
    for (uint32_t i = bucket_at_[chunks_]; i < bucket_at_[chunks_ + 1]; ++i) {
      const int32_t h = static_cast<int32_t>(snap_[i] & 0xffffffffu);
      const uint32_t cost = static_cast<uint32_t>(snap_[i] >> 32);
      if (cost > top) break;
      if (slot_[h].cost == cost) border_.push_back(snap_[i]);
    }
    std::sort(border_.begin(), border_.end());
    if (done > 0) rank_per_collapse_ = std::clamp(static_cast<double>(rank) / done, 1.0, 16.0);
    return failed;
  }

  // The heap of the sequential phase: one entry per live edge, on its canonical halfedge.
  void build_heap() {
    heap_.clear();
    for (int32_t h = 0; h < static_cast<int32_t>(slot_.size()); ++h) {
      slot_[h].queued = slot_[h].cost;
      if (slot_[h].cost != kNoEntry) heap_.push_back(key(slot_[h].cost, h));
    }
    std::make_heap(heap_.begin(), heap_.end(), std::greater<>{});
  }

  void refill() {
    for (uint64_t e : parked_) {
      const int32_t h = static_cast<int32_t>(e & 0xffffffffu);
      const uint32_t c = static_cast<uint32_t>(e >> 32);
      if (slot_[h].queued == kNoEntry && slot_[h].cost == c) {
        slot_[h].queued = c;
        heap_.push_back(e);
      }
    }
    parked_.clear();
    std::make_heap(heap_.begin(), heap_.end(), std::greater<>{});
  }

  bool link_ok(int32_t h, Lane& ln) {
    const int32_t r = from(h), k = to(h), g = twin_[h];
    if (deg_[r] + deg_[k] - 4 < 3) return false;
    if (deg_[to(next(h))] <= 3 || deg_[to(next(g))] <= 3) return false;
    const uint32_t tick = ++ln.tick;
    int32_t x = g;
    do {
      mark_[to(x)] = tick;
      x = ccw(x);
    } while (x != g);
    x = ccw(ccw(h));
    for (int32_t i = 3; i < deg_[r]; ++i, x = ccw(x))
      if (mark_[to(x)] == tick) return false;
    return true;
  }

  // Faces of the fan of v = from(first), count of them, moved from v to p: no flip, no needle.
  bool fan_ok(int32_t first, int32_t count, const Vec3& p) const {
    const Vec3& v = P_[from(first)];
    int32_t x = first;
    for (int32_t i = 0; i < count; ++i, x = ccw(x)) {
      const Vec3& a = P_[to(x)];
      const Vec3& b = P_[to(next(x))];
      // Squared forms of n0.n1 > kMinCos |n0| |n1| and 2 sqrt(3) |n1| >= kMinQuality e2 (no roots).
      const Vec3 n0 = (a - v).cross(b - v), n1 = (a - p).cross(b - p);
      const double d = n0.dot(n1), l1 = n1.squaredNorm();
      if (d <= 0 || d * d <= kMinCos * kMinCos * n0.squaredNorm() * l1) return false;
      const double e2 = (a - p).squaredNorm() + (b - p).squaredNorm() + (a - b).squaredNorm();
      if (12 * l1 < kMinQuality * kMinQuality * e2 * e2) return false;
    }
    return true;
  }

  bool try_collapse(int32_t h, bool geometric, Lane& ln) {
    if (!pinned_.empty() && (pinned_[from(h)] || pinned_[to(h)])) return false;
    if (!link_ok(h, ln)) return false;
    int32_t r = from(h), k = to(h);
    const Quadric q = edge_quadric(r, k);
    Vec3 p;
    place(q, P_[r], P_[k], p);
    if (p == P_[r]) {  // keep the vertex that does not move
      h = twin_[h];
      std::swap(r, k);
    }
    const int32_t g = twin_[h];
    if (geometric && (!fan_ok(ccw(h), deg_[r] - 2, p) || !fan_ok(ccw(g), deg_[k] - 2, p)))
      return false;
    Q_[k] = q;  // before collapse(): it re-costs k's edges with it
    collapse(h, p, ln);
    return true;
  }

  void collapse(int32_t h, const Vec3& p, Lane& ln) {
    const int32_t r = from(h), k = to(h), g = twin_[h];
    const int32_t y1 = to(next(h)), yj = to(next(g));
    CollapseRecord& rec = *ln.rec;
    if (record_) {
      rec.removed.push_back(order_[r]);
      rec.kept.push_back(order_[k]);
      rec.removed_pos.push_back(P_[r]);
      rec.kept_before.push_back(P_[k]);
      rec.kept_after.push_back(p);
    }
    ln.rem->push_back(r);
    ln.kept->push_back(k);
    int32_t x = h;
    do {
      if (record_) rec.ring.push_back(order_[to(x)]);
      F_[x / 3][x % 3] = k;
      x = ccw(x);
    } while (x != h);
    if (record_) rec.ring_offset.push_back(static_cast<int32_t>(rec.ring.size()));

    const int32_t t1 = twin_[next(h)], t2 = twin_[prev(h)];  // y1 -> k, now k -> y1
    const int32_t t3 = twin_[next(g)], t4 = twin_[prev(g)];  // yj -> k, k -> yj
    twin_[t1] = t2, twin_[t2] = t1;
    twin_[t3] = t4, twin_[t4] = t3;
    out_[k] = t2, out_[y1] = t1, out_[yj] = t3, out_[r] = -1;
    deg_[k] += deg_[r] - 4, --deg_[y1], --deg_[yj];
    fdead_[h / 3] = fdead_[g / 3] = 1;
    for (int32_t d : {h, next(h), prev(h), g, next(g), prev(g)}) slot_[d].cost = kNoEntry;
    P_[k] = p;
    removed_at_[r] = static_cast<int32_t>(ln.rem->size()) - 1;  // a chunk's own until merged
    --*ln.alive;
    if (chunks_ > 1) --chunk_alive_[r / chunk_size_];

    x = out_[k];
    do {
      update(x);
      x = ccw(x);
    } while (x != out_[k]);
  }

  double block_mse(size_t begin, int32_t block_vertices, Lane& ln) {
    const CollapseRecord& rec = *ln.rec;
    const uint32_t tick = ++ln.tick;
    double sum = 0;
    for (size_t j = begin; j < rec.size(); ++j)
      for (int side = 0; side < 2; ++side) {
        const int32_t v = side ? (*ln.kept)[j - ln.rec0] : (*ln.rem)[j - ln.rec0];
        if (mark_[v] == tick) continue;
        mark_[v] = tick;
        const Vec3& pos = side ? rec.kept_before[j] : rec.removed_pos[j];
        int32_t rep = v;
        while (out_[rep] < 0) rep = (*ln.kept)[removed_at_[rep]];
        double best = INFINITY;
        int32_t x = out_[rep];
        do {
          best = std::min(best, point_triangle_d2(pos, P_[rep], P_[to(x)], P_[to(next(x))]));
          x = ccw(x);
        } while (x != out_[rep]);
        sum += best;
      }
    return sum / block_vertices;
  }

  // Undoes the collapses from `begin` on: positions from the record, faces by vertex splits.
  void undo_block(size_t begin) {
    finish();
    s_.F = replay_splits(s_, begin);
    CollapseRecord& rec = s_.record;
    for (size_t j = rec.size(); j-- > begin;) {
      s_.V[rec.kept[j]] = rec.kept_before[j];
      s_.V[rec.removed[j]] = rec.removed_pos[j];
      s_.alive[rec.removed[j]] = 1;
      ++alive_count_;
    }
    rec.removed.resize(begin), rec.kept.resize(begin);
    rec.removed_pos.resize(begin), rec.kept_before.resize(begin), rec.kept_after.resize(begin);
    rec.ring.resize(rec.ring_offset[begin]);
    rec.ring_offset.resize(begin + 1);
  }

  SimplifyResult& s_;
  const size_t rec0_;            // record size when this run started
  const Exec exec_;              // edges' costs computed side by side (each edge's alone: the same bits)
  const bool record_;            // SimplifyOptions::record
  std::vector<int32_t> order_;   // internal vertex -> input vertex
  std::vector<Vec3> P_;          // positions, internal numbering
  std::vector<Tri> F_;
  std::vector<int32_t> twin_, out_, deg_;
  std::vector<int32_t> rem_, kept_, removed_at_;  // this run's collapses, internal numbering
  std::vector<uint8_t> fdead_;
  std::vector<uint8_t> pinned_;  // SimplifyOptions::pinned, internal numbering (empty: none)
  std::vector<Quadric> Q_;
  struct Slot {
    uint32_t cost = kNoEntry, queued = kNoEntry;
  };
  std::vector<Slot> slot_;
  std::vector<uint32_t> mark_;
  int32_t alive_count_ = 0;
  Lane main_{&s_.record, &rem_, &kept_, rec0_, 0, &alive_count_};
  int32_t chunk_size_ = 0, chunks_ = 1;  // chunks_ > 1: chunked batch passes
  std::vector<int32_t> chunk_alive_;    // live vertices per chunk
  std::vector<Chunk> chunk_;
  std::vector<uint32_t> bucket_at_;     // snap_ by chunk: chunk c's edges at [bucket_at_[c], bucket_at_[c + 1]),
                                        // the edges across chunks last
  std::vector<uint64_t> border_;        // a chunked pass's sequence after the chunks
  double rank_per_collapse_ = 3.0;      // chunked passes: snapshot edges per collapse of the last one
  double length_ = 0.0;  // SimplifyOptions::length_weight times the mean face area
  std::vector<uint64_t> heap_, parked_;
  std::vector<uint64_t> snap_, snap_tmp_;  // batch passes: sorted edge keys
  std::vector<uint32_t> chunk_at_, digit_at_;  // snapshot_side_by_side's offsets
  bool batching_ = false;                  // in a batch pass: re-costed edges are not queued
};

void run(SimplifyResult& s, const std::vector<Tri>& F, const SimplifyOptions& opt, bool fallback, const Exec& exec) {
  if (!opt.record && opt.use_error_rule && opt.window > 0)
    throw InternalError("simplify: the error rule undoes blocks from the record, which record = false drops");
  Collapser c(s, F, opt, exec);
  s.stop = c.run(opt, fallback);
  if (s.stop != StopReason::ErrorThreshold) c.finish();
  s.vertices = 0;
  for (uint8_t a : s.alive) s.vertices += a;
}

}  // namespace

SimplifyResult simplify(const TriMesh& mesh, const SimplifyOptions& opt, const Exec& exec) {
  if (mesh.F.size() < 4) throw Error("simplify: mesh has fewer than 4 faces");
  SimplifyResult s;
  s.V = mesh.V;
  with_threads(exec, [&] { run(s, mesh.F, opt, false, exec); });
  return s;
}

void simplify_further(SimplifyResult& s, const SimplifyOptions& opt, const Exec& exec) {
  const std::vector<Tri> F = s.F;
  with_threads(exec, [&] { run(s, F, opt, true, exec); });
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::TargetReached: return "target reached";
    case StopReason::ErrorThreshold: return "error threshold";
    case StopReason::NoValidCollapse: return "no valid collapse";
  }
  return "?";
}

}  // namespace mm
