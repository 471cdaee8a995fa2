// Paper 3.6, eq. (7): linear interpolation p_i(t) = p_i^S + t (p_i^T - p_i^S) of every metamesh vertex.
#pragma once
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// out[i] = P0[i] + t (P1[i] - P0[i]); out is resized to |P0|. At t = 0 and t = 1 returns P0 and P1 bitwise.
void interpolate(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, double t, std::vector<Vec3>& out);

}  // namespace mm
