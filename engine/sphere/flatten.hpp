// Paper 3.3.1 and 3.3.2: iterative curvature flattening of the coarse mesh with the modified Gaussian
// curvature of eq. (1), then, every `check_every` (the paper's It) iterations, a visibility test from the
// centroid and, once every face is front-facing from it (the mesh is star-shaped about the centroid), the
// radial projection onto the unit sphere.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct FlattenOptions {
  double dist = 1e-4;            // paper's `dist`: minimum move (normalized frame) for a vertex to be moved
  int32_t check_every = 0;       // paper's `It`: iterations between projection tests (0: |V|)
  int64_t max_iterations = 0;    // budget (0: a default proportional to |V|); then give up
  Exec exec;
};

struct FlattenReport {
  int64_t iterations = 0;   // vertex moves performed
  int32_t checks = 0;       // projection tests made
  bool projected = false;   // a valid embedding was reached
  double seconds = 0.0;
  std::string failure;      // why not, when !projected
};

// Flattens a compact, closed, genus-0 mesh (V, F) and projects it. On success returns true and fills S
// (|V| unit vectors) with a valid spherical embedding: validate_sphere_embedding(S, F).ok().
// On failure (budget exhausted) returns false; S is left unspecified.
bool flatten_to_sphere(const TriMesh& coarse, const FlattenOptions& opt, std::vector<Vec3>& S,
                       FlattenReport& report);

}  // namespace mm
