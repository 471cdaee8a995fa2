// Paper 3.5, Figs. 6-7: the refinement of the pseudo-metamesh. Every face holding more than one of the
// points P is split 1-to-4 at its edge midpoints (new sphere vertex snap_to_sphere(a + b), new target
// position the 3D midpoint); a neighbour with 1, 2 or 3 split edges becomes 2, 3 or 4 triangles (red/green
// refinement, no propagation); the points of a split face go to the child that contains them (exact
// orient_sphere tests; a walk when rounding moved a midpoint across them). Levels repeat until every face
// holds at most one point, or max_depth levels.
// Invariant after each level: (S, F) is closed, 2-manifold and every face is positive with the exact
// predicate (a split whose children would not all be positive is refused and its faces stay as they are),
// twin[] is the halfedge twin array of F, and P[i] lies in face loc[i] (closed).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct RefineStats {
  int32_t levels = 0;          // refinement levels performed (the depth reached)
  int64_t red_splits = 0;      // faces split 1-to-4 because they held > 1 point
  int64_t green_splits = 0;    // neighbours split into 2 or 3 triangles
  int64_t refused_splits = 0;  // red splits refused because a child would not be positive
  int64_t walked_points = 0;   // points found in none of their face's children
  int64_t faces_over = 0;      // faces still holding > 1 point at the end
};

// S: sphere positions, T: 3D positions (same size), F: faces with twin array `twin` (3 |F|, closed).
// P: points on the sphere, loc[i] a face containing P[i]. All are updated in place; new vertices and faces
// are appended (a split face keeps its index for its first child). Deterministic for any Exec.
RefineStats refine_to_separate(std::vector<Vec3>& S, std::vector<Vec3>& T, std::vector<Tri>& F,
                               std::vector<int32_t>& twin, const std::vector<Vec3>& P,
                               std::vector<int32_t>& loc, int32_t max_depth, const Exec& exec);

// One level of the same refinement over the given faces (split 1-to-4 whatever they hold, neighbours
// retriangulated, points moved to their children, a split refused when a child would not be positive).
// Used by the error-driven levels of build_metamesh. Same invariant and determinism as above.
RefineStats refine_faces(std::vector<Vec3>& S, std::vector<Vec3>& T, std::vector<Tri>& F,
                         std::vector<int32_t>& twin, const std::vector<Vec3>& P, std::vector<int32_t>& loc,
                         std::vector<int32_t> faces, const Exec& exec);

}  // namespace mm
