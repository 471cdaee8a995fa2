#include "engine/core/spatial_order.hpp"

#include <array>
#include <cmath>

namespace mm {

std::vector<int32_t> spatial_order(const std::vector<Vec3>& V, const std::vector<uint8_t>& used) {
  Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
  std::vector<int32_t> order;
  for (int32_t v = 0; v < static_cast<int32_t>(V.size()); ++v)
    if (used[v]) {
      lo = lo.cwiseMin(V[v]), hi = hi.cwiseMax(V[v]);
      order.push_back(v);
    }
  const double scale = 1023.0 / std::max((hi - lo).maxCoeff(), 1e-300);
  std::vector<uint32_t> code(V.size(), 0);
  for (int32_t v : order) {
    uint32_t c = 0;
    for (int d = 0; d < 3; ++d) {
      uint32_t x = static_cast<uint32_t>((V[v][d] - lo[d]) * scale);  // spread 10 bits to every third
      x = (x | (x << 16)) & 0x030000FF, x = (x | (x << 8)) & 0x0300F00F;
      x = (x | (x << 4)) & 0x030C30C3, x = (x | (x << 2)) & 0x09249249;
      c |= x << d;
    }
    code[v] = c;
  }
  std::vector<int32_t> tmp(order.size());
  for (int shift = 0; shift < 30; shift += 10) {
    std::array<int32_t, 1025> count{};
    for (int32_t v : order) ++count[((code[v] >> shift) & 1023) + 1];
    for (int i = 0; i < 1024; ++i) count[i + 1] += count[i];
    for (int32_t v : order) tmp[count[(code[v] >> shift) & 1023]++] = v;
    order.swap(tmp);
  }
  return order;
}

}  // namespace mm
