// The surface-defect figures of a morph's report.json ("surface_defects"): folded edges and
// self-intersecting face pairs (engine/check/surface_defects.hpp) of the two inputs as read, and of the
// morph mesh at t = 0, 0.25, 0.5, 0.75 and 1, its positions computed as the frames compute them.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// The morph mesh's positions at time t (the frames' interpolation).
using FramePositions = std::function<void(double t, std::vector<Vec3>& out)>;

// {"dot_threshold", "source": {"folded_edges", "self_intersecting_pairs"}, "target": {...},
//  "morph": [{"t", "folded_edges", "self_intersecting_pairs"}, ...]}. known: the inputs' self-intersecting
// pairs (source, target) where a stage has counted them already, -1 where not (then they are counted).
nlohmann::json morph_defects_json(const TriMesh& source, const TriMesh& target, const std::vector<Tri>& faces,
                                  const FramePositions& at, const Exec& exec,
                                  std::array<int64_t, 2> known = {-1, -1});

}  // namespace mm
