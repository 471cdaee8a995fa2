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

std::string resolve(const std::string& p, const fs::path& base) {
  if (p.empty() || p.rfind("gen:", 0) == 0 || fs::path(p).is_absolute()) return p;
  return (base / p).lexically_normal().string();
}

double peak_memory_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

void write_json_atomic(const fs::path& path, const nlohmann::json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << j.dump(2) << "\n";
    if (!f) throw Error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, path);
}

// The summary of one finished pair, from its report.
nlohmann::json pair_summary(const BatchPair& p, const nlohmann::json& r) {
  return {{"name", p.name},
          {"status", "ok"},
          {"seconds", r["seconds"]},
          {"input_faces", r["source"]["faces"].get<int64_t>() + r["target"]["faces"].get<int64_t>()},
          {"morph", r["morph"]},
          {"approximation_error", r["approximation_error"]},
          {"feature_residual", r["features"]["max_residual"]}};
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

std::vector<BatchPair> read_manifest(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  const nlohmann::json& list = j.is_object() && j.contains("pairs") ? j["pairs"] : j;
  if (!list.is_array()) throw InputError(path + ": expected {\"pairs\": [...]} or an array of pairs");
  const fs::path base = fs::absolute(path).parent_path();
  std::vector<BatchPair> out;
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& e = list[i];
    const std::string where = path + ": pair " + std::to_string(i);
    if (!e.is_object()) throw InputError(where + ": not an object");
    auto str = [&](const char* key, bool required) -> std::string {
      if (!e.contains(key)) {
        if (required) throw InputError(where + ": missing \"" + key + "\"");
        return "";
      }
      if (!e[key].is_string()) throw InputError(where + ": \"" + key + "\" must be a string");
      return e[key].get<std::string>();
    };
    BatchPair p;
    p.name = str("name", true);
    if (p.name.empty() || p.name == "." || p.name == ".." || p.name.find('/') != std::string::npos ||
        p.name[0] == '.')
      throw InputError(where + ": name '" + p.name + "' is not a plain folder name");
    if (auto [it, fresh] = seen.emplace(p.name, i); !fresh)
      throw InputError(where + ": duplicate name '" + p.name + "' (also pair " + std::to_string(it->second) + ")");
    p.source = resolve(str("source", true), base);
    p.target = resolve(str("target", true), base);
    p.features = resolve(str("features", false), base);
    if (e.contains("frames")) {
      if (!e["frames"].is_number_integer() || e["frames"].get<int64_t>() < 0 || e["frames"].get<int64_t>() > 100000)
        throw InputError(where + ": \"frames\" must be an integer in 0..100000");
      p.frames = e["frames"].get<int32_t>();
    }
    if (e.contains("topology")) {
      try {
        p.topology = parse_topology(str("topology", true));
      } catch (const InputError& err) {
        throw InputError(where + ": " + err.what());
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<BatchPair> shard(const std::vector<BatchPair>& pairs, int32_t k, int32_t n) {
  if (n < 1 || k < 1 || k > n)
    throw InputError("--shard " + std::to_string(k) + "/" + std::to_string(n) + ": need 1 <= K <= N");
  std::vector<BatchPair> out;
  for (size_t i = 0; i < pairs.size(); ++i)
    if (static_cast<int32_t>(i % n) == k - 1) out.push_back(pairs[i]);
  return out;
}

bool output_complete(const fs::path& dir, const BatchPair& p) {
  std::ifstream f(dir / "report.json");
  if (!f) return false;
  const nlohmann::json r = nlohmann::json::parse(f, nullptr, false);
  if (r.is_discarded() || !r.contains("options") || !r.contains("source")) return false;
  const nlohmann::json& o = r["options"];
  if (r["source"].value("path", "") != p.source || r["target"].value("path", "") != p.target ||
      o.value("features", "") != p.features || o.value("frames", -1) != p.frames ||
      o.value("topology", "") != to_string(p.topology))
    return false;
  for (const char* name : {"meta_source.obj", "meta_target.obj", "sphere_source.obj", "sphere_target.obj"})
    if (!fs::is_regular_file(dir / name)) return false;
  for (int32_t i = 0; i < p.frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.obj", i);
    if (!fs::is_regular_file(dir / "frames" / name)) return false;
  }
  return true;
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
      } else if (opt.resume && output_complete(dir, p)) {
        std::ifstream f(dir / "report.json");
        res = pair_summary(p, nlohmann::json::parse(f));
        res["status"] = "complete (resumed)";
      } else {
        MorphOptions mo = opt.morph;
        mo.features = p.features;
        mo.frames = p.frames;
        mo.topology = p.topology;
        try {
          arena.execute([&] {
            const nlohmann::json r = morph_files(p.source, p.target, mo, exec, dir, [&](const std::string& stage) {
              if (batch_stop_flag()) throw Cancelled();
              show(w, p.name + ": " + stage);
            });
            res = pair_summary(p, r);
          });
        } catch (const Cancelled&) {
          res = {{"name", p.name}, {"status", "interrupted"}};
        } catch (const std::exception& e) {
          res = {{"name", p.name}, {"status", "failed"}, {"error", e.what()}};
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
  write_json_atomic(out_dir / "batch.json", summary);
  return summary;
}

nlohmann::json merge_batches(const std::vector<std::string>& paths) {
  nlohmann::json merged = {{"shards", paths}, {"pairs", nlohmann::json::array()}};
  std::map<std::string, std::string> owner;
  int64_t ok = 0, failed = 0, interrupted = 0;
  double seconds = 0.0, faces = 0.0, peak = 0.0;
  for (const std::string& path : paths) {
    const nlohmann::json j = read_json_file(path);
    if (!j.contains("pairs") || !j.contains("totals")) throw InputError(path + ": not a batch.json");
    for (const nlohmann::json& p : j["pairs"]) {
      const std::string name = p.value("name", "");
      if (auto [it, fresh] = owner.emplace(name, path); !fresh)
        throw InputError(path + ": pair '" + name + "' is also in " + it->second);
      merged["pairs"].push_back(p);
    }
    const nlohmann::json& t = j["totals"];
    ok += t.value("ok", 0);
    failed += t.value("failed", 0);
    interrupted += t.value("interrupted", 0);
    seconds = std::max(seconds, t.value("seconds", 0.0));  // shards run side by side
    faces += t.value("input_faces_per_second", 0.0) * t.value("seconds", 0.0);
    peak = std::max(peak, t.value("peak_memory_mb", 0.0));
  }
  merged["totals"] = totals_json(merged["pairs"].size(), ok, failed, interrupted, seconds, faces, peak);
  return merged;
}

}  // namespace mm
