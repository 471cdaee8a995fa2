// Arc tracing, parallel path (kernels/arc_trace.hpp): every arc is walked twice on TBB, first counting
// its events, then writing them at the prefix sums of the counts, so the result is the serial loop's,
// whatever the schedule.
#include <tbb/blocked_range.h>

#include "engine/core/parallel.hpp"
#include "kernels/arc_trace.hpp"
#include "kernels/arc_trace_walk.hpp"

namespace mm {

void trace_arcs(const ArcMesh& M, const std::vector<Vec3>& P, const std::vector<std::array<int32_t, 2>>& arcs,
                const std::vector<Where>& where, ArcEvents& out, const Exec& exec) {
  if (exec.serial) {
    trace_arcs_serial(M, P, arcs, where, out);
    return;
  }
  const size_t n = arcs.size();
  out.offset.assign(n + 1, 0);
  constexpr size_t kGrain = 1024;
  mm::for_range(exec, size_t{0}, n, kGrain, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const auto [a, b] = arcs[i];
      out.offset[i + 1] = walk_arc(M, P[a], P[b], where[a], where[b], [](int32_t) {});
    }
  });
  for (size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.code.resize(static_cast<size_t>(out.offset[n]));
  mm::for_range(exec, size_t{0}, n, kGrain, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const auto [a, b] = arcs[i];
      int32_t* dst = out.code.data() + out.offset[i];
      walk_arc(M, P[a], P[b], where[a], where[b], [&](int32_t c) { *dst++ = c; });
    }
  });
}

}  // namespace mm
