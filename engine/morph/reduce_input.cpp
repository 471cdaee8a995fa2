// The reduction of a dense input before the sphere stage; see reduce_input.hpp.
#include "engine/morph/reduce_input.hpp"

#include <algorithm>
#include <cmath>

#include "engine/check/closest_point.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "engine/simplify/simplify.hpp"

namespace mm {

ReducedInput reduce_input(const TriMesh& mesh, int32_t max_vertices, const std::vector<int32_t>& pinned,
                          const Exec& exec) {
  const Timer t;
  SimplifyOptions opt;
  opt.target_vertices = std::max<int32_t>(max_vertices, 4);
  opt.use_error_rule = false;
  opt.length_weight = 0.01;  // the sphere stage's (SphereOptions::simplify): no needle fans on flat sides
  opt.pinned = pinned;
  opt.record = false;  // nothing replays the reduction: its record would be 100 bytes per removed vertex
  opt.chunked = true;
  ReducedInput r;
  const SimplifyResult s = simplify(mesh, opt, exec);
  r.mesh = compact(s, r.input);
  r.kept.assign(mesh.V.size(), -1);
  for (size_t i = 0; i < r.input.size(); ++i) r.kept[r.input[i]] = static_cast<int32_t>(i);
  const ClosestPointBvh bvh(r.mesh.V, r.mesh.F);
  const double d2 = mm::parallel_reduce(
      exec, tbb::blocked_range<size_t>(0, mesh.V.size(), 1024), 0.0,
      [&](const tbb::blocked_range<size_t>& range, double m) {
        for (size_t v = range.begin(); v < range.end(); ++v) m = std::max(m, bvh.closest(mesh.V[v]).distance2);
        return m;
      },
      [](double a, double b) { return std::max(a, b); });
  r.max_distance = std::sqrt(d2) / bbox_diagonal(mesh.V);
  r.seconds = t.seconds();
  return r;
}

}  // namespace mm
