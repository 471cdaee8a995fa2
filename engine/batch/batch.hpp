// Batch morphing of many pairs (the users' high-resolution batches): a manifest of pairs, each morphed by
// morph_files into DIR/NAME/ (whole or not at all), failures isolated and recorded, resumable, shardable
// across machines, summed up in DIR/batch.json.
#pragma once
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/batch/manifest.hpp"
#include "engine/morph/morph.hpp"

namespace mm {

// Morphs one pair into dir, reporting each stage to progress (which throws to stop the pair at a stage
// boundary); returns the pair's report. run_batch calls BatchOptions::run_pair for every pair it morphs.
using PairMorphFn = std::function<nlohmann::json(const BatchPair& pair, const MorphOptions& opt, const Exec& exec,
                                                 const std::filesystem::path& dir, const ProgressFn& progress)>;

// The default PairMorphFn: morph_files on the pair's source and target.
nlohmann::json morph_pair(const BatchPair& pair, const MorphOptions& opt, const Exec& exec,
                          const std::filesystem::path& dir, const ProgressFn& progress);

struct BatchOptions {
  int32_t jobs = 0;          // pairs morphed at once (0: chosen from the inputs' sizes)
  bool resume = false;       // skip pairs whose output is complete and valid
  int32_t shard_k = 1, shard_n = 1;
  MorphOptions morph;        // frames/topology/interpolation/features are taken per pair from the manifest
  bool progress = true;      // progress line on stderr
  PairMorphFn run_pair = morph_pair;  // what morphs each pair (a test passes one that fails as it chooses)
};

// Set to true (e.g. by a SIGINT handler) to stop: no new pair starts, running pairs stop at their next
// stage boundary, their partial outputs are removed, batch.json records them as interrupted.
std::atomic<bool>& batch_stop_flag();

// Runs the batch and writes out_dir/batch.json; returns it. Never throws for a failing pair.
// Each pair runs under exec; concurrent pairs share its threads (one TBB worker pool).
nlohmann::json run_batch(const std::string& manifest, const std::filesystem::path& out_dir,
                         const BatchOptions& opt, const Exec& exec);

// The exit status of a batch from its summary (README, batch): 130 when a pair was interrupted, else 70
// when a pair failed on an internal error (a bug outranks a failure), else 1 when a pair failed, else 0.
int batch_exit_status(const nlohmann::json& summary);

// Joins shard summaries into one: the pairs in manifest order (shard K/N lists positions K-1, K-1+N, ...),
// totals recomputed. Throws mm::InputError when two shards report the same pair or the shards split the
// manifest into different counts.
nlohmann::json merge_batches(const std::vector<std::string>& batch_json_paths);

// True when out_dir/NAME holds a complete morph output for `pair` (report.json parses, names the same
// inputs and options, and every file it lists exists).
bool output_complete(const std::filesystem::path& pair_dir, const BatchPair& pair);

}  // namespace mm
