// Paper 3.5 point location, parallel path: tbb::parallel_for over the queries (in coherent_order), each
// located by SphereLocator::locate_one (Embree ray + exact confirmation), so the result does not depend
// on the schedule and equals locate_serial() bit for bit.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "kernels/locate.hpp"

namespace mm {

void locate(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out,
            const Exec& exec) {
  for (size_t i = 0; i < queries.size(); ++i)
    if (!queries[i].allFinite() || queries[i].isZero(0.0))
      throw Error("locate: query " + std::to_string(i) + " is zero or not finite");
  if (exec.serial) {
    locate_serial(loc, queries, out);
    return;
  }
  std::vector<uint32_t> order;
  coherent_order(queries, order);
  out.resize(queries.size());
  mm::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
    loc.locate_block(queries.data(), order.data() + r.begin(), r.size(), out.data());
  });
}

}  // namespace mm
