// Where a mesh intersects itself, for the intersection check of the simplifications
// (TwoEndedOptions::check_near, engine/metamesh/simplify_two_ended.hpp): the boxes of the faces of its
// intersecting pairs (engine/check/surface_defects.hpp), and whether another face's box meets one of
// them, decided exactly in doubles (a grid of the boxes finds the candidates). The check grows the boxes
// by 1e-6 of the diagonal in its own coordinates, so a face that meets the zone here was made by a
// checked collapse (or is the input's own).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/mesh.hpp"
#include "engine/metamesh/face_grid.hpp"

namespace mm {

class IntersectionZone {
 public:
  IntersectionZone() = default;
  // V, F: the mesh; pairs: its intersecting face pairs (count_self_intersections).
  IntersectionZone(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                   const std::vector<std::pair<int32_t, int32_t>>& pairs);

  bool empty() const { return boxes_.empty(); }
  const std::vector<std::pair<Vec3, Vec3>>& boxes() const { return boxes_; }

  // Face t of positions V meets the zone.
  bool meets(const std::vector<Vec3>& V, const Tri& t) const;
  // Both faces of every pair meet the zone: the mesh (V, F) intersects itself only there.
  bool holds(const std::vector<Vec3>& V, const std::vector<Tri>& F,
             const std::vector<std::pair<int32_t, int32_t>>& pairs) const;

 private:
  std::vector<std::pair<Vec3, Vec3>> boxes_;
  FaceGrid grid_;
};

}  // namespace mm
