#include "engine/core/mesh.hpp"

namespace mm {

double bbox_diagonal(const std::vector<Vec3>& V) {
  if (V.empty()) return 0.0;
  Vec3 lo = V[0], hi = V[0];
  for (const Vec3& p : V) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace mm
