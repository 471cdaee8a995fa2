// Paper 3.3.1-3.3.2 kernels, serial reference vs TBB path: one round of curvature flattening (refresh
// of K over all vertices, then |V| moves) and the star-shape test of the projection, on subdivided
// icospheres with radial noise (2.5k to 655k vertices, 1.3M faces). Throughput counters: moves/s and faces/s.
// And the whole flattening at the size the sphere stage hands it (SphereOptions::max_coarse, 1000
// vertices): generated shapes simplified to it, flattened and projected.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "engine/core/halfedges.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"
#include "engine/sphere/flatten.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/flatten.hpp"

using namespace mm;

namespace {

struct Case {
  TriMesh mesh;
  VertexRings rings;
};

// Icosahedron subdivided `levels` times, on the unit sphere, then radii 1 + smooth waves + 1% noise.
const Case& noisy_icosphere(int levels) {
  static Case cases[9];  // levels 0-8
  Case& c = cases[levels];
  if (!c.mesh.V.empty()) return c;
  TriMesh m = make_icosahedron();
  for (int l = 0; l < levels; ++l) {
    for (Vec3& p : m.V) p.normalize();
    m = subdivide_midpoint(m);
  }
  std::mt19937_64 rng(levels);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (Vec3& p : m.V) {
    p.normalize();
    p *= 1.0 + 0.2 * std::sin(3 * p.x()) * std::cos(2 * p.y()) + u(rng);
  }
  const Halfedges he = build_halfedges(m.F, m.num_vertices());
  c.rings = build_vertex_rings(he, m.num_vertices());
  c.mesh = std::move(m);
  return c;
}

void flatten_round(benchmark::State& state, bool serial) {
  const Case& c = noisy_icosphere(static_cast<int>(state.range(0)));
  const Exec exec{serial, 0};
  FlattenStep step;
  step.chi = flatten_mean_face_area(c.mesh.V, c.mesh.F, exec);
  step.dist = 1e-6;
  FlattenWork w;
  std::vector<Vec3> V;
  int64_t moves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    V = c.mesh.V;
    state.ResumeTiming();
    flatten_refresh(V, c.rings, step.chi, w, exec);
    moves += flatten_moves(V, c.rings, step, c.mesh.num_vertices(), w, exec).moves;
    benchmark::DoNotOptimize(V.data());
  }
  state.counters["vertices"] = static_cast<double>(c.mesh.num_vertices());
  state.counters["moves/s"] = benchmark::Counter(static_cast<double>(moves), benchmark::Counter::kIsRate);
}

void star_test(benchmark::State& state, bool serial) {
  const Case& c = noisy_icosphere(static_cast<int>(state.range(0)));
  int64_t faces = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(flatten_star_test(c.mesh.V, c.mesh.F, Exec{serial, 0}).back);
    faces += c.mesh.num_faces();
  }
  state.counters["faces/s"] = benchmark::Counter(static_cast<double>(faces), benchmark::Counter::kIsRate);
}

// `shape` PCA-normalized and simplified as the sphere stage does, to SphereOptions' max_coarse vertices.
TriMesh coarse_mesh(const std::string& shape) {
  TriMesh m = make_shape(shape, 0);
  apply_pose(pca_pose(m.V, m.F), m.V);
  const SphereOptions sphere;
  SimplifyOptions opt = sphere.simplify;
  opt.use_error_rule = false;
  opt.target_vertices = sphere.max_coarse;
  std::vector<int32_t> to_input;
  return compact(simplify(m, opt), to_input);
}

void BM_FlattenCoarse(benchmark::State& state, const std::string& shape, bool serial) {
  const TriMesh coarse = coarse_mesh(shape);
  std::vector<Vec3> S;
  FlattenReport rep;
  for (auto _ : state) flatten_to_sphere(coarse, FlattenOptions{}, Exec{serial, 0}, S, rep);
  state.counters["vertices"] = coarse.num_vertices();
  state.counters["moves"] = static_cast<double>(rep.iterations);
  state.counters["projected"] = rep.projected;
}
BENCHMARK_CAPTURE(BM_FlattenCoarse, hand_serial, std::string("hand"), true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FlattenCoarse, hand_parallel, std::string("hand"), false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FlattenCoarse, octopus_serial, std::string("octopus"), true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FlattenCoarse, octopus_parallel, std::string("octopus"), false)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FlattenRoundSerial(benchmark::State& s) { flatten_round(s, true); }
void BM_FlattenRoundParallel(benchmark::State& s) { flatten_round(s, false); }
void BM_StarTestSerial(benchmark::State& s) { star_test(s, true); }
void BM_StarTestParallel(benchmark::State& s) { star_test(s, false); }

}  // namespace

// Levels 3..8: 642, 2562, 10242, 40962, 163842, 655362 vertices.
BENCHMARK(BM_FlattenRoundSerial)->DenseRange(3, 8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FlattenRoundParallel)->DenseRange(3, 8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StarTestSerial)->DenseRange(4, 8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StarTestParallel)->DenseRange(4, 8)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
