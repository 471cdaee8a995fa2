#include "engine/morph/compare.hpp"

#include <cstring>
#include <limits>

namespace mm {
namespace {


StageDiff diff(const std::string& stage, const std::string& between, const std::vector<Vec3>& a,
               const std::vector<Vec3>& b, bool same_faces) {
  StageDiff d{stage, between, 0.0, false, same_faces && a.size() == b.size()};
  if (!d.same_topology) {
    d.max_diff = std::numeric_limits<double>::infinity();
    return d;
  }
  for (size_t i = 0; i < a.size(); ++i) d.max_diff = std::max(d.max_diff, (a[i] - b[i]).norm());
  d.bitwise = a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
  return d;
}

void compare_runs(const MorphComputation& x, const MorphComputation& y, const std::string& between,
                  CompareResult& out) {
  out.diffs.push_back(diff("warped sphere source", between, x.src.sphere.S, y.src.sphere.S, true));
  out.diffs.push_back(diff("warped sphere target", between, x.tgt.sphere.S, y.tgt.sphere.S, true));
  const bool same_faces = x.start.F == y.start.F;
  out.diffs.push_back(diff("morph t=0", between, x.start.V, y.start.V, same_faces));
  out.diffs.push_back(diff("morph t=1", between, x.end, y.end, same_faces));
}

RunSummary summary(const std::string& name, const MorphComputation& c) {
  return {name,
          c.src.sphere.report.path,
          c.tgt.sphere.report.path,
          c.src.sphere.report.flatten_iterations,
          c.tgt.sphere.report.flatten_iterations};
}

}  // namespace

CompareResult compare_paths(const std::string& source, const std::string& target, const MorphOptions& opt,
                            int threads) {
  CompareResult r;
  const MorphComputation serial = compute_morph(source, target, opt, Exec{true, 1});
  const MorphComputation one = compute_morph(source, target, opt, Exec{false, 1});
  const MorphComputation many = compute_morph(source, target, opt, Exec{false, threads});
  r.runs = {summary("serial reference", serial), summary("parallel, 1 thread", one),
            summary("parallel, " + std::to_string(threads) + " threads", many)};
  compare_runs(serial, many, "serial vs parallel", r);
  const size_t first_invariance_row = r.diffs.size();
  compare_runs(one, many, "parallel 1 vs " + std::to_string(threads) + " threads", r);
  for (size_t i = first_invariance_row; i < r.diffs.size(); ++i) r.thread_invariant &= r.diffs[i].bitwise;
  for (const MorphComputation* c : {&serial, &one, &many})
    r.all_valid &= c->warped_src.ok() && c->warped_tgt.ok();
  return r;
}

}  // namespace mm
