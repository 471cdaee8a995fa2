// Where a mesh intersects itself; see intersection_zone.hpp.
#include "engine/metamesh/intersection_zone.hpp"

#include <algorithm>

namespace mm {
namespace {

std::pair<Vec3, Vec3> box_of(const std::vector<Vec3>& V, const Tri& t) {
  return {V[t[0]].cwiseMin(V[t[1]]).cwiseMin(V[t[2]]), V[t[0]].cwiseMax(V[t[1]]).cwiseMax(V[t[2]])};
}

}  // namespace

IntersectionZone::IntersectionZone(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                                   const std::vector<std::pair<int32_t, int32_t>>& pairs) {
  std::vector<uint8_t> listed(F.size(), 0);
  for (const auto& [a, b] : pairs)
    for (int32_t f : {a, b})
      if (!listed[f]) listed[f] = 1, boxes_.push_back(box_of(V, F[f]));
  if (boxes_.empty()) return;
  double extent = 0.0;
  for (const auto& [lo, hi] : boxes_) extent += (hi - lo).maxCoeff();
  grid_.build(4.0 * std::max(extent / static_cast<double>(boxes_.size()), 1e-300),
              static_cast<int32_t>(boxes_.size()), std::vector<uint8_t>(boxes_.size(), 0),
              [&](int32_t i, Vec3& lo, Vec3& hi) { lo = boxes_[i].first, hi = boxes_[i].second; });
}

bool IntersectionZone::meets(const std::vector<Vec3>& V, const Tri& t) const {
  const auto [lo, hi] = box_of(V, t);
  bool near = false;
  grid_.query(lo, hi, [&](int32_t i) {
    near = near || ((lo.array() <= boxes_[i].second.array()).all() && (boxes_[i].first.array() <= hi.array()).all());
  });
  return near;
}

bool IntersectionZone::holds(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                             const std::vector<std::pair<int32_t, int32_t>>& pairs) const {
  for (const auto& [a, b] : pairs)
    if (!meets(V, F[a]) || !meets(V, F[b])) return false;
  return true;
}

}  // namespace mm
