// Paper 3.3: spherical parameterization of a closed genus-0 mesh, valid by construction.
// Pipeline: simplify (3.2) -> coarse embedding (3.3.1/3.3.2 flattening and projection; when that fails,
// or when a split from the flattened mesh finds no valid position, the guaranteed path: simplify further
// to a tetrahedron, embedded as a regular tetrahedron) -> the
// vertex split sequence (3.3.3), every re-inserted vertex placed where its new faces are positive under
// the exact predicate, and its two vertices relaxed right away -> relaxation of the whole mesh at the
// coarse level, each time the vertex count grows by relax_growth (more sweeps on small levels, where they
// are cheap and needed: a limb's share of the sphere is settled while it has few vertices), and at the end.
// The default relaxation target gives faces their 3D share of area: uniform (ring centroid) targets are a
// Tutte embedding in the limit and crush limbs exponentially.
// Invariant: the embedding is valid (all faces positive, degree 1) after every split and every move;
// the result is checked at the end and an invalid one is never returned (mm::InternalError instead).
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/simplify/simplify.hpp"
#include "engine/sphere/distortion.hpp"
#include "engine/sphere/flatten.hpp"
#include "kernels/relax.hpp"

namespace mm {

struct SphereOptions {
  // The paper's rule (T_err, window), with a small length term: plain QEM decimates a flat side into
  // fans of needles (zero cost), whose vertex splits then have no room on the sphere (a 1M-face plate
  // and hand failed so).
  SimplifyOptions simplify = {.length_weight = 0.01, .pinned = {}, .record = true, .chunked = true};
  int32_t max_coarse = 1000;         // cap on the coarse mesh handed to flattening
  int32_t flatten_attempts = 2;      // flatten at max_coarse, then at 1/4 of that, ...
  FlattenOptions flatten;
  bool force_tetrahedron = false;    // skip flattening: the guaranteed path only
  bool relax = true;
  int32_t relax_sweeps = 3;          // each time the vertex count grows by relax_growth
  double relax_growth = 1.5;
  int64_t relax_budget = 100000;     // vertex moves per level: more sweeps while the mesh is small
  int32_t relax_iterations = 10;     // final sweeps at full resolution
  int32_t split_relax_rounds = 2;    // after each split: moves of the two split vertices
  RelaxTarget relax_target = RelaxTarget::Area;
};

struct SphereReport {
  std::string path;  // "paper" or "tetrahedron fallback"
  std::string path_reason;
  int32_t coarse_vertices = 0;
  int64_t flatten_iterations = 0;
  int64_t splits = 0;
  int64_t kernel_splits = 0;    // no grid candidate valid: placed in the clipped kernel polygon
  int64_t bisector_splits = 0;  // placed by the search along the angle at k
  int64_t repaired_splits = 0;  // needed a local relaxation first
  int64_t relax_moves = 0;
  double t_simplify = 0, t_flatten = 0, t_splits = 0, t_relax = 0, t_total = 0;
  SphereValidity coarse_validity, split_validity, validity;
  SphereDistortion distortion;

  nlohmann::json to_json() const;
};

struct SphereResult {
  std::vector<Vec3> S;  // one unit vector per input vertex, input order
  SphereReport report;
  TriMesh coarse;                        // the coarse mesh the splits started from (as simplified)
  std::vector<int32_t> coarse_to_input;  // its vertices' input ids
};

// mesh: validated (closed, 2-manifold, genus 0, every vertex referenced), PCA-normalized, outward CCW.
// Throws mm::Error if the mesh cannot be simplified to a tetrahedron or a split cannot be placed, and
// mm::InternalError if an embedding turned invalid (a bug).
SphereResult sphere_map(const TriMesh& mesh, const SphereOptions& opt, const Exec& exec);

// The guaranteed coarse embedding: the 4 vertices of a tetrahedron mesh F (4 faces) at a regular
// tetrahedron's corners, oriented so that all faces are positive. S is indexed like F's vertex ids.
void embed_tetrahedron(const std::vector<Tri>& F, std::vector<Vec3>& S);

// Throws mm::InternalError naming the stage after which v is not a valid embedding: the sphere map
// never returns an invalid one.
void require_valid_sphere(const SphereValidity& v, const char* stage);

}  // namespace mm
