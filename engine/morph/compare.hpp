// Serial-vs-parallel correctness comparison of the whole morph (the design card's "serial-vs-parallel
// correctness comparison"): runs the pipeline on the serial reference path, on the parallel path with one
// thread and on the parallel path with N threads, and measures per stage the largest difference.
// The parallel path must not depend on the thread count (bitwise); the serial path may differ from it
// only where a parallel kernel batches its work differently (curvature flattening), and then both must
// be valid.
#pragma once
#include <string>
#include <vector>

#include "engine/morph/morph.hpp"

namespace mm {

struct StageDiff {
  std::string stage;    // "sphere source", "warp target", "morph start", ...
  std::string between;  // "serial vs parallel" or "parallel 1 vs N threads"
  double max_diff = 0;  // largest position difference (0 and bitwise = identical doubles)
  bool bitwise = false;
  bool same_topology = true;  // same number of vertices and the same faces
};

// What one run did where the paths may differ: each input's sphere path and its flattening moves.
struct RunSummary {
  std::string name;  // "serial reference", "parallel, 1 thread", ...
  std::string source_path, target_path;  // "paper" or "tetrahedron fallback"
  int64_t source_flatten_moves = 0, target_flatten_moves = 0;
};

struct CompareResult {
  std::vector<RunSummary> runs;  // serial, parallel 1 thread, parallel N threads
  std::vector<StageDiff> diffs;
  bool thread_invariant = true;  // every "parallel 1 vs N threads" row bitwise
  bool all_valid = true;         // every embedding of every run valid
};

CompareResult compare_paths(const std::string& source, const std::string& target, const MorphOptions& opt,
                            int threads);

}  // namespace mm
