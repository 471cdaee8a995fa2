// After the warp (paper 3.4, beyond it): sphere relaxation of a warped embedding toward its 3D area
// shares (kernels/relax.hpp, RelaxTarget::Area), with the feature vertices pinned. The warp's
// vertex-by-vertex steps leave a few vertices behind and crush the faces between them (cow <-> horse:
// areas down to e^-13 of their share); the metamesh then needs many error-driven levels there.
// Measured on cow -> horse: 10 sweeps take the warped horse's area |log| mean from 0.97 to 0.83, its
// minimum from -13.4 to -8.1, the metamesh from 182k to 148k vertices and the morph from 2.9 s to 2.5 s
// (with the face-error estimate of that time, engine/metamesh/metamesh.cpp).
// Invariant: a valid embedding stays valid (every move keeps its faces positive under the exact
// predicate), pinned vertices do not move, and the result does not depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// S: a valid embedding of the closed mesh (V3, F); pinned: vertex ids that keep their position.
// Returns the number of accepted moves.
int64_t relax_pinned(std::vector<Vec3>& S, const std::vector<Vec3>& V3, const std::vector<Tri>& F,
                     const std::vector<int32_t>& pinned, int32_t sweeps, const Exec& exec);

}  // namespace mm
