// Hausdorff distance between triangle meshes, measured the CGAL way (approximate_Hausdorff_distance):
// N area-uniform random points on the sampled mesh plus all its vertices, each at its exact (double)
// distance to the other mesh's surface (ClosestPointBvh). Used for simplification quality (Paper 3.2)
// and metamesh accuracy (Paper 3.5).
// Invariant: results depend only on the meshes and the options, never on the thread count: sample i is
// drawn from a counter-based generator keyed by (seed, i), every distance is computed the same way on
// every path, and the sums run serially in sample order (serial and parallel results are bitwise equal).
#pragma once
#include <cstdint>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct HausdorffOptions {
  int64_t samples = 100000;  // area-uniform samples on each sampled side, in addition to its vertices
  uint64_t seed = 1;
  // A's (B's) vertices lie on the other mesh's surface by construction (a metamesh's vertices, paper
  // eq. (6)): they are not measured (their distance is 0), and each area sample's query starts from the
  // bound its face's corners give (the same result, faster).
  bool a_on_b = false, b_on_a = false;
};

struct OneSidedDistance {
  double max = 0.0;   // max over the points of A of the distance to B
  double mean = 0.0;  // mean over the same points
  int64_t points = 0;
  Vec3 worst = Vec3::Zero();  // the point of A attaining max
};

struct HausdorffDistance {
  OneSidedDistance a_to_b, b_to_a;
  double max = 0.0;   // max of both sides
  double mean = 0.0;  // mean over the points of both sides together
};

// Points on A (samples, and the vertices unless opt.a_on_b), distances to the surface of B. Throws mm::Error when B has no faces
// or a face index of A or B is out of range.
OneSidedDistance hausdorff_one_sided(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt,
                                     const Exec& exec);

HausdorffDistance hausdorff(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt,
                            const Exec& exec);

// Two-sided Hausdorff distance divided by the bounding-box diagonal of A.
double hausdorff_relative(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt,
                          const Exec& exec);

}  // namespace mm
