// Paper 3.4: mesh warping of both spherical embeddings so that every feature pair meets at one point.
// Entry point warp_embeddings(): (1) unless opt.align is false, rotates the source sphere onto the target
// by the pairs (Kabsch, engine/warp/align.hpp); (2) fixes each pair's goal m = snap_to_sphere(s + t),
// the normalized midpoint (the paper's "middle position"); (3) in K = opt.steps steps, moves the
// controls of each mesh the fraction 1/(steps left) of their remaining great-circle arc toward m, fits
// the RBF field of eq. (2)-(5) to these control displacements (engine/warp/rbf_fit.hpp), displaces every
// vertex by it and projects back onto the sphere (kernels/rbf.hpp); (4) snaps each pair to m exactly.
//
// Invariant: after every accepted step, and at the end, both embeddings are valid
// (validate_sphere_embedding, exact predicates). A step that folds a mesh over is first repaired locally
// when the fold is small: the vertices (not controls) of the non-positive faces keep their positions of
// before the step, repeatedly, as long as at most max(64, opt.max_held_fraction |V|) are held. Long
// slivers need this: their straight edges cannot follow a curved deformation, so no step size avoids
// the flip. It fails when the held region reaches a control (a fan of slivers ending at a feature, as in
// some real embeddings). Otherwise the step is reverted and halved (the number of steps left doubles),
// at most opt.max_retries times per mesh; past that mm::Error is thrown naming the mesh, the step, the
// flipped count and the first bad face. On return each pair's two sphere points are identical doubles.
// The two meshes are warped independently (they share only the goals m).
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/warp/align.hpp"
#include "engine/warp/features.hpp"

namespace mm {

struct WarpOptions {
  // Support radius r of the CTPS C2a basis, as a chord length on the unit sphere (0 < r; r >= 2 reaches
  // the whole sphere). Default measured on 7 pairs, icosphere level 4 vs 3, pairs 0.26-0.34 apart after
  // alignment: mean |log area ratio| 0.15-0.22 for every r in 0.5..3 (it grows slowly with r), max
  // 0.9-1.5 at r = 0.5, 0.5-0.7 from r = 1.5 on; r = 1.5 keeps the worst triangle near the best.
  double radius = 1.5;
  int32_t steps = 20;        // K, the paper's 10..100; 10, 20 and 50 gave the same distortion (< 1%)
                             // on the measurement above: 20 leaves a margin before fold-overs
  int32_t degree = 1;        // polynomial P of eq. (2): 1 = a0 + A p (the paper's), 0 = a0
  int32_t max_retries = 10;  // step halvings allowed per mesh before giving up
  double max_held_fraction = 0.001;  // local repair of a folded step: at most this share of the vertices
                                     // (and at least 64) held back (0: never repair, always halve)
  bool align = true;         // Kabsch rotation of the source sphere first
  Exec exec;
};

struct MeshWarpReport {
  int32_t steps = 0;    // accepted steps
  int32_t retries = 0;  // rejected (folded) steps, each followed by a halving
  int32_t repaired_steps = 0;  // folded steps accepted after holding a few vertices back
  int64_t held_vertices = 0;   // vertices held back, summed over those steps
  std::vector<double> step_max_displacement;  // per accepted step, largest vertex move (chord)
  nlohmann::json to_json() const;
};

struct WarpReport {
  AlignReport align;
  MeshWarpReport source, target;
  int32_t pairs = 0;
  double radius = 0.0;
  int32_t degree = 1;
  double max_residual = 0.0;  // largest |s - t| over the pairs before the final snap
  double seconds = 0.0;
  std::vector<std::string> warnings;  // two pairs within 1e-3, or to be stretched/compressed by > 4x
  nlohmann::json to_json() const;
};

// Warps the valid embeddings S_src (faces F_src) and S_tgt (faces F_tgt) in place. Pairs index vertices
// of each side. Throws mm::InputError for bad pairs or options (index out of range, a vertex in two pairs,
// steps outside 1..1000, radius <= 0, invalid input embeddings, antipodal pair), mm::Error if validity
// cannot be kept.
WarpReport warp_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src, std::vector<Vec3>& S_tgt,
                           const std::vector<Tri>& F_tgt, const std::vector<FeaturePair>& pairs,
                           const WarpOptions& opt);

}  // namespace mm
