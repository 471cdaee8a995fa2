// The paper's future work (b), "the re-triangulation of the pseudo supermesh leaves room for
// optimization": the exact overlay (engine/metamesh/overlay.hpp) simplified with both ends in view, the
// default morph mesh. The QEM machinery of paper 3.2 (Garland and Heckbert 1997) on two positions per
// vertex: half-edge collapses, so that the kept vertex keeps its two positions, which lie on the two
// input surfaces, ordered by the sum of the source-side and the target-side quadric errors (each in
// units of its end's bounding-box diagonal) plus a small length term (short edges, the overlay's
// slivers, first).
//
// A collapse u -> v is refused when
//   - it breaks the link condition, or u is pinned (the feature points);
//   - a face of v's new fan is not strictly positive on the sphere (exact orient_sphere), so the
//     spherical embedding stays a valid bijection;
//   - at t = 0 or t = 1 an edge of the new fan folds (unit normals' dot below fold_dot), or a new face is
//     a needle (shape below min_shape, unless no better than the face it replaces was);
//   - at t = 0 or t = 1 a new face meets another face other than at a shared vertex or edge (exact,
//     CGAL's rule; kernels/tri_tri.hpp), so the morph mesh intersects itself only where an input does
//     (at the ends in check_intersections: the caller may leave an end out and verify it afterwards);
//   - at t = 0 or t = 1 an overlay vertex removed so far, or one of the caller's points (the input
//     vertices that simplify_on_sphere removed before the overlay), lies farther than tolerance x (that
//     end's bbox diagonal) from the face that now covers it on the sphere. Every removed vertex and point
//     stays attached to the face whose spherical triangle holds it, so this bounds the distance from
//     every input vertex and every edge crossing to the morph mesh at both ends.
// Invariant: closed, 2-manifold, genus 0, valid spherical embedding; deterministic (one sequential
// collapse order; the parallel path only computes the initial costs, with the same result).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/metamesh/overlay.hpp"

namespace mm {

// A point to keep within the tolerance at both ends, like the overlay's vertices: its sphere position and
// its positions at the source and the target end (an input vertex that an earlier simplification removed).
struct TwoEndedPoint {
  Vec3 s, p[2];
};

struct TwoEndedOptions {
  double tolerance = 0.002;     // relative to each end's bounding-box diagonal
  double length_weight = 0.01;  // x mean face area x squared edge length, per end (units of the diagonal)
  double fold_dot = -0.5;       // a new fan edge's two unit normals may not have a lower dot product
  double min_shape = 0.02;      // 4 sqrt(3) area / sum of squared edges of a new face
  int32_t rounds = 2;           // retries of every refused candidate once none is left
  bool check_intersections[2] = {true, true};  // the exact intersection check, per end (source, target)
  // Per end: if not empty, the intersection check runs only on a collapse whose new fan's box meets one
  // of these boxes (in the overlay's coordinates at that end; grown by 1e-6 of its diagonal), e.g. those
  // of the faces where an input intersects itself. A face elsewhere may then meet another: the caller
  // verifies the result (engine/metamesh/simplify_on_sphere.cpp).
  std::vector<std::pair<Vec3, Vec3>> check_near[2];
  std::vector<int32_t> pinned;  // vertices never removed
  // Both ends are one surface: everything is checked at the source end only (simplify_on_sphere). The
  // overlay's target_pos is not read (it may be empty), and on return it equals source_pos.
  bool one_ended = false;
  std::vector<TwoEndedPoint> points;  // kept within the tolerance too, attached where the sphere holds them
};

struct TwoEndedReport {
  int64_t vertices_before = 0, vertices = 0, faces = 0, collapses = 0;
  int64_t refused_link = 0, refused_sphere = 0, refused_shape = 0, refused_fold = 0, refused_error = 0,
          refused_intersection = 0;
  int32_t passes = 0, retries = 0;
  double max_error_source = 0.0, max_error_target = 0.0;  // largest attached-vertex distance, / diagonal
  double seconds = 0.0;
  // Of seconds, per phase of the passes: choosing the candidates (serial), checking them (parallel),
  // applying the accepted ones (their conflicts and collapses parallel; the grid inserts in order, the
  // two ends' grids side by side), updating costs and requeueing (the costs and keys parallel), and
  // building the grids (the two ends side by side).
  double seconds_choose = 0.0, seconds_check = 0.0, seconds_apply = 0.0, seconds_requeue = 0.0,
         seconds_grids = 0.0;
};

// The overlay's vertex count and the peak memory of the morph up to the end of this simplification,
// estimated from the inputs' sizes before any of it is built: the vertices of both inputs plus their
// edges' crossings, about 3.5 sqrt(source edges x target edges) for the embeddings of this pipeline
// (3.1 on armadillo -> homer, 3.6 on cow -> horse; the estimate is within 8-20% of the overlay on all
// six shared pairs), and about 2.2 KB per overlay vertex (peak RSS of cow -> horse, 392 MB for 177k
// overlay vertices; armadillo -> horse subdivided to 1.4M and 1.6M faces had reached 18.6 GB for an
// estimated 9.2M when it was stopped).
struct TwoEndedEstimate {
  int64_t overlay_vertices = 0;
  double bytes = 0.0;
};
TwoEndedEstimate estimate_two_ended(int64_t source_vertices, int64_t source_faces, int64_t target_vertices,
                                    int64_t target_faces);

// Simplifies o in place (vertices renumbered compactly, per-vertex provenance kept); o is left
// unspecified if it throws.
TwoEndedReport simplify_two_ended(Overlay& o, const TwoEndedOptions& opt, const Exec& exec);

}  // namespace mm
