// The two-ended simplification of the overlay (engine/metamesh/simplify_two_ended.hpp: the default morph
// mesh), serial reference vs parallel path, with the exact intersection check at both ends (the path taken
// when both inputs intersect themselves, as on cow -> horse): the overlay of a bumpy jittered icosphere
// (2562 vertices) and a jittered octahedral ellipsoid (4098 vertices). The parallel run checks its mesh
// against the serial one and reports a mismatch as an error. Counters: overlay and result sizes, passes.
// BM_OnSphere: the presimplification of one input (engine/metamesh/simplify_on_sphere.hpp), a bumpy
// jittered icosphere of 40,962 vertices, to 0.001 of its diagonal; pierced:1 has one vertex pulled through
// the far side, so that it intersects itself there. checked:0 is simplify_on_sphere, which checks the
// intersections per collapse only near where the input intersects itself (nowhere on the clean one) and
// counts the result's afterwards; checked:1 is the same simplification with the exact check on every
// collapse, as it ran on every input before. The result must be the same mesh on both, and on both paths
// (a mismatch is an error).
#include <benchmark/benchmark.h>


#include "engine/metamesh/overlay.hpp"
#include "engine/metamesh/simplify_on_sphere.hpp"
#include "engine/metamesh/simplify_two_ended.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

namespace {

const Overlay& overlay() {
  static const Overlay o = [] {
    const fixtures::Input a = fixtures::make_input(0, 4, 2, 101), b = fixtures::make_input(1, 5, 1, 202);
    return build_overlay(a.mesh, a.S, b.mesh, b.S, {});
  }();
  return o;
}

void BM_TwoEnded(benchmark::State& state) {
  const bool serial = state.range(0) != 0;
  static std::vector<Tri> reference;  // the serial run's faces
  Overlay o;
  TwoEndedReport r;
  for (auto _ : state) {
    state.PauseTiming();
    o = overlay();
    state.ResumeTiming();
    r = simplify_two_ended(o, TwoEndedOptions{}, Exec{serial, 0});
    benchmark::DoNotOptimize(o.F.data());
  }
  if (serial) {
    reference = o.F;
  } else {
    if (reference.empty()) {
      Overlay s = overlay();
      simplify_two_ended(s, TwoEndedOptions{}, Exec{true, 0});
      reference = s.F;
    }
    if (reference != o.F) state.SkipWithError("serial/parallel mismatch: the simplified meshes differ");
  }
  state.counters["overlay_vertices"] = static_cast<double>(overlay().S.size());
  state.counters["vertices"] = static_cast<double>(r.vertices);
  state.counters["passes"] = static_cast<double>(r.passes);
  state.counters["collapses_per_s"] =
      benchmark::Counter(static_cast<double>(r.collapses), benchmark::Counter::kIsIterationInvariantRate);
}

const fixtures::Input& input(bool pierced) {
  static const fixtures::Input clean = fixtures::make_input(0, 6, 2, 7), through = [] {
    fixtures::Input in = fixtures::make_input(0, 6, 2, 7);
    in.mesh.V[0] *= -1.5;
    return in;
  }();
  return pierced ? through : clean;
}

// simplify_on_sphere's result, or with `checked` the one-ended simplification checking every collapse.
std::vector<Tri> on_sphere(bool pierced, bool checked, const Exec& exec, TwoEndedReport& r) {
  const fixtures::Input& in = input(pierced);
  if (!checked) {
    SphereSimplified s = simplify_on_sphere(in.mesh, in.S, 0.001, {}, exec);
    r = s.report;
    return std::move(s.mesh.F);
  }
  Overlay self = overlay_of_itself(in.mesh, in.S);
  TwoEndedOptions opt;
  opt.tolerance = 0.001, opt.one_ended = true, opt.check_intersections[0] = true;
  r = simplify_two_ended(self, opt, exec);
  return std::move(self.F);
}

void BM_OnSphere(benchmark::State& state) {
  const bool pierced = state.range(0) != 0, checked = state.range(1) != 0, serial = state.range(2) != 0;
  input(pierced);
  std::vector<Tri> F;
  TwoEndedReport r;
  for (auto _ : state) F = on_sphere(pierced, checked, Exec{serial, 0}, r);
  static std::vector<Tri> reference[2];
  if (reference[pierced].empty()) {
    TwoEndedReport unused;
    reference[pierced] = on_sphere(pierced, false, Exec{true, 0}, unused);
  }
  if (F != reference[pierced]) state.SkipWithError("serial/parallel mismatch: the simplified meshes differ");
  state.counters["vertices"] = static_cast<double>(r.vertices);
  state.counters["collapses_per_s"] =
      benchmark::Counter(static_cast<double>(r.collapses), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_OnSphere)->ArgNames({"pierced", "checked", "serial"})->ArgsProduct({{0, 1}, {1, 0}, {1, 0}})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TwoEnded)->ArgName("serial")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
