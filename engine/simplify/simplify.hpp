// Paper section 3.2: QEM edge-collapse simplification (Garland and Heckbert 1997), contracting only mesh
// edges and keeping the topology (closed, 2-manifold, genus 0), with every collapse recorded so that the
// sequence can be replayed backwards as vertex splits (section 3.3.3).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// Collapse i contracted edge (kept[i], removed[i]) into kept[i]. The one-ring of removed[i] at that
// moment, counter-clockwise seen from outside and starting with kept[i], is
// ring[ring_offset[i] .. ring_offset[i+1]): k, y1, ..., yj. Its faces were (r,k,y1), (r,y1,y2), ...,
// (r,yj,k). The vertex split that undoes collapse i replaces k by r in faces (k, y_m, y_m+1),
// m = 1..j-1, and adds the faces (r, k, y1) and (r, yj, k).
struct CollapseRecord {
  std::vector<int32_t> removed, kept;
  std::vector<Vec3> removed_pos;   // position of removed[i] before collapse i
  std::vector<Vec3> kept_before;   // position of kept[i] before collapse i
  std::vector<Vec3> kept_after;    // position of kept[i] after collapse i
  std::vector<int32_t> ring_offset{0};
  std::vector<int32_t> ring;

  size_t size() const { return removed.size(); }
};

struct SimplifyOptions {
  int32_t target_vertices = 0;  // stop at this many vertices (0: no count target)
  double max_error = 0.0025;    // paper's T_err: stop when MSE between versions `window` collapses apart exceeds it
  int32_t window = 100;         // collapses between the two compared versions M' and M''
  bool use_error_rule = true;   // apply the T_err stopping rule
  int32_t min_vertices = 4;     // never below this (a tetrahedron)
  // Beyond Garland-Heckbert: w * (mean face area) * (|x - a|^2 + |x - b|^2) added to the cost of edge
  // (a, b) collapsing to x. 0 is plain QEM; > 0 makes flat regions (zero quadric cost) decimate evenly,
  // short edges first, instead of into fans of needles.
  double length_weight = 0.0;
  std::vector<int32_t> pinned;  // vertices never removed nor moved: no collapse touches them
  bool record = true;           // false: no CollapseRecord (nothing to replay; needs use_error_rule off)
  // Chunked batch passes side by side on meshes of 65536 vertices or more (simplify.cpp): faster on
  // several cores, on every path the same result, but not the plain passes' (their Hausdorff distance
  // measured 0.26-1.51x the plain passes', higher in 8 of 12 cases); the sphere stage and the reduction
  // of dense morph inputs use them, `metamorph simplify` does not.
  bool chunked = false;
};

enum class StopReason { TargetReached, ErrorThreshold, NoValidCollapse };

struct SimplifyResult {
  // Vertex indexing is the input's: V has the input's size, alive[v] says whether v remains; F holds the
  // coarse faces in input vertex indices.
  std::vector<Vec3> V;
  std::vector<Tri> F;
  std::vector<uint8_t> alive;
  CollapseRecord record;
  StopReason stop = StopReason::NoValidCollapse;
  int32_t vertices = 0;  // remaining vertex count
  double last_mse = 0.0; // MSE figure at the stop (error-rule units)
};

// Simplifies a closed, 2-manifold, genus-0 mesh (validated input). Deterministic: the parallel path
// (the edges' costs computed side by side and, with `chunked` on meshes of 65536 vertices or more, the
// first batch passes' collapses in chunks side by side, simplify.cpp) gives the serial path's result bit for bit,
// whatever the thread count.
SimplifyResult simplify(const TriMesh& mesh, const SimplifyOptions& opt, const Exec& exec = {});

// Continues simplifying an already simplified result in place (used by the sphere stage's guaranteed
// path, down to a tetrahedron), appending to its record.
void simplify_further(SimplifyResult& s, const SimplifyOptions& opt, const Exec& exec = {});

// Compacts the coarse mesh: returns it with vertices renumbered 0..n-1 and fills coarse_to_input.
TriMesh compact(const SimplifyResult& s, std::vector<int32_t>& coarse_to_input);

// Replays the record backwards on s's faces from collapse `record.size()-1` down to `stop_at` (0 = all),
// restoring connectivity exactly (face order may differ). Positions are not touched.
std::vector<Tri> replay_splits(const SimplifyResult& s, size_t stop_at = 0);

const char* to_string(StopReason r);

}  // namespace mm
