// The mesh model shared by every stage: flat arrays of positions and triangles (meshoptimizer style).
// Faces are counter-clockwise seen from outside; vertex and face indices are int32.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace mm {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int32_t, 3>;

struct TriMesh {
  std::vector<Vec3> V;
  std::vector<Tri> F;

  int32_t num_vertices() const { return static_cast<int32_t>(V.size()); }
  int32_t num_faces() const { return static_cast<int32_t>(F.size()); }
};

// Axis-aligned bounding box diagonal length (0 for an empty mesh).
double bbox_diagonal(const std::vector<Vec3>& V);

}  // namespace mm
