// A sparse symmetric positive definite system A x = b, factored once as P A P^T = L L^T and then solved
// for many right-hand sides at once. The factorization is CHOLMOD's supernodal one (SuiteSparse;
// fill-reducing ordering by AMD; dense blocks through BLAS, the serial OpenBLAS). The solve is
// ours, on CHOLMOD's supernodes: W right-hand sides stored row by row (Y[k * W + c]), so that K frames of
// 3 coordinates read the factor once instead of 3K times, and the rows a supernode updates are read and
// written once per supernode instead of once per column. It is const: any number of threads may solve at
// once (CHOLMOD's own solve writes its shared workspace). Every loop over the W columns is innermost and
// element-wise, so a column's result does not depend on W or on which other columns are solved with it.
#pragma once
#include <Eigen/SparseCore>
#include <cstdint>
#include <memory>
#include <vector>

namespace mm {

class SparseCholesky {
 public:
  // Orders the unknowns of the symmetric matrix whose lower triangle (diagonal included) is `lower`, and
  // factors it. With `factor` false it only orders them (and makes the symbolic factor, from the pattern
  // alone): factorize() then takes the values, of a matrix with the same pattern. Throws mm::Error if the
  // matrix is not positive definite.
  explicit SparseCholesky(const Eigen::SparseMatrix<double>& lower, bool factor = true);
  void factorize(const Eigen::SparseMatrix<double>& lower);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  int32_t size() const { return static_cast<int32_t>(pos_.size()); }
  // The position of unknown i in the solve order (P).
  int32_t position(int32_t i) const { return pos_[i]; }
  int64_t nonzeros() const;  // stored entries of L (its supernodes' dense blocks)

  // Y holds W right-hand sides in solve order: Y[position(i) * W + c] is unknown i of column c.
  // Overwritten by the solution, in the same order.
  void solve_in_place(double* Y, int32_t W) const;

 private:
  struct Factor;
  std::unique_ptr<Factor> f_;
  std::vector<int32_t> pos_;
};

}  // namespace mm
