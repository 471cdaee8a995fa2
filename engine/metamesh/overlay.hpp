// The exact overlay (common refinement) of two spherical embeddings: the supermesh of Kanai, Suzuki and
// Kimura 1998 and Alexa 2000, which the paper's 3.5 replaces by its pseudo-metamesh to save vertices
// (and which its future work (b) leaves open). Here it is built exactly, then simplified with both ends
// in view (engine/metamesh/simplify_two_ended.hpp) into the default morph mesh.
//
// Vertices: the source vertices, the target vertices (one vertex where a source and a target vertex
// coincide, as matched features do), and every crossing of a source edge with a target edge, both
// taken as great-circle arcs (kernels/arc_trace.hpp). Faces: each cell is the intersection of one source
// and one target spherical triangle, a convex spherical polygon, triangulated by clipping ears at its
// corners only (never at a vertex where the boundary runs straight), so no triangle is degenerate.
// Positions: every vertex is carried into the source face (t = 0) and the target face (t = 1) holding
// it by central (gnomonic) projection onto that face's plane, which sends arcs to straight segments:
// each cell lands as a convex planar polygon inside one source face and inside one target face. So both
// ends are the input surfaces exactly, folded nowhere the inputs are not.
//
// Every combinatorial decision (where a vertex lies, which edges cross, the order of the edges around a
// vertex, which cell corners are straight) is an exact orientation predicate on input points; the
// degenerate cases (a vertex on an arc, coincident vertices, shared arcs) follow from them. Only the
// positions of crossings are rounded. The result does not depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct OverlayReport {
  int64_t vertices = 0, faces = 0;
  int64_t source_vertices = 0, target_vertices = 0;  // N_S, N_T
  int64_t crossings = 0;            // source edge x target edge crossings
  int64_t coincident_vertices = 0;  // source vertices at a target vertex (matched features)
  int64_t vertices_on_edges = 0;    // input vertices inside an edge of the other embedding
  double seconds_locate = 0.0, seconds_trace = 0.0, seconds_cells = 0.0, seconds_total = 0.0;
};

struct Overlay {
  std::vector<Tri> F;
  std::vector<Vec3> S;                       // sphere positions
  std::vector<Vec3> source_pos, target_pos;  // 3D, on the source surface (t = 0) and the target (t = 1)
  // Per vertex: the input vertex it is on each side, or -1 (a crossing, or a vertex of the other input).
  std::vector<int32_t> source_vertex, target_vertex;
  OverlayReport report;
};

// source3d / target3d: the inputs in their own coordinates; S_src / S_tgt: their spherical embeddings
// (one unit vector per vertex, valid, features aligned). Throws mm::Error when a size differs or an
// embedding is not valid.
Overlay build_overlay(const TriMesh& source3d, const std::vector<Vec3>& S_src, const TriMesh& target3d,
                      const std::vector<Vec3>& S_tgt, const Exec& exec);

// Cheap structural check of an overlay (or of its simplification): sizes agree, indices are in range,
// positions are finite, and the spherical embedding is valid (every face positive under the exact
// predicate, degree 1). Throws mm::Error naming the first problem.
void validate(const Overlay& o, const Exec& exec);

}  // namespace mm
