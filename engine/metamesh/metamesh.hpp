// Paper 3.5: the pseudo-metamesh. Start from the target's spherical mesh, locate every source vertex in it
// (ray from the origin, kernels/locate.hpp), split the faces holding more than one source vertex 1-to-4 and
// retriangulate their neighbours (engine/metamesh/refine.hpp) until each face holds at most one; then the
// target positions are the target's own vertices and the 3D midpoints of split edges, and the source
// positions are eq. (6) (engine/metamesh/map_to_surface.hpp). Paper 3.6 interpolates between the two.
// Beyond the paper (MetameshOptions::source_tolerance), faces too far from the source at t = 0 are refined
// further, so that the pseudo-metamesh does not cut the source's tips or bridge its valleys.
// Invariant: the result is closed, 2-manifold, genus 0, its spherical embedding S is valid
// (validate_sphere_embedding), target_pos lies on the target surface (a subdivision of its faces), and it
// does not depend on the thread count.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct MetameshOptions {
  int32_t max_depth = 40;  // refinement levels at most (a level halves the edges of the split faces)
  // Beyond the paper: after the separation, faces whose triangle at t = 0 is farther than source_tolerance *
  // (source bbox diagonal) from the source surface (probed at 7 points through eq. (6): the distance of
  // each triangle point to its eq. (6) surface point, an upper bound) or from a source vertex they hold
  // are split again, up to error_rounds levels. 0 disables it. 0.006 keeps the sampled Hausdorff distance
  // of the six shared pairs at 0.54-0.65% of the diagonal (limit 1%).
  double source_tolerance = 0.006;
  int32_t error_rounds = 8;
};

struct MetameshReport {
  int64_t vertices = 0, faces = 0;     // N_V, N_F of the metamesh
  int64_t source_vertices = 0, target_vertices = 0;  // N_S, N_T
  int64_t red_splits = 0, green_splits = 0, refused_splits = 0;
  int64_t walked_points = 0;
  int32_t depth = 0;                   // refinement levels performed
  int64_t faces_over = 0;              // faces still holding > 1 source vertex (0 unless max_depth hit)
  int32_t error_rounds = 0;            // error-driven levels performed
  int64_t error_splits = 0;            // faces split by them
  int64_t faces_over_tolerance = 0;    // faces still over the tolerance after them
  double max_face_error = 0.0;         // largest face error then, relative to the source bbox diagonal
  double seconds_locate = 0.0;         // source vertices in the target's sphere
  double seconds_refine = 0.0;
  double seconds_map = 0.0;            // metamesh vertices in the source's sphere, eq. (6)
  double seconds_error = 0.0;          // face errors of the error-driven levels
  double seconds_total = 0.0;
};

struct Metamesh {
  std::vector<Tri> F;
  std::vector<Vec3> S;                      // sphere positions
  std::vector<Vec3> source_pos, target_pos;  // 3D, for t = 0 and t = 1
  MetameshReport report;
};

// source3d / target3d: the inputs in their own coordinates; S_src / S_tgt: their spherical embeddings (one
// unit vector per vertex, valid, features already aligned). Throws mm::Error when a size differs or an
// embedding is not valid.
Metamesh build_metamesh(const TriMesh& source3d, const std::vector<Vec3>& S_src, const TriMesh& target3d,
                        const std::vector<Vec3>& S_tgt, const MetameshOptions& opt, const Exec& exec);

}  // namespace mm
