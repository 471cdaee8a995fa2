// The in-between shapes of the three interpolations (engine/morph/frame_path.hpp) on one morph mesh:
// the six shared directed pairs with their features, spot -> cow without features, and a generated pair
// without features (hand -> octopus). 9 frames; over the 7 middle ones: self-intersecting face pairs and
// folded edges summed (engine/check/surface_defects.hpp; si_middle_new: the pairs among them that
// intersect at neither end, which the interpolation made), the smallest enclosed volume in the common
// frame (the pose path's scale taken out) over the smaller end's, and the largest per-frame mean and max
// of the rigidity error ||J - R|| (engine/morph/rigidity.hpp). The ends' own counts beside them. Also the
// wall time of the path's set-up and the 9 frames (parallel path). rigid_untangle: the rigid frames with
// the local smoothing where they intersect themselves (engine/morph/untangle.hpp), its rounds and vertices. The morph itself is computed once per
// pair, outside the timing. The shared pairs skip without the shared models; --quick runs spot -> cow only.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>

#include "bench/shared_pairs.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/timer.hpp"
#include "engine/gen/topology.hpp"
#include "engine/morph/morph.hpp"
#include "engine/morph/rigidity.hpp"

using namespace mm;

namespace {

struct Input {
  std::string source, target, features;  // features empty: none
};

const MorphComputation& morph_of(const std::string& key, const Input& in) {
  static std::map<std::string, MorphComputation> cache;
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  MorphOptions opt;
  opt.features = in.features;
  return cache.emplace(key, compute_morph(in.source, in.target, opt, Exec{})).first->second;
}

double common_volume(const std::vector<Vec3>& V, const std::vector<Tri>& F, const PosePath& pose, double t) {
  const PosePath::Placement at = pose.placement(t);  // common x is at M x / s + c
  return signed_volume(TriMesh{V, F}) * at.s * at.s * at.s / at.M.determinant();
}

void BM_MiddleFrames(benchmark::State& state, const std::string& key, const Input& in, Interpolation mode,
                     bool untangle) {
  const bool quick = std::getenv("MM_BENCH_QUICK") && std::string(std::getenv("MM_BENCH_QUICK")) == "1";
  if (in.source.empty()) return state.SkipWithError("no shared models");
  if (quick && key != "spot_cow") return state.SkipWithError("skipped in --quick");
  const MorphComputation& c = morph_of(key, in);
  const PosePath pose = pose_path(c, mode, Exec{});
  const Exec exec;
  std::vector<double> t;
  for (int i = 0; i <= 8; ++i) t.push_back(i / 8.0);
  std::vector<std::vector<Vec3>> X;
  double seconds = 0.0;
  for (auto _ : state) {
    Timer timer;
    const FramePath path(c.start.V, c.end, c.start.F, mode, pose, exec, untangle);
    path.frames(t, X);
    seconds = timer.seconds();
    if (path.untangle()) {
      state.counters["untangle_rounds"] = path.untangle()->report().rounds;
      state.counters["untangle_vertices"] = static_cast<double>(path.untangle()->report().vertices);
    }
  }
  const std::vector<Tri>& F = c.start.F;
  const double v0 = common_volume(X[0], F, pose, 0.0), v1 = common_volume(X[8], F, pose, 1.0);
  // The pairs that intersect at an end (the morph mesh's own defects, the same whatever the interpolation).
  std::vector<std::pair<int32_t, int32_t>> ends, pairs;
  const int64_t si_ends = count_self_intersections(X[0], F, exec, &pairs);
  ends = pairs;
  const int64_t si_ends1 = count_self_intersections(X[8], F, exec, &pairs);
  ends.insert(ends.end(), pairs.begin(), pairs.end());
  std::sort(ends.begin(), ends.end());
  int64_t si = 0, si_new = 0, folds = 0;
  double vmin = 1e300, mean = 0.0, max = 0.0;
  for (int k = 1; k < 8; ++k) {
    si += count_self_intersections(X[k], F, exec, &pairs);
    for (const auto& p : pairs) si_new += !std::binary_search(ends.begin(), ends.end(), p);
    folds += count_folded_edges(X[k], F, exec);
    vmin = std::min(vmin, common_volume(X[k], F, pose, t[k]));
    const RigidityError r = rigidity_error(X[0], X[k], F, exec);
    mean = std::max(mean, r.mean);
    max = std::max(max, r.max);
  }
  state.counters["vertices"] = static_cast<double>(c.start.V.size());
  state.counters["si_ends"] = static_cast<double>(si_ends + si_ends1);
  state.counters["folds_ends"] = static_cast<double>(count_folded_edges(X[0], F, exec) +
                                                     count_folded_edges(X[8], F, exec));
  state.counters["si_middle"] = static_cast<double>(si);
  state.counters["si_middle_new"] = static_cast<double>(si_new);
  state.counters["folds_middle"] = static_cast<double>(folds);
  state.counters["volume_min_ratio"] = vmin / std::min(v0, v1);
  state.counters["rigidity_mean"] = mean;
  state.counters["rigidity_max"] = max;
  state.counters["t_frames_ms"] = 1e3 * seconds;
}

Input shared(const std::string& pair, bool reverse, bool features) {
  Input in;
  const std::string f = mm::bench::pair_features(pair, reverse, in.source, in.target);
  if (f.empty()) return Input{};
  if (features) in.features = f;
  return in;
}

void register_all() {
  const std::vector<std::pair<std::string, Input>> pairs = {
      {"armadillo_homer", shared("armadillo-homer", false, true)},
      {"homer_armadillo", shared("armadillo-homer", true, true)},
      {"cow_horse", shared("cow-horse", false, true)},
      {"horse_cow", shared("cow-horse", true, true)},
      {"spot_cow", shared("spot-cow", false, true)},
      {"cow_spot", shared("spot-cow", true, true)},
      {"spot_cow_nofeatures", shared("spot-cow", false, false)},
      {"gen_hand_octopus", {"gen:hand", "gen:octopus", ""}},
  };
  for (const auto& [key, in] : pairs)
    for (Interpolation mode : {Interpolation::Linear, Interpolation::Pose, Interpolation::Rigid})
      for (bool untangle : {false, true}) {
        if (untangle && mode != Interpolation::Rigid) continue;
        const std::string name = std::string(to_string(mode)) + (untangle ? "_untangle" : "");
        benchmark::RegisterBenchmark(("BM_MiddleFrames/" + key + "/" + name).c_str(), BM_MiddleFrames, key, in,
                                     mode, untangle)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1)
            ->UseRealTime();
      }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
