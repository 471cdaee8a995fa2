// Exact closest point on a triangle mesh (Ericson, "Real-Time Collision Detection" 5.1.5, in double),
// accelerated by an Embree 3 BVH over user-geometry triangles queried with rtcPointQuery.
// Invariant: distance(p) equals the minimum over all triangles of the double-precision point-triangle
// distance, bitwise the same as brute force: the BVH boxes are the double triangle bounds rounded
// outward to float, and the query radius is padded for the float rounding of p and Embree's float tests,
// so no triangle that could be closer is ever culled.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// Squared distance from p to triangle (a, b, c); *closest receives the closest point when not null.
double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                Vec3* closest = nullptr);

struct ClosestHit {
  double distance2 = 0.0;
  int32_t face = -1;
  Vec3 point = Vec3::Zero();
};

// A BVH over (V, F) for closest-point queries. The mesh must outlive it. Queries are thread-safe.
class ClosestPointBvh {
 public:
  // fast_build: Embree's low-quality (Morton) build instead of the SAH one, for fewer queries than faces
  // (the tree only prunes: results are the same).
  ClosestPointBvh(const std::vector<Vec3>& V, const std::vector<Tri>& F, bool fast_build = false);
  ~ClosestPointBvh();
  ClosestPointBvh(const ClosestPointBvh&) = delete;
  ClosestPointBvh& operator=(const ClosestPointBvh&) = delete;

  // Closest point of the mesh to p; face -1 for a mesh without faces. `bound`: a distance expected not
  // to be exceeded (e.g. to a point known to lie on the mesh); it only prunes the search, and the result
  // is the same whatever it is (a bound below the true distance costs a second, unbounded search).
  ClosestHit closest(const Vec3& p, double bound = std::numeric_limits<double>::infinity()) const;
  const std::vector<Vec3>& V() const { return *V_; }
  const std::vector<Tri>& F() const { return *F_; }

 private:
  const std::vector<Vec3>* V_;
  const std::vector<Tri>* F_;
  void* device_ = nullptr;
  void* scene_ = nullptr;
};

}  // namespace mm
