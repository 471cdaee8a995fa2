// Inputs for the metamesh tests and benchmarks (Paper 3.5): star-shaped closed meshes whose radial
// projection is a valid spherical embedding, with different connectivity on each side (icospheres and
// octahedral spheres of different levels, rotated and jittered), and 3D shapes built over them (ellipsoids,
// bumpy blobs) by scaling each sphere point radially.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/core/halfedges.hpp"
#include "engine/core/mesh.hpp"
#include "engine/gen/subdivide.hpp"
#include "kernels/predicates.hpp"

namespace mm::fixtures {

// Platonic solid subdivided `levels` times, projected to the unit sphere. base: 0 icosahedron, 1 octahedron.
inline TriMesh sphere_mesh(int base, int levels) {
  TriMesh m;
  if (base == 0) {
    const double p = (1.0 + std::sqrt(5.0)) / 2.0;
    m.V = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
           {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
    m.F = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
           {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
           {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  } else {
    m.V = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    m.F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  }
  for (int l = 0; l < levels; ++l) m = subdivide_midpoint(m);
  for (Vec3& v : m.V) v = snap_to_sphere(v);
  return m;
}

// Rotates every point by a random rotation (seeded).
inline void rotate(std::vector<Vec3>& S, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  for (Vec3& v : S) v = snap_to_sphere(q * v);
}

// Moves every vertex tangentially by up to `amount` times its shortest incident edge, then re-projects.
// Small amounts (<= 0.25) keep every face positive on these well-shaped meshes.
inline void jitter(std::vector<Vec3>& S, const std::vector<Tri>& F, double amount, uint64_t seed) {
  std::vector<double> shortest(S.size(), 1e300);
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i) {
      const double l = (S[t[i]] - S[t[(i + 1) % 3]]).norm();
      shortest[t[i]] = std::min(shortest[t[i]], l);
      shortest[t[(i + 1) % 3]] = std::min(shortest[t[(i + 1) % 3]], l);
    }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t v = 0; v < S.size(); ++v) {
    Vec3 d(u(rng), u(rng), u(rng));
    d -= d.dot(S[v]) * S[v];
    if (d.norm() > 1.0) d.normalize();
    S[v] = snap_to_sphere(S[v] + amount * shortest[v] * d);
  }
}

// 3D positions over sphere points: shape 0 the sphere, 1 an ellipsoid (2, 1, 0.6), 2 a bumpy blob.
inline std::vector<Vec3> star_shape(const std::vector<Vec3>& S, int shape) {
  std::vector<Vec3> V(S.size());
  for (size_t v = 0; v < S.size(); ++v) {
    const Vec3& s = S[v];
    if (shape == 1)
      V[v] = Vec3(2.0 * s[0], 1.0 * s[1], 0.6 * s[2]);
    else if (shape == 2)
      V[v] = (1.0 + 0.3 * std::sin(4 * s[0]) * std::cos(3 * s[1]) + 0.2 * std::sin(5 * s[2])) * s;
    else
      V[v] = s;
  }
  return V;
}

// Uniform random directions on the unit sphere.
inline std::vector<Vec3> random_directions(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> Q(n);
  for (Vec3& q : Q) {
    do q = Vec3(g(rng), g(rng), g(rng));
    while (q.norm() < 1e-3);
    q = snap_to_sphere(q);
  }
  return Q;
}

// A test input: 3D mesh plus its spherical embedding.
struct Input {
  TriMesh mesh;
  std::vector<Vec3> S;
};

// Sphere mesh (base, levels), rotated and jittered with `seed`, over the 3D shape `shape`.
inline Input make_input(int base, int levels, int shape, uint64_t seed, double jitter_amount = 0.2) {
  Input in;
  const TriMesh m = sphere_mesh(base, levels);
  in.S = m.V;
  rotate(in.S, seed);
  jitter(in.S, m.F, jitter_amount, seed + 1);
  in.mesh.F = m.F;
  in.mesh.V = star_shape(in.S, shape);
  return in;
}

}  // namespace mm::fixtures
