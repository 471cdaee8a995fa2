// Beyond the paper: each input simplified on its own spherical embedding before the overlay
// (engine/metamesh/overlay.hpp), so that two dense inputs are not overlaid at full size only to be
// simplified back (the overlay of cow -> horse had 177k vertices for a morph mesh of 7.6k).
//
// The one-ended case of the two-ended simplification (engine/metamesh/simplify_two_ended.hpp: Garland
// and Heckbert 1997's quadrics, half-edge collapses in batches of disjoint stars). The kept vertices keep
// their input positions and their sphere positions. A collapse is refused when the spherical embedding
// would not stay valid (exact orient_sphere), when a new face folds or is a needle, when a new face meets
// another (exact), or when a removed vertex lies farther than the tolerance from the face that covers it
// on the sphere. The intersection check runs per collapse only where the input intersects itself: a
// clean input is simplified without it, and one that intersects itself with it only on the collapses
// whose new fan's box meets the box of one of its intersecting faces (TwoEndedOptions::check_near). The
// result is then checked whole (engine/check/surface_defects.hpp): every face of an intersecting pair
// must meet such a box (so it was made by a checked collapse, or is the input's own), or the
// simplification runs again with the check on every collapse. Either way the result intersects itself
// only where the input does, in pieces, decided exactly; where the check would refuse no collapse, the
// result is the one it gives.
// Invariant: the result is closed, 2-manifold, genus 0, its embedding valid, and it does not depend on the
// thread count. The removed vertices are then carried into the overlay's simplification as points
// (TwoEndedOptions::points), so that every input vertex stays within that simplification's tolerance.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/metamesh/simplify_two_ended.hpp"

namespace mm {

struct SphereSimplified {
  TriMesh mesh;                // the kept vertices (in input order) and the new faces
  std::vector<Vec3> S;         // their sphere positions: a valid embedding
  std::vector<int32_t> input;  // per kept vertex, its input vertex
  std::vector<int32_t> kept;   // per input vertex, its kept vertex, or -1
  TwoEndedReport report;
  int64_t input_self_intersections = 0;  // of the input (count_self_intersections)
  bool checked_per_collapse = false;     // the intersection check ran per collapse in the run kept
  bool checked_near_only = false;        // ... only near the input's own intersections
  int32_t runs = 0;                      // 2 when the first run's result intersected itself elsewhere
};

// mesh and S: an input and its valid spherical embedding. tolerance: relative to mesh's bounding-box
// diagonal. pinned: input vertices kept (the feature points). Throws mm::Error when the sizes differ.
SphereSimplified simplify_on_sphere(const TriMesh& mesh, const std::vector<Vec3>& S, double tolerance,
                                    const std::vector<int32_t>& pinned, const Exec& exec);

// The mesh as the overlay of itself with itself, for the one-ended simplification
// (TwoEndedOptions::one_ended): its faces, sphere positions and positions, each vertex its own source and
// target vertex. The target positions are left empty (one-ended runs do not read them).
Overlay overlay_of_itself(const TriMesh& mesh, const std::vector<Vec3>& S);

// The input vertices that `a` removed, as points of the overlay of a and b (their sphere positions in
// S_a, the embedding of a_input): at a's end the input position, at b's end the point of b's surface that
// b's embedding puts there. a_is_source orders the two ends as the overlay does (source first).
std::vector<TwoEndedPoint> removed_points(const SphereSimplified& a, const TriMesh& a_input,
                                          const std::vector<Vec3>& S_a, const SphereSimplified& b,
                                          bool a_is_source, const Exec& exec);

}  // namespace mm
