// Point location on a spherical mesh (kernels/locate.hpp): serial reference loop vs tbb::parallel_for,
// 10k .. 1M random queries in a jittered icosphere of 81920 faces.
#include <benchmark/benchmark.h>

#include <memory>

#include "kernels/locate.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

namespace {

const SphereLocator& locator() {
  static const fixtures::Input in = fixtures::make_input(0, 6, 2, 31);
  static const SphereLocator loc(in.S, in.mesh.F);
  return loc;
}

void BM_Locate(benchmark::State& state, bool serial) {
  const SphereLocator& loc = locator();
  const std::vector<Vec3> Q = fixtures::random_directions(static_cast<size_t>(state.range(0)), 3);
  std::vector<Location> out;
  for (auto _ : state) {
    locate(loc, Q, out, Exec{serial, 0});
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_LocateSerial(benchmark::State& state) { BM_Locate(state, true); }
void BM_LocateParallel(benchmark::State& state) { BM_Locate(state, false); }

void BM_LocatorBuild(benchmark::State& state) {
  const fixtures::Input in = fixtures::make_input(0, static_cast<int>(state.range(0)), 2, 31);
  for (auto _ : state) {
    SphereLocator loc(in.S, in.mesh.F);
    benchmark::DoNotOptimize(&loc);
  }
  state.counters["faces"] = static_cast<double>(in.mesh.F.size());
}

}  // namespace

BENCHMARK(BM_LocateSerial)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LocateParallel)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LocatorBuild)->Arg(5)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
