// Batch manifests: {"pairs": [{"name", "source", "target", "features"?, "frames"?, "topology"?,
// "interpolation"?}, ...]} (or the bare array), one morph per pair; and the shards a manifest splits into.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/morph/morph.hpp"

namespace mm {

struct BatchPair {
  std::string name;                       // output folder name under DIR
  std::string source, target, features;  // resolved paths (relative ones against the manifest's folder)
  int32_t frames = 30;
  Topology topology = Topology::Metamesh;
  Interpolation interpolation = MorphOptions{}.interpolation;
};

// Reads a manifest: {"pairs": [{"name", "source", "target", "features"?, "frames"?, "topology"?,
// "interpolation"?}, ...]}
// (or the bare array). Throws mm::ReadError if it cannot be read, mm::InputError for bad JSON, a missing
// key, a wrong type, an unsafe or duplicate name (the message names the manifest and the entry).
std::vector<BatchPair> read_manifest(const std::string& path);

// Shard K of N (1 <= K <= N): the pairs whose manifest position i satisfies i % N == K - 1. The N shards of
// a manifest partition it exactly.
std::vector<BatchPair> shard(const std::vector<BatchPair>& pairs, int32_t k, int32_t n);

// The same from text already in memory; `path` stands for the file in messages and relative paths are
// resolved against its folder. Throws mm::InputError as read_manifest does.
std::vector<BatchPair> parse_manifest(std::string_view text, const std::string& path);

}  // namespace mm
