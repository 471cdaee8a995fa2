// The whole morph (paper Fig. 1, sections 3.1-3.6, output folder included) on the three shared pairs and
// their reverses, serial reference path vs parallel, and the parallel path without the simplification of
// each input on its sphere (--presimplify 0): wall time, with the report's per-stage seconds and
// accuracy as counters. Skips without the shared models; --quick (MM_BENCH_QUICK=1, as CI runs it) runs
// spot -> cow only, as the six pairs take about three minutes. BM_MorphHighRes morphs the high-resolution
// pair that scripts/make_highres writes (armadillo-1m.ply -> horse-1m.ply in $MM_HIGHRES, 1.4M and 1.6M
// faces; skipped without it and in --quick), parallel, at full resolution and with the inputs reduced to
// 100k vertices first (--max-input-vertices), with the process's peak resident memory (peak_MB: run one
// alone, e.g. --benchmark_filter=HighRes/max_input_vertices:0, for that morph's own peak).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/resource.h>

#include "bench/shared_pairs.hpp"
#include "engine/morph/morph.hpp"

using namespace mm;

namespace {

namespace fs = std::filesystem;

void BM_Morph(benchmark::State& state, const std::string& pair, bool reverse, bool serial, double presimplify) {
  const char* quick = std::getenv("MM_BENCH_QUICK");
  if (quick && std::string(quick) == "1" && (pair != "spot-cow" || reverse)) return state.SkipWithError("skipped in --quick");
  std::string source, target;
  const std::string features = mm::bench::pair_features(pair, reverse, source, target);
  if (features.empty()) {
    state.SkipWithError("no shared models");
    return;
  }
  MorphOptions opt;
  opt.features = features;
  if (presimplify >= 0) opt.presimplify = presimplify;
  const fs::path out = fs::temp_directory_path() / ("mm-bench-morph-" + pair);
  nlohmann::json rep;
  for (auto _ : state) {
    rep = morph_files(source, target, opt, Exec{serial, 0}, out);
    fs::remove_all(out);
  }
  for (const char* s : {"read", "sphere", "warp", "metamesh", "error", "defects", "write"})
    state.counters[std::string("t_") + s] = rep["seconds"].value(s, 0.0);
  state.counters["metamesh_vertices"] = rep["morph"].value("vertices", 0.0);
  state.counters["source_hausdorff"] = rep["approximation_error"].value("source_hausdorff_relative", 0.0);
  state.counters["residual"] = rep["features"].value("max_residual", 0.0);
}

void BM_MorphHighRes(benchmark::State& state) {
  const char* quick = std::getenv("MM_BENCH_QUICK");
  const char* dir = std::getenv("MM_HIGHRES");
  if (quick && std::string(quick) == "1") return state.SkipWithError("skipped in --quick");
  const fs::path source = fs::path(dir ? dir : "") / "armadillo-1m.ply", target = fs::path(dir ? dir : "") / "horse-1m.ply";
  if (!dir || !fs::exists(source) || !fs::exists(target))
    return state.SkipWithError("no high-resolution pair: scripts/make_highres DIR, then MM_HIGHRES=DIR");
  const fs::path out = fs::temp_directory_path() / "mm-bench-morph-highres";
  MorphOptions opt;
  opt.max_input_vertices = static_cast<int32_t>(state.range(0));
  nlohmann::json rep;
  for (auto _ : state) {
    rep = morph_files(source.string(), target.string(), opt, Exec{false, 0}, out);
    fs::remove_all(out);
  }
  for (const char* s : {"read", "reduce", "sphere", "warp", "metamesh", "error", "defects", "write"})
    state.counters[std::string("t_") + s] = rep["seconds"].value(s, 0.0);
  state.counters["metamesh_vertices"] = rep["morph"].value("vertices", 0.0);
  state.counters["source_hausdorff"] = rep["approximation_error"].value("source_hausdorff_relative", 0.0);
  state.counters["target_hausdorff"] = rep["approximation_error"].value("target_hausdorff_relative", 0.0);
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["peak_MB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

BENCHMARK(BM_MorphHighRes)->ArgName("max_input_vertices")->Arg(0)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// (presimplify -1: the default)
#define MM_PAIR(name, pair, reverse)                                                                 \
  BENCHMARK_CAPTURE(BM_Morph, name##_serial, std::string(pair), reverse, true, -1.0)                \
      ->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();                                 \
  BENCHMARK_CAPTURE(BM_Morph, name##_parallel, std::string(pair), reverse, false, -1.0)             \
      ->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();                                 \
  BENCHMARK_CAPTURE(BM_Morph, name##_parallel_presimplify0, std::string(pair), reverse, false, 0.0) \
      ->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime()

MM_PAIR(armadillo_homer, "armadillo-homer", false);
MM_PAIR(homer_armadillo, "armadillo-homer", true);
MM_PAIR(cow_horse, "cow-horse", false);
MM_PAIR(horse_cow, "cow-horse", true);
MM_PAIR(spot_cow, "spot-cow", false);
MM_PAIR(cow_spot, "spot-cow", true);

BENCHMARK_MAIN();
