// Conformalized mean curvature flow (Kazhdan, Solomon and Ben-Chen, "Can Mean-Curvature Flow be Modified
// to be Non-singular?", SGP 2012): the second phase of the flattening (paper 3.3.1) on shapes where the
// barycentre moves stall before the mesh is star-shaped (long limbs, U shapes). Each step solves
// (M_t + delta L) X_{t+1} = M_t X_t with the cotangent stiffness L of the mesh the flow starts from and
// the lumped mass M_t of the current mesh; the flow rounds the mesh towards a sphere without pinching.
// Invariant: connectivity untouched; every step is deterministic (a serial sparse Cholesky solve).
#pragma once
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "engine/core/mesh.hpp"

namespace mm {

class ConformalFlow {
 public:
  // Takes the stiffness of (V, F) as it is now.
  ConformalFlow(const std::vector<Vec3>& V, const std::vector<Tri>& F);
  // One implicit step of size delta (in a frame where the mesh has unit total area). Returns false when
  // the system could not be factorized (the mesh degenerated).
  bool step(std::vector<Vec3>& V, double delta);

 private:
  const std::vector<Tri>* F_;
  Eigen::SparseMatrix<double> L_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  Eigen::MatrixXd X_, B_;
};

}  // namespace mm
