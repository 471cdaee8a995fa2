// Paper 3.3.1 and 3.3.2, serial reference of kernels/flatten.hpp: the paper's loop as written, one move
// at a time from a lazy max-heap on |K| (entries carry a per-vertex version stamp; stale ones are
// skipped). Invariant: a heap entry is live iff its stamp equals version[v], and every vertex whose K
// changed since the last refresh has exactly one live entry holding its current |K|.
#include <algorithm>
#include <cassert>

#include "kernels/flatten.hpp"
#include "kernels/predicates.hpp"

namespace mm {

namespace {

// Max-heap order on (|K|, lower index first).
bool heap_less(const FlattenWork::Entry& a, const FlattenWork::Entry& b) {
  return a.key < b.key || (a.key == b.key && a.v > b.v);
}

}  // namespace

double flatten_mean_face_area_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  double sum = 0.0;
  for (const Tri& t : F) sum += 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
  return F.empty() ? 0.0 : sum / static_cast<double>(F.size());
}

Vec3 flatten_centroid_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  Vec3 sum = Vec3::Zero();
  double area = 0.0;
  for (const Tri& t : F) {
    const double a = 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
    sum += (a / 3.0) * (V[t[0]] + V[t[1]] + V[t[2]]);
    area += a;
  }
  return sum / area;
}

void flatten_refresh_serial(const std::vector<Vec3>& V, const VertexRings& R, double chi, FlattenWork& w) {
  const int32_t n = static_cast<int32_t>(V.size());
  assert(R.offset.size() == V.size() + 1 && chi > 0.0);
  w.K.resize(n);
  w.version.assign(n, 0);
  w.heap.clear();
  for (int32_t v = 0; v < n; ++v) {
    w.K[v] = flatten_curvature(V, R, chi, v);
    w.heap.push_back({std::abs(w.K[v]), v, 0});
  }
  std::make_heap(w.heap.begin(), w.heap.end(), heap_less);
}

FlattenMoves flatten_moves_serial(std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                                  int64_t max_moves, FlattenWork& w) {
  assert(w.K.size() == V.size() && w.version.size() == V.size() && "flatten_refresh_serial first");
  assert(R.offset.size() == V.size() + 1 && step.dist >= 0.0);
  auto update = [&](int32_t u) {
    w.K[u] = flatten_curvature(V, R, step.chi, u);
    w.heap.push_back({std::abs(w.K[u]), u, ++w.version[u]});
    std::push_heap(w.heap.begin(), w.heap.end(), heap_less);
  };
  FlattenMoves r;
  while (r.moves < max_moves) {
    if (w.heap.empty()) {
      r.stalled = true;
      break;
    }
    std::pop_heap(w.heap.begin(), w.heap.end(), heap_less);
    const FlattenWork::Entry e = w.heap.back();
    w.heap.pop_back();
    if (e.version != w.version[e.v]) continue;  // stale
    const Vec3 b = flatten_target(V, R, step, e.v);
    if (!((b - V[e.v]).norm() > step.dist)) continue;  // too small a move: next candidate
    V[e.v] = b;
    ++r.moves;
    update(e.v);
    for (int32_t k = R.offset[e.v]; k < R.offset[e.v + 1]; ++k) update(R.nbr[k]);
  }
  return r;
}

FlattenStar flatten_star_test_serial(const std::vector<Vec3>& T, const std::vector<Tri>& F) {
  const Vec3 o = Vec3::Zero();
  FlattenStar s;
  for (size_t f = 0; f < F.size(); ++f)
    if (orient3d(T[F[f][0]], T[F[f][1]], T[F[f][2]], o) <= 0) {
      if (s.first < 0) s.first = static_cast<int32_t>(f);
      ++s.back;
    }
  return s;
}

}  // namespace mm
