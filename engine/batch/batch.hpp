// Batch morphing of many pairs (the users' high-resolution batches): a manifest of pairs, each morphed by
// morph_files into DIR/NAME/ (whole or not at all), failures isolated and recorded, resumable, shardable
// across machines, summed up in DIR/batch.json.
#pragma once
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/batch/manifest.hpp"
#include "engine/morph/morph.hpp"

namespace mm {

struct BatchOptions {
  int32_t jobs = 0;          // pairs morphed at once (0: chosen from the inputs' sizes)
  bool resume = false;       // skip pairs whose output is complete and valid
  int32_t shard_k = 1, shard_n = 1;
  MorphOptions morph;        // frames/topology/interpolation/features are taken per pair from the manifest
  bool progress = true;      // progress line on stderr
};

// Set to true (e.g. by a SIGINT handler) to stop: no new pair starts, running pairs stop at their next
// stage boundary, their partial outputs are removed, batch.json records them as interrupted.
std::atomic<bool>& batch_stop_flag();

// Runs the batch and writes out_dir/batch.json; returns it. Never throws for a failing pair.
// Each pair runs under exec; concurrent pairs share its threads (one TBB worker pool).
nlohmann::json run_batch(const std::string& manifest, const std::filesystem::path& out_dir,
                         const BatchOptions& opt, const Exec& exec);

// Joins shard summaries into one: the pairs in manifest order (shard K/N lists positions K-1, K-1+N, ...),
// totals recomputed. Throws mm::InputError when two shards report the same pair or the shards split the
// manifest into different counts.
nlohmann::json merge_batches(const std::vector<std::string>& batch_json_paths);

// True when out_dir/NAME holds a complete morph output for `pair` (report.json parses, names the same
// inputs and options, and every file it lists exists).
bool output_complete(const std::filesystem::path& pair_dir, const BatchPair& pair);

}  // namespace mm
