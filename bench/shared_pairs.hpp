// The shared pairs of ../shared/models/pairs for the benchmarks: the two model paths and the feature
// file, reversed when asked.
#pragma once
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace mm::bench {

// The pair file, reversed when asked (source and target swapped), written beside the benchmark's output.
inline std::string pair_features(const std::string& pair, bool reverse, std::string& source, std::string& target) {
  const std::filesystem::path dir = MM_SHARED_MODELS;
  const std::filesystem::path file = dir / "pairs" / (pair + ".json");
  if (!std::filesystem::exists(file)) return "";
  nlohmann::json j = nlohmann::json::parse(std::ifstream(file));
  source = (dir / j["source"].get<std::string>()).string();
  target = (dir / j["target"].get<std::string>()).string();
  if (!reverse) return file.string();
  std::swap(source, target);
  for (auto& p : j["pairs"]) std::swap(p["source"], p["target"]);
  const std::filesystem::path out = std::filesystem::temp_directory_path() / ("mm-bench-" + pair + "-reverse.json");
  std::ofstream(out) << j.dump();
  return out.string();
}

}  // namespace mm::bench
