// Paper 3.4, eq. (2): the RBF warp step over all vertices, TBB over vertex blocks, or the serial
// reference (kernels/rbf_serial.cpp). Invariant: both run rbf_displace_range, which treats each vertex
// alone, and the reduction is a max, so the result is bitwise the same for any schedule.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cassert>

#include "engine/core/parallel.hpp"
#include "kernels/rbf.hpp"

namespace mm {

double rbf_displace(const RbfField& f, const std::vector<Vec3>& in, std::vector<Vec3>& out, const Exec& exec) {
  assert(&in != &out && "out must not alias in");
  assert(f.grid > 0 && f.cell_offset.size() == static_cast<size_t>(f.grid) * f.grid * f.grid + 2 &&
         "rbf_build_cells first");
  assert(f.alpha.size() == f.centers.size() && f.radius > 0.0);
  out.resize(in.size());
  if (exec.serial) return rbf_displace_range(f, in.data(), out.data(), 0, in.size());
  return mm::parallel_reduce(
      exec, tbb::blocked_range<size_t>(0, in.size(), 4096), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double m) {
        return std::max(m, rbf_displace_range(f, in.data(), out.data(), r.begin(), r.end()));
      },
      [](double a, double b) { return std::max(a, b); });
}

}  // namespace mm
