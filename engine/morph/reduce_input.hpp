// Beyond the paper: an input far denser than the morph mesh reduced before the sphere stage
// (MorphOptions::max_input_vertices). The default morph mesh holds a few thousand vertices (the
// two-ended simplification's tolerance decides), so a 700k-vertex scan spends most of its time in a
// full-resolution sphere map whose detail the morph mesh never keeps. The reduction is the QEM
// simplification of paper 3.2 (engine/simplify/simplify.hpp) down to the vertex count, the feature
// vertices pinned; every input vertex's exact distance from the reduced surface is measured and
// reported, and the morph's approximation errors are measured against the input itself.
// Invariant: the reduced mesh is closed, 2-manifold and genus 0, every pinned vertex is kept where it
// was, and the result does not depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct ReducedInput {
  TriMesh mesh;                // the reduced input
  std::vector<int32_t> input;  // per reduced vertex, its input vertex
  std::vector<int32_t> kept;   // per input vertex, its reduced vertex, or -1
  double max_distance = 0.0;   // largest distance of an input vertex from `mesh`, / the input's bbox diagonal
  double seconds = 0.0;
};

// mesh: a validated closed genus-0 input with more than max_vertices vertices; pinned: its vertices to
// keep (the feature points).
ReducedInput reduce_input(const TriMesh& mesh, int32_t max_vertices, const std::vector<int32_t>& pinned,
                          const Exec& exec);

}  // namespace mm
