// Batch manifests (engine/batch/manifest.hpp): parsing, path resolution, sharding. Invariant: every pair
// returned has a plain, unique folder name and resolved paths; every refusal names the manifest and the
// entry.
#include "engine/batch/manifest.hpp"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/error.hpp"

namespace mm {
namespace fs = std::filesystem;
namespace {

std::string resolve(const std::string& p, const fs::path& base) {
  if (p.empty() || p.rfind("gen:", 0) == 0 || fs::path(p).is_absolute()) return p;
  return (base / p).lexically_normal().string();
}

}  // namespace

std::vector<BatchPair> parse_manifest(std::string_view text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": malformed JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw InputError(path + ": invalid JSON: " + e.what());
  }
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
    for (const char* key : {"source", "target"})
      if (str(key, true).empty()) throw InputError(where + ": \"" + key + "\" is empty");
    p.source = resolve(str("source", true), base);
    p.target = resolve(str("target", true), base);
    p.features = resolve(str("features", false), base);
    if (e.contains("frames")) {
      if (!e["frames"].is_number_integer() || e["frames"].get<int64_t>() < 0 || e["frames"].get<int64_t>() > 100000)
        throw InputError(where + ": \"frames\" must be an integer in 0..100000");
      p.frames = e["frames"].get<int32_t>();
    }
    try {
      if (e.contains("topology")) p.topology = parse_topology(str("topology", true));
      if (e.contains("interpolation")) p.interpolation = parse_interpolation(str("interpolation", true));
    } catch (const OptionError& err) {
      throw InputError(where + ": " + err.what());
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<BatchPair> shard(const std::vector<BatchPair>& pairs, int32_t k, int32_t n) {
  if (n < 1 || k < 1 || k > n)
    throw OptionError("--shard " + std::to_string(k) + "/" + std::to_string(n) + ": need 1 <= K <= N");
  std::vector<BatchPair> out;
  for (size_t i = 0; i < pairs.size(); ++i)
    if (static_cast<int32_t>(i % n) == k - 1) out.push_back(pairs[i]);
  return out;
}

std::vector<BatchPair> read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ReadError(path + ": read error");
  return parse_manifest(ss.str(), path);
}

}  // namespace mm
