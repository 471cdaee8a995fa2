// As-rigid-as-possible shape interpolation of the morph mesh, after Alexa, Cohen-Or & Levin 2000,
// "As-rigid-as-possible shape interpolation", in the Poisson form of Xu, Zhang, Wang & Shi 2005, "Poisson
// shape interpolation". It replaces the paper's eq. (7) (its future work (a): in-between shapes that
// shrink and pass through themselves).
//
// Set-up, once:
// 1. Gradients. Per face, the 3x3 map J from its t = 0 triangle to its t = 1 triangle: the two edges and
//    the normal scaled to n / sqrt|n| (so J stretches the normal by the square root of the area ratio).
// 2. Rotations. Each face's R is the rotation of the polar decomposition (Newton's iteration, Higham
//    1986) of the weighted mean of the gradients J around it: the face's own w_f J, spread `rings` times
//    from faces to their vertices and back. The rest of J, S = R^T J, is interpolated linearly, so
//    t = 1 still gives J. Why not each face's own polar rotation, J = R S with S symmetric: between two
//    different shapes most faces are sheared, not turned, and a triangle sheared into a differently
//    shaped one has a polar rotation tens of degrees off its neighbours' in its own plane. Turning each
//    face its own way makes targets that no surface fits, and the fit folds there (on homer -> armadillo
//    the faces turned by 80 degrees or more against the whole shape's rotation are 78% of the folded ones
//    and 33% of all). The mean over a few rings keeps what the region does and leaves the shear to the
//    linear part. Where the mean has no positive determinant the face's own polar rotation is taken.
// 3. Rotation branches. R = exp(theta a) is taken as (theta + 2 pi k) a, k chosen so that each face's
//    rotation vector is the nearest to that of the face it is reached from, on a breadth-first walk over
//    edge-adjacent faces from the face of largest weight that enters capped faces (below) last. No face
//    turns by 2 pi against its neighbours, so a bar twisted by 180 degrees turns one way along its length.
// 4. The Poisson matrix. L = sum_f w_f grad(phi_i) . grad(phi_j) over the t = 0 mesh (the cotangent
//    Laplacian with face weights w_f), plus eps times the graph Laplacian, vertex 0 pinned; factored once
//    (engine/morph/sparse_cholesky.hpp).
// A frame at time t: T_f(t) = exp(t theta a) ((1 - t) I + t S) per face, S = R^T J; the positions are the
// least-squares fit of their gradients to T_f(t), weighted by w_f: L X = sum_f w_f T_f(t) grad(phi_i),
// plus the eps edge term aimed at the straight-line edges (1 - t) e(0) + t e(1). Both terms vanish at
// t = 0 and t = 1 on the two ends, which the solve therefore reproduces up to rounding. The fit fixes the
// shape up to a translation: X is moved so that its centroid (vertex weights: the vertex areas at t = 0
// plus at t = 1) goes along the straight line between the ends' centroids, which is where eq. (7) puts it.
//
// Frames from nodes. X(t) is linear in the right-hand side, each of whose terms is a face's (linear in t)
// times (sin, cos of t theta_f): an entire function of t. So the set-up solves X exactly at the N + 1
// Chebyshev-Lobatto points t_j = (1 - cos(j pi / N)) / 2 (X = P0 and P1 at the two ends, the N - 1 others
// in batches over the threads), and a frame is their barycentric interpolant (Berrut & Trefethen 2004,
// "Barycentric Lagrange interpolation"): 3 n (N + 1) multiply-adds instead of a pass over the factor.
// N (at least 2) is the least with 2 (w / 2)^N (w + N + 1) / (N + 1)! <= 1e-12, w = theta_max / 2,
// theta_max the largest |angle| of a face that has weight. That bounds the interpolation error of
// (a + b s) exp(i w s) on [-1, 1] relative to |a| + |b|: its (N+1)th derivative is at most
// (|a| + |b|) w^N (w + N + 1), and the Lobatto node polynomial at most 2^(1-N). theta_max = pi gives
// N = 14, 2 pi N = 19. Where N would exceed RigidOptions::max_nodes (32: theta_max above about 20.9
// radians, 3.3 turns) each frame is solved by itself instead.
//
// Slivers. w_f is the face's t = 0 area, scaled down by sqrt(c / max|cot|) when its largest |cotangent|
// at t = 0 or at t = 1 exceeds c = 100 (an angle below about 1/c radians, or a cap near 180 degrees): a
// face then gives an edge at most sqrt(c max|cot|) / 2, and a face of zero area at either end weighs
// nothing (its own gradient is meaningless). The eps = 1e-6 edge term keeps L positive definite even where
// all faces around a vertex weigh nothing. Why the square root: a sliver that weighs next to nothing is
// free to turn over in the middle frames, where its neighbours alone place its corners. On the eight
// pairs of bench_morph_interpolations and the built-in pair, summed intersecting pairs of the middle
// frames (the built-in pair's at t = 1/4, 1/2, 3/4): (c / max|cot|)^2, the rule before, 10,503 and 2,959;
// (c / max|cot|)^(1/2) 9,353 and 2,915, fewer on each of the nine pairs; (c / max|cot|)^1 9,756 and
// 2,934; with c = 3000 and the square, 8,793 but 4,233.
#pragma once
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/morph/sparse_cholesky.hpp"

namespace mm {

struct RigidOptions {
  double max_cot = 100.0;  // c: faces whose largest |cot| exceeds c are weighted down (see above)
  double eps = 1e-6;       // weight of the straight-line edge term (a well-shaped face gives ~0.3 per edge)
  int rings = 4;           // a face's rotation is that of the mean gradient over this many rings (see above)
  int max_nodes = 32;      // the frames interpolate at most this many + 1 nodes; 0: each frame is solved
};

struct RigidReport {
  int64_t faces = 0;
  int64_t capped_faces = 0;    // weight scaled down: a sliver or cap at t = 0 or t = 1
  int64_t weightless_faces = 0;  // zero area at either end
  int64_t unwound_faces = 0;   // faces whose rotation was taken beyond the principal branch (k != 0)
  double max_angle = 0.0;      // largest rotation angle of a face, radians, after unwinding
  int64_t factor_nonzeros = 0;
  int32_t nodes = 0;           // N: the frames interpolate N + 1 Chebyshev nodes (0: each frame solved)
  double setup_seconds = 0.0, factor_seconds = 0.0, node_seconds = 0.0;  // set-up includes the other two

  nlohmann::json to_json() const;
};

class RigidPath {
 public:
  // P0, P1: the mesh's positions at t = 0 and t = 1 (faces F). `exec` runs the per-face set-up.
  RigidPath(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F, const Exec& exec,
            const RigidOptions& opt = {});

  // out[k] = the positions at time t[k] (P0 and P1 bitwise at t = 0 and t = 1), interpolated from the
  // nodes (or solved, with one pass over the factor for all of them, where there are none); each frame's
  // bits do not depend on the others asked with it, nor on the threads. const: frames may be computed
  // concurrently.
  void frames(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const;
  // The least-squares solve at t itself (no nodes, no exact-end shortcut).
  void solve(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const;

  // N for the largest face angle theta_max (above), 0 beyond max_nodes.
  static int32_t node_count(double theta_max, int32_t max_nodes);

  const RigidReport& report() const { return report_; }

  // The lower triangle of the Poisson matrix the set-up factors (for benchmarks of the factorization).
  static Eigen::SparseMatrix<double> poisson_matrix(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1,
                                                    const std::vector<Tri>& F, const RigidOptions& opt = {});

  struct Face {
    double angle;       // rotation angle (any real: unwound), about `axis`
    Vec3 axis;          // unit axis
    double w[3];        // halfedge weights (halfedge i runs from corner i to corner i + 1)
    bool weightless;    // zero area at an end: only the eps edges, aimed at the straight line
  };

 private:
  std::vector<Vec3> P0_, P1_;
  std::vector<Tri> F_;
  std::vector<Face> face_;
  std::vector<double> mass_;         // centroid weights
  Vec3 c0_, c1_;                     // weighted centroids of P0 and P1
  double mass_sum_ = 0.0;
  std::unique_ptr<SparseCholesky> chol_;  // vertices 1..n-1 (vertex 0 pinned)
  std::vector<int32_t> pos_;         // the row of vertex v's unknown in the solve (-1: vertex 0)
  std::vector<double> node_t_;       // t_0 = 0 < ... < t_N = 1
  std::vector<std::vector<Vec3>> node_X_;  // the positions at the nodes
  // Adds the K frames' right-hand sides to Y: (n - 1) rows of 3 K, x of the K frames, then y, then z.
  void right_hand_sides(const double* t, int32_t K, double* Y) const;
  void positions(const double* Y, const double* t, int32_t K, std::vector<Vec3>* out) const;
  void interpolate(const std::vector<double>& t, const std::vector<std::vector<Vec3>*>& X) const;
  RigidReport report_;
};

}  // namespace mm
