// The two-ended simplification of the overlay (engine/metamesh/simplify_two_ended.hpp: the default morph
// mesh), serial reference vs parallel path, with the exact intersection check at both ends (the path taken
// when both inputs intersect themselves, as on cow -> horse): the overlay of a bumpy jittered icosphere
// (2562 vertices) and a jittered octahedral ellipsoid (4098 vertices). The parallel run checks its mesh
// against the serial one and reports a mismatch as an error. Counters: overlay and result sizes, passes.
#include <benchmark/benchmark.h>

#include "engine/metamesh/overlay.hpp"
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

}  // namespace

BENCHMARK(BM_TwoEnded)->ArgName("serial")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
