// Sphere stage (paper 3.3) on the shared armadillo and horse: whole-stage time with the distortion and
// sub-stage times as counters, serial reference vs parallel path (batched vertex splits, colour-class
// relaxation); the tetrahedron path (no flattening, whose serial and parallel move orders differ) and
// the relaxation sweeps alone, each checked against its serial twin bitwise; and a small level's many
// sweeps (generated), serial, parallel, and parallel beside a busy thread. Skips the shared models'
// rows without them.
#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "engine/check/prepare_input.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/relax.hpp"
#include "kernels/split_mesh.hpp"

using namespace mm;

namespace {

// The shared model, normalized (loaded once), or null with the benchmark skipped.
const TriMesh* load(const std::string& name, benchmark::State& state) {
  static std::map<std::string, TriMesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  const std::filesystem::path p = std::filesystem::path(MM_SHARED_MODELS) / name;
  if (!std::filesystem::exists(p)) {
    state.SkipWithError("no shared models");
    return nullptr;
  }
  TriMesh m = prepare_input(read_mesh(p.string()), name).mesh;
  apply_pose(pca_pose(m.V, m.F), m.V);
  return &cache.emplace(name, std::move(m)).first->second;
}

void BM_SphereMap(benchmark::State& state, const std::string& name, bool serial, bool tet) {
  const TriMesh* m = load(name, state);
  if (!m) return;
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

// The tetrahedron path, which replays every split from 4 vertices; the parallel run is checked against
// the serial one bitwise. Unrelaxed (--no-relax), many more splits go off the grid and wait for the
// one-by-one path: the batches must not keep meeting them (they once cost 1M vertices 3x the serial time).
void BM_SphereTetrahedron(benchmark::State& state, const std::string& name, bool serial, bool relax) {
  const TriMesh* m = load(name, state);
  if (!m) return;
  SphereOptions opt;
  opt.force_tetrahedron = true;
  opt.relax = relax;
  static std::map<std::pair<std::string, bool>, std::vector<Vec3>> reference;
  const std::pair<std::string, bool> key{name, relax};
  SphereReport rep;
  for (auto _ : state) {
    SphereResult r = sphere_map(*m, opt, Exec{serial, 0});
    rep = r.report;
    state.PauseTiming();
    if (serial) reference[key] = r.S;
    else if (reference.count(key) && reference[key] != r.S) state.SkipWithError("serial/parallel mismatch");
    state.ResumeTiming();
  }
  state.counters["t_splits"] = rep.t_splits;
  state.counters["t_relax"] = rep.t_relax;
  state.counters["splits_per_s"] = double(rep.splits) / rep.t_splits;
  state.counters["off_grid"] = double(rep.kernel_splits + rep.bisector_splits + rep.repaired_splits);
}

// Three area-target sweeps over the whole model (from its sphere map): the relaxation kernel alone.
void BM_RelaxSweeps(benchmark::State& state, const std::string& name, bool serial) {
  const TriMesh* m = load(name, state);
  if (!m) return;
  static std::map<std::string, std::vector<Vec3>> start, reference;
  if (!start.count(name)) start[name] = sphere_map(*m, SphereOptions{}, Exec{}).S;
  RelaxGraph g;
  std::vector<int32_t> row_of(m->num_vertices());
  relax_graph(make_split_mesh(m->F, m->num_vertices(), m->F.size()), g, row_of);
  RelaxParams p;
  p.target = RelaxTarget::Area;
  p.V3 = &m->V;
  std::vector<Vec3> S;
  int64_t moves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    S = start[name];
    state.ResumeTiming();
    moves = relax_sphere(S, g, p, Exec{serial, 0});
  }
  if (serial) reference[name] = S;
  else if (reference.count(name) && reference[name] != S) state.SkipWithError("serial/parallel mismatch");
  state.SetItemsProcessed(int64_t(state.iterations()) * p.sweeps * m->num_vertices());
  state.counters["moves"] = double(moves);
}

// A small level relaxed for many sweeps, as the replay's first levels are: a generated 642-vertex sphere,
// 300 area-target sweeps (thousands of colour classes in sequence). arg: 0 serial, 1 parallel, 2
// parallel beside one busy thread (another process's work on one of the cores; kernels/relax.cpp: a lane
// that waits too long goes on alone). Each parallel result is checked against the serial one bitwise.
void BM_RelaxSmallLevel(benchmark::State& state) {
  static const TriMesh m = [] {
    TriMesh t = make_irregular(make_icosphere(3), 4);
    apply_pose(pca_pose(t.V, t.F), t.V);
    return t;
  }();
  static const std::vector<Vec3> start = [] {
    SphereOptions opt;
    opt.relax = false;
    opt.force_tetrahedron = true;
    return sphere_map(m, opt, Exec{}).S;
  }();
  static std::vector<Vec3> reference;
  RelaxGraph g;
  std::vector<int32_t> row_of(m.num_vertices());
  relax_graph(make_split_mesh(m.F, m.num_vertices(), m.F.size()), g, row_of);
  const RelaxParams p{.sweeps = 300, .target = RelaxTarget::Area, .V3 = &m.V};
  const bool serial = state.range(0) == 0;
  std::atomic<bool> stop{false};
  std::thread busy;
  if (state.range(0) == 2)
    busy = std::thread([&] {
      while (!stop.load(std::memory_order_relaxed)) {
      }
    });
  std::vector<Vec3> S;
  for (auto _ : state) {
    S = start;
    relax_sphere(S, g, p, Exec{serial, 0});
  }
  stop = true;
  if (busy.joinable()) busy.join();
  if (serial) reference = S;
  else if (!reference.empty() && reference != S) state.SkipWithError("serial/parallel mismatch");
  state.counters["classes"] = double(g.class_offset.size() - 1);
}

}  // namespace

BENCHMARK(BM_RelaxSmallLevel)->Arg(0)->Arg(1)->Arg(2)->ArgName("path")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SphereMap, armadillo_parallel, std::string("armadillo.obj"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, armadillo_serial, std::string("armadillo.obj"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_parallel, std::string("horse.ply"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_serial, std::string("horse.ply"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_serial, std::string("horse.ply"), true, true)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_parallel, std::string("horse.ply"), false, true)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_unrelaxed_serial, std::string("horse.ply"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_unrelaxed_parallel, std::string("horse.ply"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_RelaxSweeps, horse_serial, std::string("horse.ply"), true)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_RelaxSweeps, horse_parallel, std::string("horse.ply"), false)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
