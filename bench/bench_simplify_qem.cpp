// Paper 3.2 QEM simplification speed: mm::simplify vs meshopt_simplify (the yardstick) on the shared
// Armadillo and horse, to 2000 and 500 vertices, from the same PCA-normalized input. meshopt gets the
// matching face budget (2V - 4 faces) and an unbounded error. The counters of the mm runs (the serial path):
// cpu_ms (best run), meshopt_ms (best run, interleaved with them) and ratio = cpu_ms / meshopt_ms, all in
// thread CPU time. BM_SimplifyChunked: the chunked batch passes (meshes of 65536 vertices or more) on a
// generated 96k-vertex octopus to 1000 vertices, parallel (path 0) against serial (path 1) in wall time;
// each run's result is compared with the other path's, bitwise.
#include <benchmark/benchmark.h>

#include <ctime>
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"
#ifdef MM_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

using namespace mm;

namespace {

const TriMesh* model(const std::string& name) {
  static std::map<std::string, TriMesh> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  const std::string path = std::string(MM_SHARED_MODELS) + "/" + name;
  if (!std::filesystem::exists(path)) return nullptr;
  TriMesh m = read_mesh(path);
  apply_pose(pca_pose(m.V, m.F), m.V);
  return &cache.emplace(name, std::move(m)).first->second;
}

// Thread CPU time: the machine is shared, so wall time mostly measures the other jobs.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

#ifdef MM_HAVE_MESHOPT
struct MeshoptInput {
  std::vector<float> P;
  std::vector<unsigned> I, out;
  explicit MeshoptInput(const TriMesh& m) : out(3 * m.F.size()) {
    for (const Vec3& p : m.V) P.insert(P.end(), {float(p[0]), float(p[1]), float(p[2])});
    for (const Tri& t : m.F) I.insert(I.end(), {unsigned(t[0]), unsigned(t[1]), unsigned(t[2])});
  }
  size_t run(int32_t target) {
    return meshopt_simplify(out.data(), I.data(), I.size(), P.data(), P.size() / 3, sizeof(float) * 3,
                            3 * (2 * size_t(target) - 4), 1.0f, 0, nullptr);
  }
};

void BM_Meshopt(benchmark::State& state, const std::string& name) {
  const TriMesh* m = model(name);
  if (!m) return state.SkipWithError("shared model missing");
  MeshoptInput in(*m);
  size_t n = 0;
  for (auto _ : state) {
    n = in.run(static_cast<int32_t>(state.range(0)));
    benchmark::DoNotOptimize(in.out.data());
  }
  state.counters["faces"] = double(n / 3);
}
#endif

void BM_Simplify(benchmark::State& state, const std::string& name) {
  const TriMesh* m = model(name);
  if (!m) return state.SkipWithError("shared model missing");
  SimplifyOptions opt;
  opt.target_vertices = static_cast<int32_t>(state.range(0));
  opt.use_error_rule = false;
  int32_t faces = 0;
  double best = 1e30;
#ifdef MM_HAVE_MESHOPT
  MeshoptInput in(*m);
  double best_mo = 1e30;
#endif
  for (auto _ : state) {
    const double t0 = cpu_seconds();
    const SimplifyResult s = simplify(*m, opt, Exec{true, 0});  // one thread, as meshopt
    best = std::min(best, cpu_seconds() - t0);
    faces = static_cast<int32_t>(s.F.size());
#ifdef MM_HAVE_MESHOPT
    const double t1 = cpu_seconds();  // interleaved: both see the same machine load
    in.run(opt.target_vertices);
    best_mo = std::min(best_mo, cpu_seconds() - t1);
#endif
  }
  state.counters["faces"] = faces;
  state.counters["cpu_ms"] = 1e3 * best;
#ifdef MM_HAVE_MESHOPT
  state.counters["meshopt_ms"] = 1e3 * best_mo;
  state.counters["ratio"] = best / best_mo;
#endif
}

void BM_SimplifyChunked(benchmark::State& state) {
  static const TriMesh m = [] {
    TriMesh g = make_shape("octopus", 120);
    apply_pose(pca_pose(g.V, g.F), g.V);
    return g;
  }();
  static std::vector<Vec3> reference;  // the first finished run's positions, either path
  const bool serial = state.range(0) == 1;
  SimplifyOptions opt;
  opt.target_vertices = 1000;
  opt.use_error_rule = false;
  opt.length_weight = 0.01;  // the sphere stage's
  opt.chunked = true;
  SimplifyResult s;
  for (auto _ : state) {
    s = simplify(m, opt, Exec{serial, 0});
    benchmark::DoNotOptimize(s.V.data());
  }
  state.counters["vertices"] = m.num_vertices();
  if (reference.empty()) reference = s.V;
  else if (reference != s.V) state.SkipWithError("serial/parallel mismatch");
}

}  // namespace

BENCHMARK(BM_SimplifyChunked)->Arg(0)->Arg(1)->ArgName("path")->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef MM_HAVE_MESHOPT
BENCHMARK_CAPTURE(BM_Meshopt, armadillo, std::string("armadillo.obj"))->Arg(2000)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Meshopt, horse, std::string("horse.ply"))->Arg(2000)->Arg(500)->Unit(benchmark::kMillisecond);
#endif
BENCHMARK_CAPTURE(BM_Simplify, armadillo, std::string("armadillo.obj"))->Arg(2000)->Arg(500)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Simplify, horse, std::string("horse.ply"))->Arg(2000)->Arg(500)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
