// The frames of the morph mesh (engine/morph/frame_path.hpp): 30 frames of a ~100k-vertex mesh by each
// interpolation, set-up included, serial reference path vs parallel (a parallel run whose frames differ
// from the serial ones in any bit is reported as a mismatch); the same for ~1M vertices with the peak
// memory (t_factor_ms: the ordering and the numeric factor; t_nodes_ms: the right-hand sides and solves of
// the Chebyshev nodes the frames interpolate; nodes: N); and the factorization of the rigid path's Poisson
// matrix by CHOLMOD (the one used) against
// Eigen's SimplicialLDLT, and the solve of a batch of frames by each: the measurement behind that choice.
// The mesh: an irregular U capsule whose arms are bent, sheared and stretched.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <Eigen/SparseCholesky>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>

#include "engine/gen/shapes.hpp"
#include "engine/morph/frame_path.hpp"
#include "engine/simplify/normalize.hpp"

using namespace mm;

namespace {

struct Pair {
  TriMesh start;
  std::vector<Vec3> end;
  PosePath pose;
};

// res 135: 107k vertices; res 427: 1.07M vertices.
const Pair& pair(int res) {
  static std::map<int, Pair> cache;
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  auto it = cache.find(res);
  if (it != cache.end()) return it->second;
  Pair p;
  p.start = make_irregular(make_shape("u-capsule", res), 1);
  for (const Vec3& q : p.start.V)
    p.end.push_back(Vec3(q.x() + 0.3 * std::sin(2 * q.y()), 1.5 * q.y(), q.z() + 0.2 * q.x() * q.x()));
  p.pose = make_pose_path(pca_pose(p.start.V, p.start.F), pca_pose(p.end, p.start.F), {}, {});
  return cache.emplace(res, std::move(p)).first->second;
}

// All frames of one path, in frame order; the rigid path's report in `report`.
std::vector<std::vector<Vec3>> frames(const Pair& p, Interpolation mode, int32_t n, const Exec& exec,
                                      RigidReport& report) {
  const FramePath path(p.start.V, p.end, p.start.F, mode, p.pose, exec);
  if (path.rigid()) report = path.rigid()->report();
  std::vector<std::vector<Vec3>> out(n);
  sample_frames(path, n, exec, [&](int32_t i, const std::vector<Vec3>& V) { out[i] = V; });
  return out;
}

// args: resolution, interpolation (0 linear, 1 pose, 2 rigid), serial
void BM_Frames30(benchmark::State& state) {
  const int res = static_cast<int>(state.range(0));
  if (res > 200 && std::getenv("MM_BENCH_QUICK") && std::string(std::getenv("MM_BENCH_QUICK")) == "1")
    return state.SkipWithError("skipped in --quick (1M vertices)");
  const Pair& p = pair(res);
  const Interpolation mode = state.range(1) == 0 ? Interpolation::Linear
                             : state.range(1) == 1 ? Interpolation::Pose
                                                   : Interpolation::Rigid;
  const Exec exec{state.range(2) != 0, 0};
  std::vector<std::vector<Vec3>> out;
  RigidReport report;
  for (auto _ : state) {
    out = frames(p, mode, 30, exec, report);
    benchmark::DoNotOptimize(out.data());
  }
  // The serial reference, computed once per input and mode, outside the timing.
  static std::map<std::pair<int, int>, std::vector<std::vector<Vec3>>> reference;
  const auto key = std::make_pair(res, static_cast<int>(state.range(1)));
  if (exec.serial)
    reference[key] = out;
  else if (reference.count(key) && reference[key] != out)
    state.SkipWithError("serial/parallel mismatch: the frames differ");
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  state.counters["vertices"] = static_cast<double>(p.start.V.size());
  state.counters["peak_MB"] = static_cast<double>(u.ru_maxrss) / 1024.0;
  state.counters["t_setup_ms"] = 1e3 * report.setup_seconds;
  state.counters["t_factor_ms"] = 1e3 * report.factor_seconds;
  state.counters["t_nodes_ms"] = 1e3 * report.node_seconds;
  state.counters["nodes"] = report.nodes;
  state.counters["factor_nonzeros"] = static_cast<double>(report.factor_nonzeros);
}

void frame_args(benchmark::internal::Benchmark* b) {
  for (int64_t mode : {0, 1, 2})
    for (int64_t serial : {1, 0}) b->Args({135, mode, serial});
  for (int64_t serial : {1, 0}) b->Args({427, 2, serial});
}
BENCHMARK(BM_Frames30)
    ->Apply(frame_args)
    ->ArgNames({"res", "mode", "serial"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The Poisson matrix of the ~100k-vertex pair factored by CHOLMOD (supernodal, as the rigid path does)
// and by Eigen's SimplicialLDLT. arg: 0 CHOLMOD, 1 Eigen.
void BM_FactorPoisson(benchmark::State& state) {
  const Pair& p = pair(135);
  const Eigen::SparseMatrix<double> A = RigidPath::poisson_matrix(p.start.V, p.end, p.start.F);
  int64_t nonzeros = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      const SparseCholesky f(A);
      nonzeros = f.nonzeros();
    } else {
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> f(A);
      if (f.info() != Eigen::Success) return state.SkipWithError("SimplicialLDLT failed");
      nonzeros = f.matrixL().nestedExpression().nonZeros();
    }
  }
  state.counters["factor_nonzeros"] = static_cast<double>(nonzeros);
}
BENCHMARK(BM_FactorPoisson)->Arg(0)->Arg(1)->ArgNames({"eigen"})->Unit(benchmark::kMillisecond)->UseRealTime();

// The solve of 8 frames' right-hand sides (24 columns, one parallel batch) with the factors above: ours on
// CHOLMOD's supernodes, all columns in one pass, against SimplicialLDLT's solve of the same matrix.
// arg: 0 CHOLMOD + ours, 1 Eigen.
void BM_SolvePoisson(benchmark::State& state) {
  const Pair& p = pair(135);
  const Eigen::SparseMatrix<double> A = RigidPath::poisson_matrix(p.start.V, p.end, p.start.F);
  const int32_t n = static_cast<int32_t>(A.rows()), W = 24;
  Eigen::MatrixXd B(n, W);
  for (int32_t i = 0; i < n; ++i)
    for (int32_t c = 0; c < W; ++c) B(i, c) = std::sin(0.1 * i + c);
  if (state.range(0) == 0) {
    const SparseCholesky f(A);
    std::vector<double> Y(static_cast<size_t>(n) * W);
    for (auto _ : state) {
      for (int32_t i = 0; i < n; ++i)
        for (int32_t c = 0; c < W; ++c) Y[static_cast<size_t>(f.position(i)) * W + c] = B(i, c);
      f.solve_in_place(Y.data(), W);
      benchmark::DoNotOptimize(Y.data());
    }
  } else {
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> f(A);
    for (auto _ : state) {
      Eigen::MatrixXd X = f.solve(B);
      benchmark::DoNotOptimize(X.data());
    }
  }
}
BENCHMARK(BM_SolvePoisson)->Arg(0)->Arg(1)->ArgNames({"eigen"})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
