// Paper 3.4, eq. (2) and (5): evaluation of the RBF displacement field
//   s(p) = sum_i alpha_i phi(|p - c_i| / r) + a0 + A p
// with the compactly supported CTPS C2a basis phi (zero for |p - c_i| >= r), and the warp step
// out[j] = snap_to_sphere(in[j] + s(in[j])) over every vertex (the hot loop).
//
// Invariant: every path computes each vertex with the same arithmetic in the same order (centers in
// increasing index; a center outside the support adds nothing, so culling cannot change a bit), hence the
// serial reference and the TBB path give bitwise equal results. Culling: a uniform grid over the box
// [-1, 1]^3 lists, per cell, the centers whose support reaches the cell; points outside the box use all
// centers. Warp inputs are unit vectors, so the box holds them all.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// CTPS C2a: phi(xi) = 1 - 30 xi^2 - 10 xi^3 + 45 xi^4 - 6 xi^5 - 60 xi^3 log(xi) for 0 <= xi < 1,
// phi(0) = 1, 0 for xi >= 1. C2 at xi = 1, decreasing on [0, 1]; near xi = 1 the terms cancel, leaving
// an absolute rounding error of about 1e-14.
inline double rbf_phi(double xi) {
  if (xi >= 1.0) return 0.0;
  if (xi <= 0.0) return 1.0;
  const double x2 = xi * xi, x3 = x2 * xi;
  return 1.0 + x2 * (-30.0 + xi * (-10.0 + xi * (45.0 - 6.0 * xi))) - 60.0 * x3 * std::log(xi);
}

struct RbfField {
  double radius = 1.0;        // support radius r (Euclidean, chord length on the unit sphere)
  std::vector<Vec3> centers;  // control points c_i
  std::vector<Vec3> alpha;    // coefficients alpha_i (one 3-vector per center)
  Vec3 a0 = Vec3::Zero();     // polynomial P(p) = a0 + A p
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  bool linear = false;        // A was fitted (the linear polynomial); false: the constant a0 only
  // Culling grid (rbf_build_cells): grid^3 cells over [-1, 1]^3, cell k lists
  // cell_centers[cell_offset[k] .. cell_offset[k+1]); the extra last cell lists every center.
  int32_t grid = 0;
  std::vector<int32_t> cell_offset, cell_centers;
};

// Builds the culling grid of f for its centers and radius (reusing f's buffers).
void rbf_build_cells(RbfField& f);

// s(p), the displacement at p (requires rbf_build_cells).
inline Vec3 rbf_eval(const RbfField& f, const Vec3& p) {
  Vec3 s = f.a0 + f.A * p;
  const double r2 = f.radius * f.radius, inv_r = 1.0 / f.radius;
  const int32_t g = f.grid;
  int32_t cell = g * g * g;
  if (std::abs(p[0]) <= 1.0 && std::abs(p[1]) <= 1.0 && std::abs(p[2]) <= 1.0) {
    const double scale = 0.5 * g;
    int32_t ix = static_cast<int32_t>((p[0] + 1.0) * scale), iy = static_cast<int32_t>((p[1] + 1.0) * scale),
            iz = static_cast<int32_t>((p[2] + 1.0) * scale);
    ix = ix < g ? ix : g - 1;
    iy = iy < g ? iy : g - 1;
    iz = iz < g ? iz : g - 1;
    cell = (iz * g + iy) * g + ix;
  }
  for (int32_t k = f.cell_offset[cell]; k < f.cell_offset[cell + 1]; ++k) {
    const int32_t i = f.cell_centers[k];
    const double d2 = (p - f.centers[i]).squaredNorm();
    if (d2 < r2) s += rbf_phi(std::sqrt(d2) * inv_r) * f.alpha[i];
  }
  return s;
}

// Serial reference over vertices [lo, hi): out[j] = snap_to_sphere(in[j] + s(in[j])); returns
// max_j |out[j] - in[j]|.
double rbf_displace_range(const RbfField& f, const Vec3* in, Vec3* out, size_t lo, size_t hi);

// The whole array, serial or TBB with exec's thread count (bitwise the same). out must not alias in;
// resized to in.size().
// Returns the largest vertex displacement (chord length).
double rbf_displace(const RbfField& f, const std::vector<Vec3>& in, std::vector<Vec3>& out, const Exec& exec);

}  // namespace mm
