// Paper 3.5 point location, parallel path: tbb::parallel_for over the queries (in coherent_order), each
// located by SphereLocator::locate_one (Embree ray + exact confirmation), so the result does not depend
// on the schedule and equals locate_serial() bit for bit.
#include <tbb/blocked_range.h>

#include <algorithm>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "kernels/locate.hpp"

namespace mm {

namespace {

// The lowest index of a zero or non-finite query, or n when there is none (chunked, so it is the same
// on both paths).
size_t first_bad_query(const std::vector<Vec3>& q, const Exec& exec) {
  const size_t n = q.size();
  auto scan = [&](const tbb::blocked_range<size_t>& r, size_t none) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      if (!q[i].allFinite() || q[i].isZero(0.0)) return i;
    return none;
  };
  return mm::parallel_reduce(exec, tbb::blocked_range<size_t>(0, n, 1 << 16), n, scan,
                             [](size_t a, size_t b) { return std::min(a, b); });
}

}  // namespace

void locate(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out,
            const Exec& exec) {
  with_threads(exec, [&] {  // one arena for the check, the order and the loop
    if (const size_t i = first_bad_query(queries, exec); i < queries.size())
      throw Error("locate: query " + std::to_string(i) + " is zero or not finite");
    if (exec.serial) {
      locate_serial(loc, queries, out);
      return;
    }
    thread_local std::vector<uint32_t> order_buf;  // reused across calls: fresh pages cost more than the sort
    const std::vector<uint32_t>& order = order_buf;   // the caller's buffer, also inside the loop body
    coherent_order(queries, order_buf, exec);
    out.resize(queries.size());
    mm::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
      loc.locate_block(queries.data(), order.data() + r.begin(), r.size(), out.data());
    });
  });
}

}  // namespace mm
