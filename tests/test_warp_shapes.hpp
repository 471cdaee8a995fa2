// Test inputs for the warp: spherical embeddings by radial projection of icospheres (different levels,
// so different connectivity), rotated, stretched into ellipsoids or jittered.
#pragma once
#include <cmath>
#include <random>

#include "engine/core/sphere_embedding.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "kernels/predicates.hpp"

namespace mm::warp_test {

inline TriMesh icosphere(int level) {
  TriMesh m = make_icosahedron();
  for (int i = 0; i < level; ++i) m = subdivide_midpoint(m);
  for (Vec3& p : m.V) p = snap_to_sphere(p);
  return m;
}

inline Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

// Sphere embedding of the icosphere stretched by `scale` and rotated by R (radial projection of a convex
// mesh: always valid).
inline std::vector<Vec3> embed(const TriMesh& m, const Vec3& scale, const Eigen::Matrix3d& R) {
  std::vector<Vec3> S(m.V.size());
  for (size_t i = 0; i < S.size(); ++i) S[i] = snap_to_sphere(R * m.V[i].cwiseProduct(scale));
  return S;
}

// Moves each vertex by up to `amount` (times the nominal edge length h) in a random direction.
inline void jitter(std::vector<Vec3>& S, double amount, double h, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Vec3& p : S) p = snap_to_sphere(p + amount * h * Vec3(u(rng), u(rng), u(rng)));
}

// The vertex whose sphere point is nearest to direction dir.
inline int32_t nearest(const std::vector<Vec3>& S, const Vec3& dir) {
  int32_t best = 0;
  for (int32_t i = 1; i < static_cast<int32_t>(S.size()); ++i)
    if ((S[i] - dir).squaredNorm() < (S[best] - dir).squaredNorm()) best = i;
  return best;
}

}  // namespace mm::warp_test
