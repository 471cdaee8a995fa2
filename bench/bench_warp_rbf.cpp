// Paper 3.4: speed of the RBF warp step (kernels/rbf.hpp), serial reference vs TBB, at 10k, 100k and 1M
// points on the unit sphere with 7 and 50 controls (support radius: the default, and 0.5 where the
// culling grid skips most controls); and one whole warp of two icospheres (fit + evaluate + validate).
#include <benchmark/benchmark.h>

#include <random>

#include "engine/warp/rbf_fit.hpp"
#include "engine/warp/warp.hpp"
#include "kernels/predicates.hpp"
#include "kernels/rbf.hpp"
#include "../tests/test_warp_shapes.hpp"

using namespace mm;

namespace {

std::vector<Vec3> on_sphere(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Vec3> P(n);
  for (Vec3& p : P) p = snap_to_sphere(Vec3(g(rng), g(rng), g(rng)));
  return P;
}

// args: points, controls, serial (0/1), radius * 10
void BM_RbfDisplace(benchmark::State& state) {
  const size_t n = state.range(0), nc = state.range(1);
  const Exec exec{state.range(2) != 0, 0};
  const std::vector<Vec3> P = on_sphere(n, 1), c = on_sphere(nc, 2);
  std::vector<Vec3> d(nc);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (Vec3& v : d) v = Vec3(u(rng), u(rng), u(rng));
  RbfField f;
  f.radius = state.range(3) / 10.0;
  rbf_fit(c, d, f);
  std::vector<Vec3> out(n);
  for (auto _ : state) benchmark::DoNotOptimize(rbf_displace(f, P, out, exec));
  state.counters["vertices/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}

void rbf_args(benchmark::internal::Benchmark* b) {
  for (int64_t n : {10000, 100000, 1000000})
    for (int64_t nc : {7, 50})
      for (int64_t serial : {1, 0}) {
        b->Args({n, nc, serial, 15});
        if (nc == 50) b->Args({n, nc, serial, 5});
      }
}
BENCHMARK(BM_RbfDisplace)->Apply(rbf_args)->ArgNames({"n", "controls", "serial", "r10"})->UseRealTime()->Unit(benchmark::kMillisecond);

// A whole warp (7 pairs, 20 steps): icosphere level `arg0` (source) vs arg0 - 1 (target).
void BM_WarpEmbeddings(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const TriMesh a = warp_test::icosphere(level), b = warp_test::icosphere(level - 1);
  std::mt19937_64 rng(4);
  const std::vector<Vec3> Sa0 = warp_test::embed(a, Vec3(1, 1, 1), warp_test::random_rotation(rng)),
                          Sb0 = warp_test::embed(b, Vec3(1.5, 1.0, 0.7), warp_test::random_rotation(rng));
  std::vector<FeaturePair> pairs;
  const std::vector<Vec3> dirs = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                                  Vec3(0, 0, 1), Vec3(0.6, 0.6, -0.5), Vec3(-0.5, -0.6, -0.6)};
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (const Vec3& d : dirs)
    pairs.push_back({"f", warp_test::nearest(Sa0, d.normalized()), warp_test::nearest(Sb0, turn * d.normalized())});
  WarpOptions opt;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<Vec3> Sa = Sa0, Sb = Sb0;
    state.ResumeTiming();
    benchmark::DoNotOptimize(warp_embeddings(Sa, a.F, Sb, b.F, pairs, opt, Exec{state.range(1) != 0, 0}).max_residual);
  }
  state.counters["vertices"] = static_cast<double>(Sa0.size() + Sb0.size());
}
BENCHMARK(BM_WarpEmbeddings)
    ->Args({6, 1})->Args({6, 0})->Args({8, 1})->Args({8, 0})
    ->ArgNames({"level", "serial"})->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
