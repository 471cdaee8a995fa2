// build_metamesh (Paper 3.5) on ~50k-vertex inputs with different connectivity: a bumpy jittered icosphere
// (40962 vertices) onto a jittered octahedral ellipsoid (65538 vertices), and the reverse; serial vs
// parallel. The counters give the metamesh size and the stage times of the last run.
#include <benchmark/benchmark.h>

#include "engine/metamesh/metamesh.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

namespace {

void BM_BuildMetamesh(benchmark::State& state) {
  static const fixtures::Input ico = fixtures::make_input(0, 6, 2, 101);
  static const fixtures::Input octa = fixtures::make_input(1, 7, 1, 202);
  const bool reverse = state.range(0) != 0;
  const fixtures::Input& src = reverse ? octa : ico;
  const fixtures::Input& tgt = reverse ? ico : octa;
  MetameshOptions opt;
  MetameshReport r;
  for (auto _ : state) {
    const Metamesh M = build_metamesh(src.mesh, src.S, tgt.mesh, tgt.S, opt, Exec{state.range(1) != 0, 0});
    r = M.report;
    benchmark::DoNotOptimize(M.F.data());
  }
  state.counters["N_S"] = static_cast<double>(r.source_vertices);
  state.counters["N_T"] = static_cast<double>(r.target_vertices);
  state.counters["N_V"] = static_cast<double>(r.vertices);
  state.counters["N_F"] = static_cast<double>(r.faces);
  state.counters["depth"] = r.depth;
  state.counters["t_locate_ms"] = 1e3 * r.seconds_locate;
  state.counters["t_refine_ms"] = 1e3 * r.seconds_refine;
  state.counters["t_map_ms"] = 1e3 * r.seconds_map;
}

}  // namespace

// Args: {reverse, serial}
BENCHMARK(BM_BuildMetamesh)
    ->ArgNames({"reverse", "serial"})
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
