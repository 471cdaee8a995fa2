// TBB loops under the execution policy (engine/core/exec.hpp), in a form ThreadSanitizer can see.
//
// Policy: with_threads(exec, f) applies exec's thread count (a tbb::task_arena); the policy-level
// primitives for_range, parallel_invoke and parallel_reduce taking an Exec run their serial reference
// branch directly and their parallel branch under with_threads. The plain parallel_for and parallel_reduce
// (no Exec) are for the inside of a kernel's parallel twin, whose dispatcher applied the policy already.
// Every parallel region started is counted (parallel_regions): a serial run must start none (tests).
//
// TSan: Debian's libtbb is not built with TSan, so the synchronization inside its scheduler is invisible
// to it, and every write made before a loop and read in a worker (or written in a worker and read after
// the loop) is reported as a race. These wrappers add the two happens-before edges a TBB loop guarantees
// (everything before the call -> every body; every body -> everything after the call) as TSan
// annotations, compiled only into -fsanitize=thread builds; parallel_for is plain tbb::parallel_for
// otherwise, and parallel_reduce a fixed-chunk reduction over it. Races between the bodies of one loop
// stay visible. (TBB's own task objects: tests/tsan.supp.)
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <utility>
#include <vector>

#include "engine/core/exec.hpp"

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define MM_TSAN_RELEASE(p) __tsan_release(p)
#define MM_TSAN_ACQUIRE(p) __tsan_acquire(p)
#else
#define MM_TSAN_RELEASE(p) ((void)(p))
#define MM_TSAN_ACQUIRE(p) ((void)(p))
#endif

namespace mm {

// Parallel regions (loops, reductions, side-by-side pairs) started on TBB by this process, all threads.
inline std::atomic<int64_t>& parallel_regions() {
  static std::atomic<int64_t> n{0};
  return n;
}

// Runs f() under exec and returns its result. The serial path runs on one thread (a one-slot arena, so
// that libraries using TBB themselves, such as Embree's BVH builds, stay serial too); the parallel path
// with exec.threads slots. When the calling arena already has that concurrency (a nested stage), or
// threads is 0 on the parallel path, f() runs directly: one check per call.
template <class F>
decltype(auto) with_threads(const Exec& exec, F&& f) {
  const int want = exec.serial ? 1 : exec.threads;
  if (want <= 0 || tbb::this_task_arena::max_concurrency() == want) return std::forward<F>(f)();
  tbb::task_arena arena(want);
  return arena.execute(std::forward<F>(f));
}

// tbb::parallel_for(range, body), body(const Range&), in the calling arena (a parallel twin's inside).
template <class Range, class Body>
void parallel_for(const Range& range, const Body& body) {
  parallel_regions().fetch_add(1, std::memory_order_relaxed);
  char fork = 0, join = 0;
  MM_TSAN_RELEASE(&fork);
  tbb::parallel_for(range, [&](const Range& r) {
    MM_TSAN_ACQUIRE(&fork);
    body(r);
    MM_TSAN_RELEASE(&join);
  });
  MM_TSAN_ACQUIRE(&join);
}

// The same under exec: body(range) in one call on the serial path.
template <class Range, class Body>
void parallel_for(const Exec& exec, const Range& range, const Body& body) {
  if (exec.serial) {
    body(range);
    return;
  }
  with_threads(exec, [&] { mm::parallel_for(range, body); });
}

// body(lo, hi) over [begin, end): in one call on the serial path (the reference), else on TBB in pieces
// of about `grain`. For bodies whose result does not depend on how the range is cut.
template <class Index, class Body>
void for_range(const Exec& exec, Index begin, Index end, size_t grain, const Body& body) {
  mm::parallel_for(exec, tbb::blocked_range<Index>(begin, end, grain),
                   [&](const tbb::blocked_range<Index>& r) { body(r.begin(), r.end()); });
}

// f() and g() side by side (tbb::parallel_invoke), or one after the other on the serial path. Both always
// run to the end; then f's exception, if any, else g's is rethrown: the same error on both paths,
// whatever the timing.
template <class F, class G>
void parallel_invoke(const Exec& exec, const F& f, const G& g) {
  std::exception_ptr ef, eg;
  char fork = 0, join = 0;
  auto guarded = [&](const auto& h, std::exception_ptr& e) {
    return [&] {
      MM_TSAN_ACQUIRE(&fork);
      try {
        h();
      } catch (...) {
        e = std::current_exception();
      }
      MM_TSAN_RELEASE(&join);
    };
  };
  MM_TSAN_RELEASE(&fork);
  if (exec.serial) {
    guarded(f, ef)();
    guarded(g, eg)();
  } else {
    with_threads(exec, [&] {
      parallel_regions().fetch_add(1, std::memory_order_relaxed);
      tbb::parallel_invoke(guarded(f, ef), guarded(g, eg));
    });
  }
  MM_TSAN_ACQUIRE(&join);
  if (ef) std::rethrow_exception(ef);
  if (eg) std::rethrow_exception(eg);
}

// A reduction over `range` (a tbb::blocked_range): the range is cut into fixed chunks of its grain size,
// body(chunk, identity) runs on each (in parallel unless `serial`), and the partial values are reduced in
// chunk order on the calling thread. So the result is the same on both paths and for any thread count or
// schedule (floating-point sums included), and every hand-over between threads is one TSan can see.
template <class Range, class Value, class Body, class Reduce>
Value chunked_reduce(bool serial, const Range& range, const Value& identity, const Body& body,
                     const Reduce& reduce) {
  const auto lo = range.begin(), hi = range.end();
  const size_t grain = range.grainsize(), n = static_cast<size_t>(hi - lo);
  assert(grain > 0 && !(hi < lo));
  const size_t chunks = (n + grain - 1) / grain;
  auto chunk = [&](size_t c) {
    const auto a = lo + static_cast<decltype(hi - lo)>(c * grain);
    const auto b = c + 1 == chunks ? hi : a + static_cast<decltype(hi - lo)>(grain);
    return body(Range(a, b, grain), identity);
  };
  Value v = identity;
  if (serial) {
    for (size_t c = 0; c < chunks; ++c) v = reduce(v, chunk(c));
    return v;
  }
  struct Slot {
    Value v;  // a struct, so that Value = bool does not become std::vector<bool> (shared bytes: a race)
  };
  std::vector<Slot> part(chunks, Slot{identity});
  mm::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t c = r.begin(); c < r.end(); ++c) part[c].v = chunk(c);
  });
  for (const Slot& p : part) v = reduce(v, p.v);
  return v;
}

// The chunked reduction in the calling arena (a parallel twin's inside).
template <class Range, class Value, class Body, class Reduce>
Value parallel_reduce(const Range& range, const Value& identity, const Body& body, const Reduce& reduce) {
  return chunked_reduce(false, range, identity, body, reduce);
}

// The chunked reduction under exec: the serial path reduces the same chunks in one loop.
template <class Range, class Value, class Body, class Reduce>
Value parallel_reduce(const Exec& exec, const Range& range, const Value& identity, const Body& body,
                      const Reduce& reduce) {
  if (exec.serial) return chunked_reduce(true, range, identity, body, reduce);
  return with_threads(exec, [&] { return chunked_reduce(false, range, identity, body, reduce); });
}

}  // namespace mm
