// Paper 3.3.1 and 3.3.2: iterative curvature flattening of the coarse mesh with the modified Gaussian
// curvature of eq. (1), then, every `check_every` (the paper's It) iterations, a visibility test from the
// centroid and, once every face is front-facing from it (the mesh is star-shaped about the centroid), the
// radial projection onto the unit sphere.
//
// Phases (engine/sphere/flatten.cpp): 1. the paper's flattening (max-|K| vertex to the barycentre of its
// one-ring when that moves it by more than dist), for at most paper_iterations moves or until nothing
// moves; 2. when inflate is set and the mesh is still not star-shaped: conformalized mean curvature flow
// (engine/sphere/flatten_conformal.hpp; the barycentre moves shrink long limbs into thin spikes that stay
// back-facing, the conformal flow rounds the whole mesh) started from the input, then from the result
// of phase 1, then the paper's moves with the barycentre pushed onto the unit sphere. The projection test follows every round of every phase.
//
// Defaults, measured on coarse versions (300, 1000, 3000 vertices) of the shared models and generated
// shapes: dist = 1e-4 in a frame of maximum radius 1 (the paper's moves stall below it on smooth models;
// larger values stall before limbs retract); It = |V| (a test costs O(|F|), the cost of |V| moves);
// paper_iterations = 50 |V| (phase 1 alone succeeds on the smoother models within 1..25 |V|, and beyond
// 50 |V| it rarely helps); max_iterations = 150 |V| (each of the two conformal flows takes at most 40
// steps, counted |V| each).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct FlattenOptions {
  double dist = 1e-4;            // paper's `dist`: minimum move (frame of max radius 1) for a vertex to move
  int32_t check_every = 0;       // paper's `It`: moves between projection tests (0: |V|)
  int64_t max_iterations = 0;    // budget in moves (0: 150 |V|); then give up
  bool inflate = true;           // run phase 2 after the paper's phase
  int64_t paper_iterations = 0;  // length of phase 1 when inflating (0: 50 |V|)
};

struct FlattenReport {
  int64_t iterations = 0;       // vertex moves performed (a step of the conformal flow counts |V|)
  int32_t checks = 0;           // projection tests made
  int32_t conformal_steps = 0;  // steps of phase 2's conformal flow
  bool projected = false;       // a valid embedding was reached
  double seconds = 0.0;
  std::string failure;          // why not, when !projected
};

// Flattens a compact, closed, genus-0 mesh (V, F) and projects it. On success returns true and fills S
// (|V| unit vectors) with a valid spherical embedding: validate_sphere_embedding(S, F).ok().
// On failure (budget exhausted, or nothing moves any more) returns false; S is left unspecified.
// Throws mm::InputError when the mesh is not closed genus-0 by counts, references a missing vertex, has a
// vertex of degree < 3 or encloses a non-positive volume (inside out). Deterministic for a given
// exec.serial, whatever the thread count.
bool flatten_to_sphere(const TriMesh& coarse, const FlattenOptions& opt, const Exec& exec, std::vector<Vec3>& S,
                       FlattenReport& report);

}  // namespace mm
