// Paper 3.4, eq. (2): serial reference of the RBF warp step and the culling grid (see kernels/rbf.hpp).
// Invariant: a center is listed in a cell whenever its support can reach a point of the cell (the test is
// conservative), so culled and exhaustive evaluation add exactly the same terms.
#include <algorithm>

#include "kernels/predicates.hpp"
#include "kernels/rbf.hpp"

namespace mm {

void rbf_build_cells(RbfField& f) {
  // Cells about half the support wide, at most 16 per axis.
  const int32_t g = std::clamp(static_cast<int32_t>(std::ceil(4.0 / f.radius)), 1, 16);
  const double w = 2.0 / g, reach2 = f.radius * f.radius * (1.0 + 1e-9) + 1e-12;
  const int32_t nc = static_cast<int32_t>(f.centers.size()), ncell = g * g * g;
  f.grid = g;
  f.cell_offset.assign(ncell + 2, 0);
  f.cell_centers.clear();
  for (int32_t cell = 0; cell < ncell; ++cell) {
    const int32_t idx[3] = {cell % g, (cell / g) % g, cell / (g * g)};
    for (int32_t i = 0; i < nc; ++i) {
      double d2 = 0.0;  // squared distance from the center to the cell's box
      for (int k = 0; k < 3; ++k) {
        const double lo = -1.0 + w * idx[k], hi = lo + w, c = f.centers[i][k];
        const double d = c < lo ? lo - c : (c > hi ? c - hi : 0.0);
        d2 += d * d;
      }
      if (d2 < reach2) f.cell_centers.push_back(i);
    }
    f.cell_offset[cell + 1] = static_cast<int32_t>(f.cell_centers.size());
  }
  for (int32_t i = 0; i < nc; ++i) f.cell_centers.push_back(i);
  f.cell_offset[ncell + 1] = static_cast<int32_t>(f.cell_centers.size());
}

double rbf_displace_range(const RbfField& f, const Vec3* in, Vec3* out, size_t lo, size_t hi) {
  double max_d2 = 0.0;
  for (size_t j = lo; j < hi; ++j) {
    const Vec3 q = snap_to_sphere(in[j] + rbf_eval(f, in[j]));
    max_d2 = std::max(max_d2, (q - in[j]).squaredNorm());
    out[j] = q;
  }
  return std::sqrt(max_d2);
}

}  // namespace mm
