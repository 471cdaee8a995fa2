// Paper 3.4: mesh warping of both spherical embeddings so that every feature pair meets at one point.
// Entry point warp_embeddings(): (1) unless opt.align is false, maps the source sphere onto the target
// by the pairs (Kabsch rotation and a Moebius zoom, engine/warp/align.hpp); (2) fixes each pair's goal
// m = snap_to_sphere(s + t), the normalized midpoint (the paper's "middle position"); (3) in K = opt.steps steps, moves the
// controls of each mesh the fraction 1/(steps left) of their remaining great-circle arc toward m, fits
// the RBF field of eq. (2)-(5) to these control displacements (engine/warp/rbf_fit.hpp), displaces every
// vertex by it and projects back onto the sphere (kernels/rbf.hpp); (4) snaps each pair to m exactly.
//
// Invariant: after every accepted step, and at the end, both embeddings are valid
// (validate_sphere_embedding, exact predicates), by construction. A step whose whole proposal folds over
// is first repaired when the fold is local: the vertices (controls too) of the non-positive faces keep
// their positions of before the step (and so on for the faces around them), as long as at most
// max(64, opt.max_held_fraction |V|) are held; the rest moves at once, and the held vertices then go
// vertex by vertex (as below) toward their proposal.
// Otherwise it is reverted and halved (the steps left double), at most opt.max_retries times per mesh.
// Past that, the proposal is applied vertex by vertex (serial, vertex order, 3 passes; full move, else
// 1/2, else 1/4): a single-vertex move whose incident faces all stay strictly positive keeps a valid
// embedding valid (as in kernels/relax.cpp), so the step never fails; vertices refused keep a residual,
// and controls that fall short get their 3-ring (not controls) relaxed (kernels/relax.hpp) to open the
// compressed region around them. Each later step aims from where a control is. After the K steps,
// finishing rounds (at most opt.finishing_rounds) retry the exact goal m for the unfinished controls;
// mm::Error names the pair if one still cannot reach m. On return each pair's two sphere points are
// identical doubles. Sliver-rich real embeddings (area distortion up to e^18) need the vertex path: a
// smooth displacement flips some slivers at any step size.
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
  int32_t max_retries = 2;   // step halvings per mesh before the vertex-by-vertex path takes over
                             // (cow <-> horse: 3 gave 160 steps and 1.2-1.4 s of warp, 2 gives 80
                             // and 0.6-0.7 s at the same accuracy; 0 and 1 grew the metamesh)
  int32_t finishing_rounds = 100; // extra steps to bring controls still short of m onto it
  double max_held_fraction = 0.05;   // local repair of a folded step: at most this share of the vertices
                                     // (and at least 64) held back (0: never repair, always halve).
                                     // cow <-> horse: 0.001 left 70-80 steps to the whole vertex-by-vertex
                                     // path, 0.05 leaves 0-14 (warp 0.5-0.7 s -> 0.3-0.5 s)
  bool align = true;         // conformal alignment of the source sphere first (Kabsch rotation and,
                             // with >= 4 pairs, a Moebius zoom; engine/warp/align.hpp)
  double max_moebius = 0.6;  // |a| of the zoom at most: expansion (1 + |a|) / (1 - |a|) = 4 (0: rotation only)
  bool strict = false;       // throw when a pair cannot reach its goal; otherwise the embeddings stay
                             // valid, the pair is left apart (final_residual) and a warning says so
};

struct MeshWarpReport {
  int32_t steps = 0;    // accepted steps
  int32_t linear_steps = 0;  // of those, steps whose field had the linear polynomial (else the constant)
  int32_t retries = 0;  // rejected (folded) steps, each followed by a halving
  int32_t repaired_steps = 0;  // folded steps accepted after holding a few vertices back
  int64_t held_vertices = 0;   // vertices held back, summed over those steps
  int32_t vertex_steps = 0;    // steps applied vertex by vertex (the whole proposal folded over)
  int64_t refused_moves = 0;   // vertices left short of their proposal in those steps, summed
  int64_t relax_moves = 0;     // accepted relaxation moves around controls left short
  int32_t finishing_rounds = 0;  // extra steps after the K steps to put the controls on m
  double max_control_residual = 0.0;  // largest control-to-goal distance after the last step (0 if met)
  std::vector<std::string> unmet;     // lenient mode: why a pair was left short of its goal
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
  double final_residual = 0.0;  // largest |s - t| after it (0 unless a pair was left short)
  double seconds = 0.0;
  std::vector<std::string> warnings;  // two pairs within 1e-3, or to be stretched/compressed by > 4x
  nlohmann::json to_json() const;
};

// Warps the valid embeddings S_src (faces F_src) and S_tgt (faces F_tgt) in place. Pairs index vertices
// of each side. Throws mm::InputError for bad pairs or embeddings (index out of range, a vertex in two
// pairs, invalid input embeddings, antipodal pair), mm::OptionError for bad options (steps outside
// 1..1000, radius <= 0, finishing_rounds outside 0..1000, ...), mm::Error in strict mode if a pair cannot
// reach its goal within the finishing rounds, mm::InternalError if an embedding became invalid (a bug).
WarpReport warp_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src, std::vector<Vec3>& S_tgt,
                           const std::vector<Tri>& F_tgt, const std::vector<FeaturePair>& pairs,
                           const WarpOptions& opt, const Exec& exec);

}  // namespace mm
