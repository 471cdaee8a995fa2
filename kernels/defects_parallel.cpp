// Surface-defect measures, parallel path (kernels/defects.hpp): the shared set-up built in parallel, then
// fixed chunks of vertices on TBB (folded edges), or the tree's parallel descent with a count and a pair
// list per thread (self-intersections). The results are integer sums and the pairs are sorted at the
// end, so they are the serial ones.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>

#include "engine/core/parallel.hpp"
#include "kernels/defects_steps.hpp"
#include "kernels/tri_tri.hpp"

namespace mm {

int64_t folded_edges(const std::vector<Vec3>& V, const std::vector<Tri>& F, double dot_threshold, const Exec& exec) {
  if (exec.serial) return folded_edges_serial(V, F, dot_threshold);
  const defects::FoldSetup s = defects::fold_setup(V, F, exec);
  return mm::parallel_reduce(
      exec, tbb::blocked_range<size_t>(0, V.size(), 4096), int64_t{0},
      [&](const tbb::blocked_range<size_t>& r, int64_t n) {
        return n + defects::folded_in(s, dot_threshold, r.begin(), r.end());
      },
      [](int64_t a, int64_t b) { return a + b; });
}

namespace {

// The parallel path inside exec's arena.
int64_t self_intersections_in_arena(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                                    std::vector<FacePair>* pairs) {
  const defects::IntersectSetup s = defects::intersect_setup(V, F, exec);
  struct Sink {
    int64_t count = 0;
    std::vector<FacePair> pairs;
  };
  tbb::enumerable_thread_specific<Sink> sinks;
  s.tree.for_each_overlap(false, [&](int32_t f, int32_t g) {
    if (!faces_intersect(V.data(), F[f], F[g])) return;
    Sink& k = sinks.local();
    ++k.count;
    if (pairs) k.pairs.emplace_back(std::min(f, g), std::max(f, g));
  });
  int64_t n = static_cast<int64_t>(s.collinear.size());
  for (const Sink& k : sinks) n += k.count;
  if (pairs) {
    pairs->clear();
    pairs->reserve(static_cast<size_t>(n));
    for (const Sink& k : sinks) pairs->insert(pairs->end(), k.pairs.begin(), k.pairs.end());
    defects::finish_pairs(s.collinear, *pairs, false);
  }
  return n;
}

}  // namespace

int64_t self_intersections(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                           std::vector<FacePair>* pairs) {
  if (exec.serial) return self_intersections_serial(V, F, pairs);
  return with_threads(exec, [&] { return self_intersections_in_arena(V, F, exec, pairs); });
}

}  // namespace mm
