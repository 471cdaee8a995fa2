// Paper 3.3.3: the vertex split sequence from the coarse embedding back to the full mesh, each
// re-inserted vertex placed where its new faces are positive under the exact predicate
// (kernels/split.hpp), with the relaxation of every level and the final one (kernels/relax.hpp).
// Invariant: the embedding is valid after every split and every move. The serial reference replays the
// splits one by one; the parallel path applies batches of commuting splits (kernels/split_batch.hpp)
// side by side, with bitwise the same positions and faces.
#pragma once
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/simplify/simplify.hpp"
#include "engine/sphere/sphere_map.hpp"

namespace mm {

// From the coarse embedding of s in S (its vertices' slots) to all of mesh's vertices. Returns "" on
// success, else why a split found no valid position (S is then partial). Fills rep's split and
// relaxation counts and times, and its validity after the splits and after the relaxation.
std::string split_to_full(const TriMesh& mesh, const SimplifyResult& s, const SphereOptions& opt,
                          const Exec& exec, std::vector<Vec3>& S, SphereReport& rep);

}  // namespace mm
