#include "engine/morph/interpolate.hpp"

namespace mm {

void interpolate(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, double t, std::vector<Vec3>& out) {
  out.resize(P0.size());
  if (t == 0.0) {
    out = P0;
  } else if (t == 1.0) {
    out = P1;
  } else {
    for (size_t i = 0; i < P0.size(); ++i) out[i] = P0[i] + t * (P1[i] - P0[i]);
  }
}

}  // namespace mm
