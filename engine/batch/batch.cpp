#include "engine/batch/batch.hpp"

#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "engine/core/error.hpp"
#include "engine/core/timer.hpp"

namespace mm {
namespace fs = std::filesystem;
namespace {

struct Cancelled : Error {
  Cancelled() : Error("interrupted") {}
};

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ReadError(path + ": cannot open");
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": malformed JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

double peak_memory_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

// The summary of one finished pair, from its report.
nlohmann::json pair_summary(const BatchPair& p, const nlohmann::json& r) {
  return {{"name", p.name},
          {"status", "ok"},
          {"seconds", r.at("seconds")},
          {"input_faces", r.at("source").at("faces").get<int64_t>() + r.at("target").at("faces").get<int64_t>()},
          {"morph", r.at("morph")},
          {"approximation_error", r.at("approximation_error")},
          {"surface_defects", r.at("surface_defects")},
          {"feature_residual", r.at("features").at("max_residual")}};
}

// The "totals" block of batch.json; faces = input faces of the pairs that succeeded.
nlohmann::json totals_json(size_t pairs, int64_t ok, int64_t failed, int64_t interrupted, double seconds,
                           double faces, double peak_mb) {
  return {{"pairs", pairs},
          {"ok", ok},
          {"failed", failed},
          {"interrupted", interrupted},
          {"seconds", seconds},
          {"pairs_per_minute", seconds > 0 ? 60.0 * ok / seconds : 0.0},
          {"input_faces_per_second", seconds > 0 ? faces / seconds : 0.0},
          {"peak_memory_mb", peak_mb}};
}

// Input bytes of a pair (source + target files; 0 for a file that cannot be read, which fails later).
uintmax_t pair_bytes(const BatchPair& p) {
  uintmax_t bytes = 0;
  for (const std::string* f : {&p.source, &p.target}) {
    std::error_code ec;
    const uintmax_t n = fs::file_size(*f, ec);
    if (!ec) bytes += n;
  }
  return bytes;
}

// Default concurrency: pairs at once when they are small (as many as there are threads), one pair with
// every thread when a pair is large (memory, and a large pair's kernels already keep the cores busy).
// Decided on input file sizes.
int32_t default_jobs(const std::vector<BatchPair>& pairs, int32_t threads) {
  uintmax_t largest = 0;
  for (const BatchPair& p : pairs) largest = std::max(largest, pair_bytes(p));
  constexpr uintmax_t kLargePair = 64u << 20;  // about 1M faces of OBJ text per pair
  return largest > kLargePair ? 1 : std::min<int32_t>(threads, std::max<size_t>(1, pairs.size()));
}

}  // namespace

std::atomic<bool>& batch_stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {

// The summary of a complete earlier output of `p` in dir (as output_complete defines it), or null. A
// report that does not parse or lacks a field, whatever its content, only makes the output incomplete.
nlohmann::json resumed_summary(const fs::path& dir, const BatchPair& p, int32_t max_input_vertices = 0) {
  std::ifstream f(dir / "report.json");
  if (!f) return nullptr;
  const nlohmann::json r = nlohmann::json::parse(f, nullptr, false);
  try {
    const nlohmann::json& o = r.at("options");
    if (r.at("source").at("path") != p.source || r.at("target").at("path") != p.target ||
        o.at("features") != p.features || o.at("frames") != p.frames || o.at("topology") != to_string(p.topology) ||
        o.at("interpolation") != to_string(p.interpolation) ||
        o.value("max_input_vertices", 0) != max_input_vertices)
      return nullptr;
    for (const char* name :
         {"meta_source.obj", "meta_target.obj", "sphere_source.obj", "sphere_target.obj", "morph.glb"})
      if (!fs::is_regular_file(dir / name)) return nullptr;
    for (int32_t i = 0; i < p.frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.obj", i);
      if (!fs::is_regular_file(dir / "frames" / name)) return nullptr;
    }
    return pair_summary(p, r);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

}  // namespace

bool output_complete(const fs::path& dir, const BatchPair& p) { return !resumed_summary(dir, p).is_null(); }

nlohmann::json morph_pair(const BatchPair& p, const MorphOptions& opt, const Exec& exec, const fs::path& dir,
                          const ProgressFn& progress) {
  return morph_files(p.source, p.target, opt, exec, dir, progress);
}

nlohmann::json run_batch(const std::string& manifest, const fs::path& out_dir, const BatchOptions& opt,
                         const Exec& exec) {
  Timer clock;
  const std::vector<BatchPair> pairs = shard(read_manifest(manifest), opt.shard_k, opt.shard_n);
  fs::create_directories(out_dir);
  const int32_t threads = exec.serial ? 1
                          : exec.threads > 0 ? exec.threads
                                             : std::max(1, static_cast<int32_t>(std::thread::hardware_concurrency()));
  const int32_t jobs = opt.jobs > 0 ? opt.jobs : default_jobs(pairs, threads);
  // Largest pairs first (by input bytes; ties in manifest order), so that a long pair does not start last
  // and run alone: the schedule changes only the order of work, never a pair's output.
  std::vector<size_t> order(pairs.size());
  std::vector<uintmax_t> bytes(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    order[i] = i;
    bytes[i] = pair_bytes(pairs[i]);
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return bytes[a] > bytes[b]; });

  std::vector<nlohmann::json> results(pairs.size());
  std::mutex mu;  // guards the progress state and stderr
  int32_t done = 0;
  std::vector<std::string> current(jobs);
  auto show = [&](int32_t worker, const std::string& what) {
    if (!opt.progress) return;
    std::lock_guard<std::mutex> lock(mu);
    current[worker] = what;
    const double elapsed = clock.seconds();
    std::ostringstream line;
    line << "[" << done << "/" << pairs.size() << "] ";
    for (const std::string& c : current)
      if (!c.empty()) line << c << "  ";
    line << "elapsed " << static_cast<int64_t>(elapsed) << " s";
    if (done > 0) line << ", about " << static_cast<int64_t>(elapsed / done * (pairs.size() - done)) << " s left";
    std::cerr << line.str() << "\n";
  };

  std::atomic<size_t> next{0};
  auto worker = [&](int32_t w) {
    // Every job's arena may use all the threads: TBB shares its workers among the jobs' arenas, and a pair
    // left running alone gets them all (a fixed threads / jobs share left cores idle at the end).
    tbb::task_arena arena(threads);
    for (size_t k; (k = next++) < pairs.size();) {
      const size_t i = order[k];
      const BatchPair& p = pairs[i];
      const fs::path dir = out_dir / p.name;
      nlohmann::json res;
      if (batch_stop_flag()) {
        res = {{"name", p.name}, {"status", "interrupted"}};
      } else if (opt.resume && !(res = resumed_summary(dir, p, opt.morph.max_input_vertices)).is_null()) {
        res["status"] = "complete (resumed)";
      } else {
        MorphOptions mo = opt.morph;
        mo.features = p.features;
        mo.frames = p.frames;
        mo.topology = p.topology;
        mo.interpolation = p.interpolation;
        try {
          arena.execute([&] {
            const nlohmann::json r = opt.run_pair(p, mo, exec, dir, [&](const std::string& stage) {
              if (batch_stop_flag()) throw Cancelled();
              show(w, p.name + ": " + stage);
            });
            res = pair_summary(p, r);
          });
        } catch (const Cancelled&) {
          res = {{"name", p.name}, {"status", "interrupted"}};
        } catch (const std::exception& e) {  // an internal error too: recorded, and the batch exits 70
          const ErrorKind kind = error_kind(e);
          res = {{"name", p.name}, {"status", "failed"}, {"error", e.what()}, {"kind", kind.label},
                 {"exit_status", kind.status}};
        }
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        ++done;
      }
      show(w, "");
      results[i] = std::move(res);
    }
  };
  std::vector<std::thread> workers;
  for (int32_t w = 1; w < jobs; ++w) workers.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : workers) t.join();

  int64_t ok = 0, failed = 0, interrupted = 0, faces = 0;
  for (const nlohmann::json& r : results) {
    const std::string s = r["status"];
    if (s == "failed") ++failed;
    else if (s == "interrupted") ++interrupted;
    else {
      ++ok;
      faces += r["input_faces"].get<int64_t>();
    }
  }
  const double seconds = clock.seconds();
  nlohmann::json summary = {
      {"manifest", manifest},
      {"shard", std::to_string(opt.shard_k) + "/" + std::to_string(opt.shard_n)},
      {"jobs", jobs},
      {"threads", threads},
      {"pairs", results},
      {"totals", totals_json(pairs.size(), ok, failed, interrupted, seconds, double(faces), peak_memory_mb())}};
  write_file((out_dir / "batch.json").string(), summary.dump(2) + "\n");
  return summary;
}

int batch_exit_status(const nlohmann::json& summary) {
  if (summary.at("totals").at("interrupted").get<int64_t>() > 0) return 130;
  for (const nlohmann::json& p : summary.at("pairs"))
    if (p.value("exit_status", 0) == kExitInternal) return kExitInternal;
  return summary.at("totals").at("failed").get<int64_t>() > 0 ? kExitFailure : 0;
}

nlohmann::json merge_batches(const std::vector<std::string>& paths) {
  nlohmann::json merged = {{"shards", paths}, {"pairs", nlohmann::json::array()}};
  std::map<std::string, std::string> owner;
  std::map<int64_t, nlohmann::json> by_position;  // manifest position -> pair
  int32_t shard_n = 0;
  int64_t ok = 0, failed = 0, interrupted = 0;
  double seconds = 0.0, faces = 0.0, peak = 0.0;
  for (const std::string& path : paths) {
    const nlohmann::json j = read_json_file(path);
    if (!j.contains("pairs") || !j.contains("totals")) throw InputError(path + ": not a batch.json");
    const std::string tag = j.value("shard", "1/1");
    int32_t k = 0, n = 0;
    if (std::sscanf(tag.c_str(), "%d/%d", &k, &n) != 2 || k < 1 || k > n)
      throw InputError(path + ": bad shard '" + tag + "'");
    if (shard_n == 0) shard_n = n;
    if (n != shard_n)
      throw InputError(path + ": shard " + tag + ", but " + paths[0] + " is one of " + std::to_string(shard_n));
    int64_t position = k - 1;  // shard K/N holds manifest positions K-1, K-1+N, ...
    for (const nlohmann::json& p : j["pairs"]) {
      const std::string name = p.value("name", "");
      if (auto [it, fresh] = owner.emplace(name, path); !fresh)
        throw InputError(path + ": pair '" + name + "' is also in " + it->second);
      if (!by_position.emplace(position, p).second) throw InputError(path + ": shard " + tag + " is given twice");
      position += n;
    }
    const nlohmann::json& t = j["totals"];
    ok += t.value("ok", 0);
    failed += t.value("failed", 0);
    interrupted += t.value("interrupted", 0);
    seconds = std::max(seconds, t.value("seconds", 0.0));  // shards run side by side
    faces += t.value("input_faces_per_second", 0.0) * t.value("seconds", 0.0);
    peak = std::max(peak, t.value("peak_memory_mb", 0.0));
  }
  for (auto& [position, p] : by_position) merged["pairs"].push_back(std::move(p));
  merged["totals"] = totals_json(merged["pairs"].size(), ok, failed, interrupted, seconds, faces, peak);
  return merged;
}

}  // namespace mm
