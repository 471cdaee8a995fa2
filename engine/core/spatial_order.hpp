// A memory order for mesh loops bound by latency: vertices along a Morton (z-order) curve of their
// positions, so that mesh neighbours are mostly memory neighbours.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// The vertices v with used[v] != 0, in Morton order of V[v] (10 bits per axis over the bounding box;
// LSD radix sort, stable, so ties keep index order).
std::vector<int32_t> spatial_order(const std::vector<Vec3>& V, const std::vector<uint8_t>& used);

}  // namespace mm
