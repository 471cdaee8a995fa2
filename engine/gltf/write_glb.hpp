// The morph as a binary glTF 2.0 file (Khronos glTF 2.0 specification, 3.7.2.2 "Morph Targets" and
// 3.11 "Animations"), written with tinygltf. One mesh: the morph mesh with its positions and normals at
// t = 0 as the base. K key frames of the interpolation at times t_0 = 0 < t_1 < ... < t_{K-1} = 1 become
// K - 1 morph targets, target k holding the position (and normal) deltas P(t_k) - P(0); an animation of
// the mesh weights blends consecutive key frames: on [t_{k-1}, t_k] target k - 1 goes from weight 1 to 0
// and target k from 0 to 1, so the file plays the key frames' piecewise linear path over `duration`
// seconds. A linear interpolation is exact with one target (K = 2). K is given (evenly spaced keys), or
// chosen: from the two ends, each interval whose chord is farther than a tolerance from the exact path
// halfway is split there, until none is (keys are denser where the path bends).
//
// Compression: `quantize` stores positions and position deltas as 16-bit normalized integers and
// normals as 8-bit ones (KHR_mesh_quantization, quantized with meshoptimizer), the node's scale and
// translation undoing the positions' quantization frame.
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// Positions of every morph-mesh vertex at time t in [0, 1] into out (resized). Called from several
// threads at once on the parallel path, each with its own out.
using PositionsAt = std::function<void(double t, std::vector<Vec3>& out)>;

enum class GlbCompression { None, Quantize };

struct GlbOptions {
  bool enabled = true;
  // Key frames of a non-linear path (t = 0 and t = 1 included), >= 2, evenly spaced; 0: intervals split
  // where the chord is farther than key_error from the exact path halfway, up to 65 keys.
  int32_t keys = 0;
  double key_error = 0.002;  // relative to the bounding-box diagonal
  double duration = 2.0;   // seconds the animation takes
  GlbCompression compression = GlbCompression::None;
};

struct GlbReport {
  int32_t keys = 0, targets = 0;
  int64_t bytes = 0;
  // Largest distance between the file's piecewise linear path and the exact positions, over every
  // vertex at the midpoints between key frames, relative to the larger end's bounding-box diagonal
  // (0 for a linear path, which the file holds exactly).
  double key_error_relative = 0.0;
  double seconds = 0.0;
  nlohmann::json to_json() const;
};

// Writes path (through a temporary file renamed at the end). F: the faces; at: the morph's positions.
// linear: the path is linear in t, so one target holds it exactly. Throws mm::Error when it cannot write.
GlbReport write_glb(const std::string& path, const std::vector<Tri>& F, const PositionsAt& at, bool linear,
                    const GlbOptions& opt, const Exec& exec);

GlbCompression parse_glb_compression(const std::string& s);  // "none" or "quantize"
const char* to_string(GlbCompression c);

}  // namespace mm
