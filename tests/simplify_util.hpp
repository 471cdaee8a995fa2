// Test and benchmark helpers of the simplify module: a generated bumpy, anisotropic genus-0 blob, and a
// topology checker independent of the simplifier (edge use counts and Euler characteristic).
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "engine/core/mesh.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"

namespace mm::test {

// Icosahedron, `levels` midpoint subdivisions (20 * 4^levels faces), pushed onto a bumpy ellipsoid with a
// little deterministic radial noise. Asymmetric, so its PCA frame is unique.
inline TriMesh make_blob(int levels, uint64_t seed = 1) {
  TriMesh m = make_icosahedron();
  for (int i = 0; i < levels; ++i) m = subdivide_midpoint(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Vec3& p : m.V) {
    const Vec3 d = p.normalized();
    const double r = 1 + 0.25 * std::sin(3 * d[0] + 1) * std::sin(2 * d[1]) + 0.12 * std::cos(5 * d[2]) +
                     0.004 * u(rng);
    p = Vec3(1.7 * r * d[0], 1.1 * r * d[1] + 0.2 * d[0] * d[0], 0.8 * r * d[2]);
  }
  return m;
}

struct Topology {
  bool closed_manifold = false;  // every undirected edge in exactly two faces, in opposite directions,
                                 // and every vertex's faces form a single fan
  int64_t euler = 0;             // referenced vertices - edges + faces
  int64_t vertices = 0;
  double min_quality = 1;        // min over faces of 4 sqrt(3) area / sum of squared edge lengths
};

inline Topology topology(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  Topology r;
  std::map<std::pair<int32_t, int32_t>, int> directed;
  std::vector<uint8_t> used(V.size(), 0);
  bool ok = true;
  for (const Tri& f : F) {
    for (int i = 0; i < 3; ++i) {
      used[f[i]] = 1;
      ok &= ++directed[{f[i], f[(i + 1) % 3]}] == 1;
    }
    const Vec3 &a = V[f[0]], &b = V[f[1]], &c = V[f[2]];
    const double q = 2 * std::sqrt(3.0) * (b - a).cross(c - a).norm() /
                     ((b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm());
    r.min_quality = std::min(r.min_quality, q);
  }
  for (const auto& [e, n] : directed) ok &= directed.count({e.second, e.first}) == 1;
  for (uint8_t u : used) r.vertices += u;
  std::vector<std::vector<std::pair<int32_t, int32_t>>> fans(V.size());  // (a, b) of faces (v, a, b)
  for (const Tri& f : F)
    for (int i = 0; i < 3; ++i) fans[f[i]].push_back({f[(i + 1) % 3], f[(i + 2) % 3]});
  for (const auto& fan : fans) {
    if (fan.empty()) continue;
    size_t steps = 0;
    int32_t a = fan[0].first;
    do {
      auto it = std::find_if(fan.begin(), fan.end(), [&](const auto& e) { return e.first == a; });
      if (it == fan.end()) break;
      a = it->second;
      ++steps;
    } while (a != fan[0].first && steps <= fan.size());
    ok &= steps == fan.size() && a == fan[0].first;
  }
  r.closed_manifold = ok;
  r.euler = r.vertices - static_cast<int64_t>(directed.size() / 2) + static_cast<int64_t>(F.size());
  return r;
}

// Faces as a sorted list of triangles rotated to start at their smallest index.
inline std::vector<Tri> canonical(std::vector<Tri> F) {
  for (Tri& t : F) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  std::sort(F.begin(), F.end());
  return F;
}

inline std::string shared_model(const std::string& name) { return std::string(MM_SHARED_MODELS) + "/" + name; }

}  // namespace mm::test
