// TBB loops whose fork and join ThreadSanitizer can see. Debian's libtbb is not built with TSan, so the
// synchronization inside its scheduler is invisible to it, and every write made before a loop and read
// in a worker (or written in a worker and read after the loop) is reported as a race. These wrappers
// add the two happens-before edges a TBB loop guarantees (everything before the call -> every body;
// every body -> everything after the call) as TSan annotations, compiled only into -fsanitize=thread
// builds; they are plain tbb::parallel_for / tbb::parallel_reduce otherwise. Races between the bodies
// of one loop stay visible. (TBB's own task objects are covered by tests/tsan.supp.)
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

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

// tbb::parallel_reduce(range, identity, body, reduce), body(const Range&, Value) -> Value.
template <class Range, class Value, class Body, class Reduce>
Value parallel_reduce(const Range& range, const Value& identity, const Body& body, const Reduce& reduce) {
  char fork = 0, join = 0;
  MM_TSAN_RELEASE(&fork);
  Value v = tbb::parallel_reduce(
      range, identity,
      [&](const Range& r, Value acc) {
        MM_TSAN_ACQUIRE(&fork);
        Value out = body(r, acc);
        MM_TSAN_RELEASE(&join);
        return out;
      },
      [&](Value a, Value b) {
        MM_TSAN_ACQUIRE(&join);
        return reduce(a, b);
      });
  MM_TSAN_ACQUIRE(&join);
  return v;
}

}  // namespace mm
