// TBB loops whose fork and join ThreadSanitizer can see. Debian's libtbb is not built with TSan, so the
// synchronization inside its scheduler is invisible to it, and every write made before a loop and read
// in a worker (or written in a worker and read after the loop) is reported as a race. These wrappers
// add the two happens-before edges a TBB loop guarantees (everything before the call -> every body;
// every body -> everything after the call) as TSan annotations, compiled only into -fsanitize=thread
// builds; parallel_for is plain tbb::parallel_for otherwise, and parallel_reduce a fixed-chunk reduction
// over it. Races between the bodies of one loop stay visible. (TBB's own task objects: tests/tsan.supp.)
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <cstddef>
#include <exception>
#include <vector>

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define MM_TSAN_RELEASE(p) __tsan_release(p)
#define MM_TSAN_ACQUIRE(p) __tsan_acquire(p)
#else
#define MM_TSAN_RELEASE(p) ((void)(p))
#define MM_TSAN_ACQUIRE(p) ((void)(p))
#endif

namespace mm {

// tbb::parallel_for(range, body), body(const Range&).
template <class Range, class Body>
void parallel_for(const Range& range, const Body& body) {
  char fork = 0, join = 0;
  MM_TSAN_RELEASE(&fork);
  tbb::parallel_for(range, [&](const Range& r) {
    MM_TSAN_ACQUIRE(&fork);
    body(r);
    MM_TSAN_RELEASE(&join);
  });
  MM_TSAN_ACQUIRE(&join);
}

// body(lo, hi) over [begin, end): in one call when `serial` (the reference path), else on TBB in pieces
// of about `grain` (mm::parallel_for). For bodies whose result does not depend on how the range is cut.
template <class Index, class Body>
void for_range(bool serial, Index begin, Index end, size_t grain, const Body& body) {
  if (serial) {
    body(begin, end);
    return;
  }
  mm::parallel_for(tbb::blocked_range<Index>(begin, end, grain),
                   [&](const tbb::blocked_range<Index>& r) { body(r.begin(), r.end()); });
}

// f() and g() side by side (tbb::parallel_invoke), or one after the other when `serial`. Both always
// run to the end; then f's exception, if any, else g's is rethrown: the same error on both paths,
// whatever the timing.
template <class F, class G>
void parallel_invoke(bool serial, const F& f, const G& g) {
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
  if (serial) {
    guarded(f, ef)();
    guarded(g, eg)();
  } else {
    tbb::parallel_invoke(guarded(f, ef), guarded(g, eg));
  }
  MM_TSAN_ACQUIRE(&join);
  if (ef) std::rethrow_exception(ef);
  if (eg) std::rethrow_exception(eg);
}

// A reduction over `range` (a tbb::blocked_range): the range is cut into fixed chunks of its grain size,
// body(chunk, identity) runs on each in parallel (mm::parallel_for), and the partial values are reduced
// in chunk order on the calling thread. So the result does not depend on the thread count or the
// schedule (floating-point sums included), and every hand-over between threads is one TSan can see.
template <class Range, class Value, class Body, class Reduce>
Value parallel_reduce(const Range& range, const Value& identity, const Body& body, const Reduce& reduce) {
  const auto lo = range.begin(), hi = range.end();
  const size_t grain = range.grainsize(), n = static_cast<size_t>(hi - lo);
  const size_t chunks = (n + grain - 1) / grain;
  struct Slot {
    Value v;  // a struct, so that Value = bool does not become std::vector<bool> (shared bytes: a race)
  };
  std::vector<Slot> part(chunks, Slot{identity});
  mm::parallel_for(tbb::blocked_range<size_t>(0, chunks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t c = r.begin(); c < r.end(); ++c) {
      const auto a = lo + static_cast<decltype(hi - lo)>(c * grain);
      const auto b = c + 1 == chunks ? hi : a + static_cast<decltype(hi - lo)>(grain);
      part[c].v = body(Range(a, b, grain), identity);
    }
  });
  Value v = identity;
  for (const Slot& p : part) v = reduce(v, p.v);
  return v;
}

}  // namespace mm
