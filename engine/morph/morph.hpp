// The whole framework of the paper (Fig. 1) on two files: read and validate both inputs, PCA pose (3.1),
// spherical parameterization (3.2-3.3), feature alignment and RBF warping (3.4), the pseudo-metamesh
// (3.5), linear interpolation (3.6) and the output folder. The folder appears whole or not at all.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/exec.hpp"
#include "engine/gltf/write_glb.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "engine/metamesh/metamesh.hpp"
#include "engine/metamesh/simplify_two_ended.hpp"
#include "engine/morph/frame_path.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "engine/warp/warp.hpp"

namespace mm {

// metamesh (default): the exact overlay of the two warped embeddings, simplified with both ends in view
// (engine/metamesh/simplify_two_ended.hpp). overlay: that overlay unsimplified, both ends the inputs
// exactly. pseudo: the paper's pseudo-metamesh (3.5). source / target: the morph on that input's own
// mesh and vertex order, its vertices mapped onto the other surface through the spherical
// correspondence.
enum class Topology { Metamesh, Overlay, Pseudo, Source, Target };

struct MorphOptions {
  std::string features;       // feature-pair JSON file; empty: none (PCA frames align the spheres)
  int32_t frames = 30;        // frames written, t = 0 and t = 1 included (0: none)
  // Frame positions: rounded to float by default (what players and DCC tools hold; half the bytes of
  // the double text). meta_*.obj and sphere_*.obj are always written in full double precision.
  Precision frame_precision = Precision::Single;
  Topology topology = Topology::Metamesh;
  Interpolation interpolation = Interpolation::Rigid;
  // rigid: the frames smoothed locally where they intersect themselves (engine/morph/untangle.hpp).
  bool untangle = true;
  SphereOptions sphere;
  WarpOptions warp;
  // Sweeps of area-target relaxation of each warped embedding whose warp went vertex by vertex or held
  // vertices back, features pinned (engine/warp/relax_pinned.hpp).
  int32_t warp_relax_sweeps = 10;
  MetameshOptions metamesh;    // --topology pseudo
  TwoEndedOptions two_ended;   // --topology metamesh (the feature points are pinned)
  // --topology metamesh: each input is first simplified on its sphere to this share of
  // two_ended.tolerance (engine/metamesh/simplify_on_sphere.hpp; 0: the inputs are overlaid as they are).
  double presimplify = 0.5;
  // An input with more vertices than this is first reduced to this many by QEM, its feature vertices
  // pinned (engine/morph/reduce_input.hpp; 0: never). The errors are still measured against the input.
  int32_t max_input_vertices = 0;
  // --topology metamesh refuses, before the sphere stage, inputs whose morph would need more memory than
  // this by estimate_two_ended (engine/metamesh/simplify_two_ended.hpp), in GB (0: no limit).
  double memory_limit_gb = 8.0;
  int64_t error_samples = 100000;  // area samples per side for the approximation errors (0: skip)
  GlbOptions glb;                  // DIR/morph.glb (engine/gltf/write_glb.hpp)
  bool keep_unwarped = false;      // keep each sphere as it was before the warp (MorphSide::unwarped)
};

// Called at the start of each stage ("read", "sphere", "warp", "metamesh", "error", "write"). It may
// throw to stop the morph at that stage boundary (nothing is written then).
using ProgressFn = std::function<void(const std::string& stage)>;

// The share of a typical morph's time done when `stage` starts (0 for "read", about 0.8 for "write"; from
// the stage times of the six shared pairs), for progress bars.
double stage_start_fraction(const std::string& stage);

// One input through stages 3.1-3.4.
struct MorphSide {
  std::string path;
  MorphInput in;          // validated mesh, input coordinates (reduced: MorphOptions::max_input_vertices)
  TriMesh original;       // the validated mesh before the reduction (empty when not reduced)
  nlohmann::json reduction;  // the reduction's figures (null when not reduced)
  PoseTransform pose;     // 3.1
  SphereResult sphere;    // 3.3, warped in place by 3.4
  std::vector<Vec3> unwarped;  // sphere.S before the warp (MorphOptions::keep_unwarped only)
  double t_read = 0.0;
  // The input the morph approximates: the file's mesh, reduced or not.
  const TriMesh& input_mesh() const { return original.V.empty() ? in.mesh : original; }
};

// Everything the morph computes before writing: the two sides, the warp, and the morph itself as
// faces with start positions (t = 0) and end positions (t = 1).
struct MorphComputation {
  MorphSide src, tgt;
  std::vector<FeaturePair> pairs;
  std::vector<std::string> feature_warnings;
  WarpReport warp;
  int64_t relax_moves_src = 0, relax_moves_tgt = 0;  // accepted moves of the relaxation after the warp
  SphereValidity warped_src, warped_tgt;
  double residual = 0.0;  // largest sphere distance of a feature pair after the warp
  TriMesh start;
  std::vector<Vec3> end;
  nlohmann::json metamesh_report;
  int64_t input_intersections[2] = {-1, -1};  // the inputs' self-intersecting pairs, if a stage counted them
  double t_read = 0, t_reduce = 0, t_sphere = 0, t_warp = 0, t_meta = 0;
};

// Stages 3.1-3.6 in memory, every stage under exec.
MorphComputation compute_morph(const std::string& source, const std::string& target, const MorphOptions& opt,
                               const Exec& exec, const ProgressFn& progress = {});

// The pose path of the morph (engine/morph/pose_path.hpp): the PCA poses of both inputs, the source's
// turned onto the target's by the 3D feature points when there are at least 3 pairs. Without, by the PCA
// frames' rotation or by the morph mesh's own correspondence's (fit_common_rotation), whichever gives
// the frames of `mode` at t = 1/4, 1/2 and 3/4 fewer self-intersecting face pairs (two more set-ups of
// the path and three counts each; `linear` does not use the rotation); the same for any exec. The
// correspondence's rotation cuts spot -> cow without features and gen:hand -> gen:octopus several times
// over, and the PCA frames' does better on the built-in spot -> gen:octopus pair (README).
PosePath pose_path(const MorphComputation& c, Interpolation mode, const Exec& exec);

// Morphs SOURCE into TARGET and writes out_dir (see README: meta_source.obj, meta_target.obj,
// sphere_source.obj, sphere_target.obj, frames/frame_NNNN.obj, report.json). Returns the report.
// Throws mm::ReadError / mm::InputError for bad inputs, mm::OptionError for bad options, mm::Error when a
// stage cannot finish (a full disk included) and mm::InternalError for a broken invariant; nothing is left
// at out_dir then.
// computed: called with the computation before the files are written (the workbench keeps its views).
using ComputedFn = std::function<void(const MorphComputation&)>;
nlohmann::json morph_files(const std::string& source, const std::string& target, const MorphOptions& opt,
                           const Exec& exec, const std::filesystem::path& out_dir, const ProgressFn& progress = {},
                           const ComputedFn& computed = {});

Topology parse_topology(const std::string& s);
Precision parse_precision(const std::string& s);  // "single" or "double"
const char* to_string(Topology t);

}  // namespace mm
