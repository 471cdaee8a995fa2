// Distortion of a spherical parameterization (reported by the sphere stage, paper 3.3).
// Area: per face |log((spherical area / 4 pi) / (3D area / total 3D area))|, mean, 95th percentile
// and max over faces. Angle: mean over all face corners of |spherical angle - 3D angle| in radians
// (spherical angles between the great-circle arcs at the corner).
#pragma once
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct SphereDistortion {
  double area_log_mean = 0.0, area_log_p95 = 0.0, area_log_max = 0.0;
  double angle_mean = 0.0;
};

// V: 3D positions, S: unit vectors, F: faces over both. Deterministic for any Exec.
SphereDistortion sphere_distortion(const std::vector<Vec3>& V, const std::vector<Vec3>& S,
                                   const std::vector<Tri>& F, const Exec& exec);

}  // namespace mm
