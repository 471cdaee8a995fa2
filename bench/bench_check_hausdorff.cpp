// Speed of the sampled two-sided Hausdorff distance (100k area samples + all vertices per side, as in
// the simplification-quality measurement) on the Stanford Armadillo against a 10% meshoptimizer
// simplification of itself (a jittered copy when meshoptimizer is absent), serial vs parallel; and of
// analyze_mesh on the Armadillo subdivided twice (1.38M faces).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "engine/check/analyze.hpp"
#include "engine/check/hausdorff.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/io/mesh_io.hpp"
#ifdef MM_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

using namespace mm;

namespace {
const std::string kArmadillo = std::string(MM_SHARED_MODELS) + "/armadillo.obj";

const TriMesh& armadillo() {
  static const TriMesh m = read_mesh(kArmadillo);
  return m;
}

const TriMesh& coarse_armadillo() {
  static const TriMesh c = [] {
    const TriMesh& m = armadillo();
    TriMesh out;
    out.V = m.V;
#ifdef MM_HAVE_MESHOPT
    std::vector<float> pos;
    for (const Vec3& p : m.V) pos.insert(pos.end(), {float(p[0]), float(p[1]), float(p[2])});
    std::vector<uint32_t> idx;
    for (const Tri& t : m.F) idx.insert(idx.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
    std::vector<uint32_t> dst(idx.size());
    dst.resize(meshopt_simplify(dst.data(), idx.data(), idx.size(), pos.data(), m.V.size(), 12, idx.size() / 10,
                                1.0f, 0, nullptr));
    for (size_t i = 0; i < dst.size(); i += 3)
      out.F.push_back({int32_t(dst[i]), int32_t(dst[i + 1]), int32_t(dst[i + 2])});
#else
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n(0.0, 1e-3 * bbox_diagonal(m.V));
    for (Vec3& p : out.V) p += Vec3(n(rng), n(rng), n(rng));
    out.F = m.F;
#endif
    return out;
  }();
  return c;
}

void BM_HausdorffArmadillo(benchmark::State& state) {
  if (!std::filesystem::exists(kArmadillo)) {
    state.SkipWithError("armadillo.obj not found (MM_SHARED_MODELS)");
    return;
  }
  const TriMesh& A = armadillo();
  const TriMesh& B = coarse_armadillo();
  const Exec exec{state.range(0) == 0, 0};
  HausdorffOptions opt;
  double rel = 0;
  for (auto _ : state) {
    rel = hausdorff_relative(A, B, opt, exec);
    benchmark::DoNotOptimize(rel);
  }
  state.counters["relative"] = rel;
  state.counters["faces_B"] = double(B.F.size());
  state.counters["points"] = double(2 * opt.samples + A.V.size() + B.V.size());
  state.SetLabel(exec.serial ? "serial" : "parallel");
}
BENCHMARK(BM_HausdorffArmadillo)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_AnalyzeSubdividedArmadillo(benchmark::State& state) {
  if (!std::filesystem::exists(kArmadillo)) {
    state.SkipWithError("armadillo.obj not found (MM_SHARED_MODELS)");
    return;
  }
  static const TriMesh big = subdivide_midpoint(subdivide_midpoint(armadillo()));
  for (auto _ : state) {
    const MeshStats s = analyze_mesh(big);
    benchmark::DoNotOptimize(s.genus);
  }
  state.counters["faces"] = double(big.F.size());
}
BENCHMARK(BM_AnalyzeSubdividedArmadillo)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
