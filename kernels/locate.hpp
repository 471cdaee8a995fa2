// Paper 3.5: point location on a spherical mesh ("for each source parametric vertex, we establish the
// supermesh triangle in which it can be projected by employing a ray-triangle intersection test").
//
// A ray from the origin through each query hits the chord triangle (Embree, single precision) whose
// radial projection is the geodesic triangle holding the query; queries are taken in a Morton order and
// traced as packets of 8 (rtcIntersect8). The hit is then CONFIRMED in double with
// the exact predicate orient_sphere(q, a, b) >= 0 on the three edges; when it fails (Embree is not exact
// at shared edges and vertices, or missed), a bounded walk across the violated edges (halfedge twins)
// finds the containing face, and a scan of all faces backs the walk up.
// Invariant: the result is a function of the query alone — the containing face with the lowest index
// (a query on an edge or a vertex lies in several closed faces) — so serial and parallel results are
// bitwise equal, whatever Embree returned.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct Location {
  int32_t face = -1;
  // Barycentrics of the ray's intersection with the chord triangle's plane (double), clamped to >= 0,
  // exactly 0 for the corners of an edge or vertex the query lies on exactly, summing to 1.
  double b[3] = {0.0, 0.0, 0.0};
};

// Embree scene of the chord triangles of a valid spherical embedding, plus the halfedge twins for the
// walk. Copies S and F. Throws mm::Error when (S, F) is not a closed manifold mesh with a valid spherical
// embedding (validate_sphere_embedding).
class SphereLocator {
 public:
  SphereLocator(const std::vector<Vec3>& S, const std::vector<Tri>& F);
  ~SphereLocator();
  SphereLocator(const SphereLocator&) = delete;
  SphereLocator& operator=(const SphereLocator&) = delete;

  // The containing face of direction q (q != 0), by the tie rule above.
  Location locate_one(const Vec3& q) const;
  // out[order[j]] = locate_one(q[order[j]]) for j in [0, n), traced as Embree packets of 8 rays (fast
  // when consecutive queries are close, as in coherent_order).
  void locate_block(const Vec3* q, const uint32_t* order, size_t n, Location* out) const;

  const std::vector<Vec3>& sphere() const { return S_; }
  const std::vector<Tri>& faces() const { return F_; }
  const std::vector<int32_t>& twins() const { return twin_; }  // halfedge twins of faces()

 private:
  int32_t embree_face(const Vec3& q) const;  // face hit by the ray, -1 on a miss
  void embree_faces8(const Vec3* const* q, int n, int32_t* faces) const;  // n <= 8 rays at once
  Location confirm(const Vec3& q, int32_t hit) const;  // exact test, walk, tie rule, barycentrics
  bool edge_tests(const Vec3& q, int32_t f, int s[3], double d[3]) const;
  int32_t walk(const Vec3& q, int32_t f, int s[3], double d[3]) const;
  int32_t lowest_containing(int32_t f, const int s[3]) const;

  std::vector<Vec3> S_;
  std::vector<Tri> F_;
  std::vector<int32_t> twin_;  // halfedge 3f+i runs F[f][i] -> F[f][(i+1)%3]
  void* device_ = nullptr;     // RTCDevice
  void* scene_ = nullptr;      // RTCScene
};

// out[i] = loc.locate_one(queries[i]). Serial reference loop or tbb::parallel_for (exec);
// bitwise equal results. Queries must be non-zero and finite (checked up front; throws mm::Error).
void locate(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out,
            const Exec& exec);

// The serial reference loop (what locate() runs when exec.serial).
void locate_serial(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out);

// A processing order of the queries that visits nearby directions together (radix sort by a 30-bit
// Morton code of the cube-map point q / max|q_k|), so the Embree BVH and the mesh arrays stay in cache;
// both paths of locate() run in this order. It changes only the speed, never a result. The sort is
// stable, so the order is unique: exec.serial runs it in one loop, the parallel path in fixed chunks
// (kernels/locate_order.cpp), with the same result.
void coherent_order(const std::vector<Vec3>& queries, std::vector<uint32_t>& order, const Exec& exec);

}  // namespace mm
