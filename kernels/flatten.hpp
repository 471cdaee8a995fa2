// Paper 3.3.1 and 3.3.2, hot loops: modified Gaussian curvature (eq. 1), the curvature-driven moves of
// vertices to the barycentre of their one-ring, and the star-shape (front-facing) test of the projection.
// Every function has a plain serial reference (flatten_serial.cpp) and a TBB path (flatten_parallel.cpp)
// behind one interface chosen by mm::Exec.
//
// Invariants: curvature values and per-face results do not depend on the schedule (each is computed by
// one formula from the current positions; sums run in index order). The move loop of either path only
// ever moves a vertex to the target computed from its current neighbours (flatten_target); the
// connectivity is untouched.
// The serial path moves one vertex at a time (max-heap on |K|); the parallel path moves batches of
// vertices with disjoint closed one-rings, so it follows a different but thread-count-independent order.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/mesh.hpp"
#include "engine/core/parallel.hpp"

namespace mm {

// Eq. (1): K_p = (2 pi - sum alpha_i) / (chi + sum A_i / 3) over the faces (p, n_k, n_k+1) of the
// counter-clockwise ring of p; chi is the mean face area of the mesh.
inline double flatten_curvature(const std::vector<Vec3>& V, const VertexRings& R, double chi, int32_t p) {
  const Vec3 x = V[p];
  const int32_t lo = R.offset[p], hi = R.offset[p + 1];
  double angles = 0.0, area = 0.0;
  for (int32_t k = lo; k < hi; ++k) {
    const Vec3 e1 = V[R.nbr[k]] - x;
    const Vec3 e2 = V[R.nbr[k + 1 < hi ? k + 1 : lo]] - x;
    const double s = e1.cross(e2).norm();  // twice the face area
    angles += std::atan2(s, e1.dot(e2));
    area += 0.5 * s;
  }
  return (2.0 * std::numbers::pi - angles) / (chi + area / 3.0);
}

// Parameters of a round of moves.
struct FlattenStep {
  double chi = 0.0;        // mean face area (eq. 1)
  double dist = 0.0;       // a vertex moves only if that displaces it by more than dist
  bool spherical = false;  // inflation: the target is the barycentre pushed onto the unit sphere
};

// Target of a move of p: the barycentre of its one-ring neighbours (summed in ring order), or its
// radial projection onto the unit sphere in the spherical step.
inline Vec3 flatten_target(const std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                           int32_t p) {
  Vec3 s = Vec3::Zero();
  for (int32_t k = R.offset[p]; k < R.offset[p + 1]; ++k) s += V[R.nbr[k]];
  s /= static_cast<double>(R.degree(p));
  return step.spherical ? Vec3(s.normalized()) : s;
}

// Scratch buffers of the move loop, reused across calls (no allocation inside the loop once sized).
struct FlattenWork {
  std::vector<double> K;          // current curvature per vertex
  std::vector<uint32_t> version;  // serial: heap entry stamps
  struct Entry {
    double key;
    int32_t v;
    uint32_t version;
  };
  std::vector<Entry> heap;        // serial: lazy max-heap on (|K|, -v)
  std::vector<uint64_t> prio;     // parallel: batch priority (quantized |K|, hashed index)
  std::vector<uint8_t> active;    // parallel: vertex may still move (its K changed since its last test)
  std::vector<int32_t> best;      // parallel: highest-priority active vertex of each closed one-ring
  std::vector<uint8_t> selected;  // parallel: vertex chosen in the current batch
  std::vector<int32_t> dirty;     // parallel: vertices whose K must be recomputed after a batch
};

struct FlattenMoves {
  int64_t moves = 0;     // vertices displaced
  bool stalled = false;  // no vertex left that would move by more than dist
};

// Grain sizes of the parallel loops (vertices, faces, dirty-list entries): small enough that the coarse
// meshes the sphere stage flattens (SphereOptions::max_coarse, 1000 vertices, 1996 faces) split into
// several tasks per loop. They change only the schedule, never a result.
constexpr size_t kFlattenVertexGrain = 128, kFlattenFaceGrain = 256, kFlattenDirtyGrain = 64;

// Each operation below has a serial reference (_serial) and a TBB path (_parallel); the unsuffixed
// function dispatches on exec.serial and runs the parallel twin under exec's thread count.
// Mean face area of (V, F), summed in face order.
double flatten_mean_face_area_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F);
double flatten_mean_face_area_parallel(const std::vector<Vec3>& V, const std::vector<Tri>& F);

// Area-weighted centroid of the surface (face centroids weighted by area, summed in face order).
Vec3 flatten_centroid_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F);
Vec3 flatten_centroid_parallel(const std::vector<Vec3>& V, const std::vector<Tri>& F);

// Starts a round: K of every vertex for this chi; the serial heap / the parallel active flags rebuilt.
void flatten_refresh_serial(const std::vector<Vec3>& V, const VertexRings& R, double chi, FlattenWork& w);
void flatten_refresh_parallel(const std::vector<Vec3>& V, const VertexRings& R, double chi,
                              FlattenWork& w);

// Moves vertices (largest |K| first) to their target (flatten_target) when that moves them by more
// than step.dist, until at least max_moves moves were made (the parallel path may overshoot by one batch) or
// no candidate is left. Requires a refresh of the same path with the same chi first.
FlattenMoves flatten_moves_serial(std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                                  int64_t max_moves, FlattenWork& w);
FlattenMoves flatten_moves_parallel(std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                                    int64_t max_moves, FlattenWork& w);

// Star-shape test about the origin: the number of faces (a, b, c) of T with orient3d(a, b, c, 0) <= 0
// (exact predicate; 0 means every face is front-facing seen from the origin), and the first such face.
struct FlattenStar {
  int64_t back = 0;
  int32_t first = -1;
};
FlattenStar flatten_star_test_serial(const std::vector<Vec3>& T, const std::vector<Tri>& F);
FlattenStar flatten_star_test_parallel(const std::vector<Vec3>& T, const std::vector<Tri>& F);

inline double flatten_mean_face_area(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                                     const Exec& exec) {
  if (exec.serial) return flatten_mean_face_area_serial(V, F);
  return with_threads(exec, [&] { return flatten_mean_face_area_parallel(V, F); });
}
inline Vec3 flatten_centroid(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  if (exec.serial) return flatten_centroid_serial(V, F);
  return with_threads(exec, [&] { return flatten_centroid_parallel(V, F); });
}
inline void flatten_refresh(const std::vector<Vec3>& V, const VertexRings& R, double chi, FlattenWork& w,
                            const Exec& exec) {
  if (exec.serial) return flatten_refresh_serial(V, R, chi, w);
  with_threads(exec, [&] { flatten_refresh_parallel(V, R, chi, w); });
}
inline FlattenMoves flatten_moves(std::vector<Vec3>& V, const VertexRings& R, const FlattenStep& step,
                                  int64_t max_moves, FlattenWork& w, const Exec& exec) {
  if (exec.serial) return flatten_moves_serial(V, R, step, max_moves, w);
  return with_threads(exec, [&] { return flatten_moves_parallel(V, R, step, max_moves, w); });
}
inline FlattenStar flatten_star_test(const std::vector<Vec3>& T, const std::vector<Tri>& F,
                                     const Exec& exec) {
  if (exec.serial) return flatten_star_test_serial(T, F);
  return with_threads(exec, [&] { return flatten_star_test_parallel(T, F); });
}

}  // namespace mm
