// Paper 3.4: the user's corresponding feature vertices, read from a JSON file
//   {"pairs": [{"name": "nose", "source": 890, "target": 37124}, {"source": [0.1, 0.2, 0.3], ...}]}
// Each side is a 0-based vertex index in that input FILE's own vertex order, or [x, y, z] in the input's
// coordinates, snapped to the nearest (kept) vertex with a KD-tree (nanoflann). "name" is optional
// (default "pair <i>"); other top-level keys (e.g. "source"/"target" file names) are ignored.
//
// Invariant of the result: every index is a kept internal vertex, and no vertex is used twice on a side.
// Warning rule: two features of one side closer than 1% of that side's bounding-box diagonal (input
// coordinates) are reported; the warp can honour both only by compressing the surface between them
// heavily (and fails if they land on the same sphere point).
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

struct FeatureSide {
  std::string name;                            // "source" or "target" (used in messages)
  const std::vector<Vec3>* positions = nullptr;  // internal vertex order, input coordinates
  const std::vector<int32_t>* from_file = nullptr;  // file index -> internal index or -1 (dropped);
                                                    // nullptr: identity (nothing dropped)
};

struct FeaturePair {
  std::string name;
  int32_t source = -1, target = -1;  // internal vertex indices
};

// Reads `path`. Throws mm::ReadError if it cannot be read, mm::InputError for malformed JSON or invalid
// features (the message names the file, the pair's index and name, and the problem).
std::vector<FeaturePair> read_features(const std::string& path, const FeatureSide& src,
                                       const FeatureSide& tgt, std::vector<std::string>& warnings);

// The same from text already in memory; `name` stands for the file in messages.
std::vector<FeaturePair> parse_features(std::string_view text, const std::string& name,
                                        const FeatureSide& src, const FeatureSide& tgt,
                                        std::vector<std::string>& warnings);

}  // namespace mm
