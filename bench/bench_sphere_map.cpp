// Sphere stage (paper 3.3) on the shared armadillo and horse: whole-stage time with the distortion and
// sub-stage times as counters, serial reference vs parallel relaxation. Skips without the shared models.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include "engine/check/prepare_input.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"

using namespace mm;

namespace {

const TriMesh* load(const std::string& name) {
  static std::map<std::string, TriMesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  const std::filesystem::path p = std::filesystem::path(MM_SHARED_MODELS) / name;
  if (!std::filesystem::exists(p)) return nullptr;
  TriMesh m = prepare_input(read_mesh(p.string()), name).mesh;
  apply_pose(pca_pose(m.V, m.F), m.V);
  return &cache.emplace(name, std::move(m)).first->second;
}

void BM_SphereMap(benchmark::State& state, const std::string& name, bool serial, bool tet) {
  const TriMesh* m = load(name);
  if (!m) {
    state.SkipWithError("no shared models");
    return;
  }
  SphereOptions opt;
  opt.force_tetrahedron = tet;
  SphereReport rep;
  for (auto _ : state) {
    SphereResult r = sphere_map(*m, opt, Exec{serial, 0});
    benchmark::DoNotOptimize(r.S.data());
    rep = r.report;
  }
  state.counters["splits_per_s"] = double(rep.splits) / rep.t_splits;
  state.counters["t_simplify"] = rep.t_simplify;
  state.counters["t_flatten"] = rep.t_flatten;
  state.counters["t_splits"] = rep.t_splits;
  state.counters["t_relax"] = rep.t_relax;
  state.counters["coarse"] = rep.coarse_vertices;
  state.counters["fallback"] = double(rep.kernel_splits + rep.bisector_splits + rep.repaired_splits);
  state.counters["area_log_mean"] = rep.distortion.area_log_mean;
  state.counters["area_log_p95"] = rep.distortion.area_log_p95;
  state.counters["area_log_max"] = rep.distortion.area_log_max;
  state.counters["angle_mean"] = rep.distortion.angle_mean;
}

}  // namespace

BENCHMARK_CAPTURE(BM_SphereMap, armadillo_parallel, std::string("armadillo.obj"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, armadillo_serial, std::string("armadillo.obj"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_parallel, std::string("horse.ply"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_serial, std::string("horse.ply"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_tetrahedron, std::string("horse.ply"), false, true)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
