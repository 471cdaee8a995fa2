// Mesh improvement for polygonized implicit surfaces: quality-increasing edge flips and tangential
// smoothing with projection back onto the zero set (Botsch et al., "Polygon Mesh Processing", ch. 6,
// isotropic remeshing without splits/collapses).
// Invariant: flips are legal (flip.hpp) and moves are accepted only if every changed face keeps its normal
// within ~25 degrees and the worst quality among them does not drop (below 0.3), so the topology never
// changes and no face becomes degenerate or folds. Deterministic (fixed visiting order, serial).
#pragma once
#include "engine/gen/polygonize.hpp"

namespace mm {

// `passes` rounds of (flip pass, smoothing pass) on a closed manifold mesh of the zero set of fn.
void refine_on_surface(TriMesh& mesh, const Implicit& fn, int passes);

}  // namespace mm
