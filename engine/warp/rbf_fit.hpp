// Paper 3.4, eq. (2)-(4): fitting the RBF displacement field to control displacements. Solves the dense
// system  [Phi P; P^T 0] [alpha; a] = [d; 0]  (Phi_ij = phi(|c_i - c_j| / r), P = [1 c_i^T]) for the
// three coordinates at once, so that s(c_i) = d_i (eq. 3) and sum_i alpha_i q(c_i) = 0 for q in {1, x, y, z}
// (eq. 4).
//
// Invariant: the returned field interpolates the displacements (relative residual checked). The linear
// polynomial (degree 1) needs four control points not on one plane; with fewer (n_c < 4, or all controls
// on one circle of the sphere, up to 1% of their spread), or degree 0 asked for, the polynomial is the
// constant a0 (A = 0) and eq. (4) is sum_i alpha_i = 0.
#pragma once
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/mesh.hpp"
#include "kernels/rbf.hpp"

namespace mm {

// The system is singular: two controls at the same point, or nearly (the warp stops its side there).
struct SingularFit : Error {
  using Error::Error;
};

// Fills f (centers, alpha, a0, A, culling cells) for controls c with displacements d and radius f.radius.
// Throws SingularFit if the system is singular.
void rbf_fit(const std::vector<Vec3>& c, const std::vector<Vec3>& d, RbfField& f, int degree = 1);

}  // namespace mm
