// Surface-defect measures (engine/check/surface_defects.hpp), serial reference vs parallel path:
// self-intersecting face pairs and folded edges on
// - clean meshes: the generated thin plate (flat sides: coplanar neighbours everywhere) at ~100k and ~1M
//   faces, and the icosphere made irregular at 82k and 1.3M faces;
// - a crumpled icosphere of 328k faces (every vertex moved up to 0.6 edge lengths per coordinate), with
//   intersections everywhere, like a pseudo-metamesh at t = 0.
// The parallel runs check their result against the serial one and report a mismatch as an error.
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <string>

#include "engine/check/surface_defects.hpp"
#include "engine/gen/shapes.hpp"

using namespace mm;

namespace {

// Mesh k: 0, 1 the plate at res 145 and 450; 2, 3 the irregular icosphere of level 6 and 8; 4 crumpled.
const TriMesh& mesh(int k) {
  static std::map<int, TriMesh> cache;
  auto it = cache.find(k);
  if (it != cache.end()) return it->second;
  TriMesh m;
  if (k <= 1) {
    m = make_thin_plate(k == 0 ? 145 : 450);
  } else if (k <= 3) {
    m = make_irregular(make_icosphere(k == 2 ? 6 : 8), 1);
  } else {
    m = make_icosphere(7);
    const double edge = (m.V[m.F[0][0]] - m.V[m.F[0][1]]).norm();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.6 * edge, 0.6 * edge);
    for (Vec3& p : m.V) p += Vec3(u(rng), u(rng), u(rng));
  }
  return cache.emplace(k, std::move(m)).first->second;
}

const char* kNames[] = {"plate_100k", "plate_1M", "icosphere_82k", "icosphere_1.3M", "crumpled_328k"};

using Count = int64_t (*)(const TriMesh&, const Exec&);

void run(benchmark::State& state, bool serial, Count count) {
  const int k = static_cast<int>(state.range(0));
  const TriMesh& m = mesh(k);
  static std::map<std::pair<Count, int>, int64_t> reference;  // the serial results
  int64_t n = 0;
  for (auto _ : state) {
    n = count(m, Exec{serial, 0});
    benchmark::DoNotOptimize(n);
  }
  const auto key = std::make_pair(count, k);
  if (serial) {
    reference[key] = n;
  } else {
    if (!reference.count(key)) reference[key] = count(m, Exec{true, 0});
    if (reference[key] != n)
      state.SkipWithError(("serial/parallel mismatch: " + std::to_string(reference[key]) + " vs " +
                           std::to_string(n)).c_str());
  }
  state.counters["faces"] = static_cast<double>(m.F.size());
  state.counters["found"] = static_cast<double>(n);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(m.F.size()));
  state.SetLabel(std::string(kNames[k]) + (serial ? " serial" : " parallel"));
}

int64_t intersections(const TriMesh& m, const Exec& e) { return count_self_intersections(m.V, m.F, e); }
int64_t folds(const TriMesh& m, const Exec& e) { return count_folded_edges(m.V, m.F, e); }

void BM_SelfIntersectionsSerial(benchmark::State& s) { run(s, true, intersections); }
void BM_SelfIntersectionsParallel(benchmark::State& s) { run(s, false, intersections); }
void BM_FoldedEdgesSerial(benchmark::State& s) { run(s, true, folds); }
void BM_FoldedEdgesParallel(benchmark::State& s) { run(s, false, folds); }

}  // namespace

BENCHMARK(BM_SelfIntersectionsSerial)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SelfIntersectionsParallel)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FoldedEdgesSerial)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FoldedEdgesParallel)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
