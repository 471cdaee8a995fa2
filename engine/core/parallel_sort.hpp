// A sort inside a parallel twin, in a form ThreadSanitizer can see (engine/core/parallel.hpp).
#pragma once
#include <tbb/blocked_range.h>

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <functional>
#include <vector>

#include "engine/core/parallel.hpp"

namespace mm {

// Sorts v by `less` in the calling arena (a parallel twin's inside): chunks of `grain` elements sorted side
// by side, then merged pairwise in rounds, each a mm::parallel_for, so that every hand-over between threads
// is one TSan can see (tbb::parallel_sort's happen inside TBB). Equal elements may come out in any order,
// as with std::sort; distinct ones in the one sorted order.
template <class T, class Less = std::less<>>
void parallel_sort(std::vector<T>& v, size_t grain = 4096, const Less& less = {}) {
  const size_t n = v.size();
  assert(grain > 0);
  if (n <= grain) {
    std::sort(v.begin(), v.end(), less);
    return;
  }
  auto at = [](std::vector<T>& x, size_t i) { return x.begin() + static_cast<std::ptrdiff_t>(i); };
  mm::parallel_for(tbb::blocked_range<size_t>(0, (n + grain - 1) / grain, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t c = r.begin(); c < r.end(); ++c) std::sort(at(v, c * grain), at(v, std::min(n, (c + 1) * grain)), less);
  });
  std::vector<T> merged(n);
  for (size_t width = grain; width < n; width *= 2) {
    mm::parallel_for(tbb::blocked_range<size_t>(0, (n + 2 * width - 1) / (2 * width), 1),
                     [&](const tbb::blocked_range<size_t>& r) {
                       for (size_t m = r.begin(); m < r.end(); ++m) {
                         const size_t lo = 2 * width * m, mid = std::min(n, lo + width), hi = std::min(n, lo + 2 * width);
                         std::merge(at(v, lo), at(v, mid), at(v, mid), at(v, hi), at(merged, lo), less);
                       }
                     });
    v.swap(merged);
  }
}

}  // namespace mm
