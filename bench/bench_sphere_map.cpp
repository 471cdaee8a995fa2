// Sphere stage (paper 3.3) on the shared armadillo and horse: whole-stage time with the distortion and
// sub-stage times as counters, serial reference vs parallel path (batched vertex splits, colour-class
// relaxation); the tetrahedron path (no flattening, whose serial and parallel move orders differ) and
// the relaxation sweeps alone, each checked against its serial twin bitwise. Skips without the shared
// models.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include "engine/check/prepare_input.hpp"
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
// the serial one bitwise.
void BM_SphereTetrahedron(benchmark::State& state, const std::string& name, bool serial) {
  const TriMesh* m = load(name, state);
  if (!m) return;
  SphereOptions opt;
  opt.force_tetrahedron = true;
  static std::map<std::string, std::vector<Vec3>> reference;
  SphereReport rep;
  for (auto _ : state) {
    SphereResult r = sphere_map(*m, opt, Exec{serial, 0});
    rep = r.report;
    state.PauseTiming();
    if (serial) reference[name] = r.S;
    else if (reference.count(name) && reference[name] != r.S) state.SkipWithError("serial/parallel mismatch");
    state.ResumeTiming();
  }
  state.counters["t_splits"] = rep.t_splits;
  state.counters["t_relax"] = rep.t_relax;
  state.counters["splits_per_s"] = double(rep.splits) / rep.t_splits;
}

// Three area-target sweeps over the whole model (from its sphere map): the relaxation kernel alone.
void BM_RelaxSweeps(benchmark::State& state, const std::string& name, bool serial) {
  const TriMesh* m = load(name, state);
  if (!m) return;
  static std::map<std::string, std::vector<Vec3>> start, reference;
  if (!start.count(name)) start[name] = sphere_map(*m, SphereOptions{}, Exec{}).S;
  const SplitMesh dm = make_split_mesh(m->F, m->num_vertices(), m->F.size());
  RelaxGraph g;
  for (int32_t v = 0; v < m->num_vertices(); ++v) g.verts.push_back(v);
  split_mesh_rings(dm, g.verts, g.offset, g.nbr);
  std::vector<int32_t> row_of(m->num_vertices());
  color_relax_graph(g, row_of);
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

}  // namespace

BENCHMARK_CAPTURE(BM_SphereMap, armadillo_parallel, std::string("armadillo.obj"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, armadillo_serial, std::string("armadillo.obj"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_parallel, std::string("horse.ply"), false, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereMap, horse_serial, std::string("horse.ply"), true, false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_serial, std::string("horse.ply"), true)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_SphereTetrahedron, horse_parallel, std::string("horse.ply"), false)
    ->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_RelaxSweeps, horse_serial, std::string("horse.ply"), true)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_RelaxSweeps, horse_parallel, std::string("horse.ply"), false)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
