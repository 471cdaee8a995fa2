// Paper 3.3.1 and 3.3.2, TBB path of kernels/flatten.hpp ("priority-queue curvature flattening with
// lock-free neighbour updates"). The queue is drained in batches. A batch is the set of active vertices
// that have the highest priority within distance 2 of themselves: exactly the vertices that greedy
// selection in priority order takes first, their closed one-rings pairwise disjoint, found in parallel
// from the current K alone, so the batch does not depend on thread count or timing. The priority is |K|
// quantized to quarter octaves, ties broken by a hash of the index (with exact |K| a smooth K field has
// few local maxima, and batches of a handful of vertices would not pay for their O(|V|) selection). The batch moves in parallel; each moved vertex claims its closed ring in the dirty list
// through an atomic counter (no locks), then the K of the dirty vertices is recomputed in parallel.
// Invariants: within a batch no vertex is both moved and read by another task (disjoint closed rings);
// per-face sums are formed per face in parallel and added in face order, the same bits as the serial
// reference.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <utility>

#include "engine/core/parallel.hpp"
#include "kernels/flatten.hpp"
#include "kernels/predicates.hpp"

namespace mm {

namespace {

template <class Body>
void for_range(size_t n, size_t grain, const Body& body) {
  mm::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i) body(i);
                    });
}

// Batch priority: |K| quantized to quarter octaves (high 32 bits), ties broken by a bijective hash of
// the index (low 32 bits), so that plateaus of a smooth K field still give dense batches.
uint64_t priority(double k, int32_t v) {
  const double a = std::abs(k);
  const int32_t q = a > 0.0 ? std::clamp(static_cast<int32_t>(std::floor(4.0 * std::log2(a))), -(1 << 30), 1 << 30)
                            : -(1 << 30);
  uint32_t h = static_cast<uint32_t>(v) * 0x9E3779B1u;
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  return (static_cast<uint64_t>(static_cast<uint32_t>(q + (1 << 30))) << 32) | h;
}

double face_area(const std::vector<Vec3>& V, const Tri& t) {
  return 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
}

}  // namespace

double flatten_mean_face_area_parallel(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  std::vector<double> a(F.size());
  for_range(F.size(), kFlattenFaceGrain, [&](size_t f) { a[f] = face_area(V, F[f]); });
  double sum = 0.0;
  for (double x : a) sum += x;
  return F.empty() ? 0.0 : sum / static_cast<double>(F.size());
}

Vec3 flatten_centroid_parallel(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  std::vector<std::pair<Vec3, double>> c(F.size());
  for_range(F.size(), kFlattenFaceGrain, [&](size_t f) {
    const Tri& t = F[f];
    const double a = face_area(V, t);
    c[f] = {(a / 3.0) * (V[t[0]] + V[t[1]] + V[t[2]]), a};
  });
  Vec3 sum = Vec3::Zero();
  double area = 0.0;
  for (const auto& [s, a] : c) {
    sum += s;
    area += a;
  }
  return sum / area;
}

void flatten_refresh_parallel(const std::vector<Vec3>& V, const VertexRings& R, double chi,
                              FlattenWork& w) {
  const size_t n = V.size();
  assert(R.offset.size() == n + 1 && chi > 0.0);
  w.K.resize(n);
  w.prio.resize(n);
  w.active.assign(n, 1);
  w.best.resize(n);
  w.dirty.resize(n);
  for_range(n, kFlattenVertexGrain, [&](size_t i) {
    const int32_t v = static_cast<int32_t>(i);
    w.K[v] = flatten_curvature(V, R, chi, v);
    w.prio[v] = priority(w.K[v], v);
  });
}

FlattenMoves flatten_moves_parallel(std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                                    int64_t max_moves, FlattenWork& w) {
  const size_t n = V.size();
  assert(w.K.size() == n && w.active.size() == n && w.dirty.size() == n && "flatten_refresh_parallel first");
  assert(R.offset.size() == n + 1 && step.dist >= 0.0);
  FlattenMoves r;
  while (r.moves < max_moves) {
    // best[u]: the highest-priority active vertex of the closed ring of u (-1: none).
    for_range(n, kFlattenVertexGrain, [&](size_t i) {
      const int32_t u = static_cast<int32_t>(i);
      int32_t b = w.active[u] ? u : -1;
      for (int32_t k = R.offset[u]; k < R.offset[u + 1]; ++k) {
        const int32_t x = R.nbr[k];
        if (w.active[x] && (b < 0 || w.prio[x] > w.prio[b])) b = x;
      }
      w.best[u] = b;
    });
    // v is in the batch iff it is the best of every closed ring that contains it.
    std::atomic<int64_t> moved{0}, tried{0};
    std::atomic<size_t> ndirty{0};
    for_range(n, kFlattenVertexGrain, [&](size_t i) {
      const int32_t v = static_cast<int32_t>(i);
      if (w.best[v] != v) return;
      for (int32_t k = R.offset[v]; k < R.offset[v + 1]; ++k)
        if (w.best[R.nbr[k]] != v) return;
      tried.fetch_add(1, std::memory_order_relaxed);
      const Vec3 b = flatten_target(V, R, step, v);
      if (!((b - V[v]).norm() > step.dist)) {
        w.active[v] = 0;  // too small a move: not a candidate until its K changes
        return;
      }
      V[v] = b;
      moved.fetch_add(1, std::memory_order_relaxed);
      const int32_t deg = R.degree(v);
      size_t at = ndirty.fetch_add(deg + 1, std::memory_order_relaxed);
      w.dirty[at++] = v;
      for (int32_t k = R.offset[v]; k < R.offset[v + 1]; ++k) w.dirty[at++] = R.nbr[k];
    });
    if (tried.load() == 0) {
      r.stalled = true;
      break;
    }
    r.moves += moved.load();
    // The dirty list's order depends on the schedule, its content and every K written do not.
    for_range(ndirty.load(), kFlattenDirtyGrain, [&](size_t i) {
      const int32_t u = w.dirty[i];
      w.K[u] = flatten_curvature(V, R, step.chi, u);
      w.prio[u] = priority(w.K[u], u);
      w.active[u] = 1;
    });
  }
  return r;
}

FlattenStar flatten_star_test_parallel(const std::vector<Vec3>& T, const std::vector<Tri>& F) {
  const Vec3 o = Vec3::Zero();
  using Acc = std::pair<int64_t, int32_t>;  // (count, first face): an integer reduction, exact
  const Acc acc = mm::parallel_reduce(
      tbb::blocked_range<size_t>(0, F.size(), kFlattenFaceGrain), Acc{0, -1},
      [&](const tbb::blocked_range<size_t>& r, Acc a) {
        for (size_t f = r.begin(); f < r.end(); ++f)
          if (orient3d(T[F[f][0]], T[F[f][1]], T[F[f][2]], o) <= 0) {
            if (a.second < 0) a.second = static_cast<int32_t>(f);
            ++a.first;
          }
        return a;
      },
      [](Acc a, Acc b) {
        const int32_t first = a.second < 0 ? b.second : (b.second < 0 ? a.second : std::min(a.second, b.second));
        return Acc{a.first + b.first, first};
      });
  return {acc.first, acc.second};
}

}  // namespace mm
