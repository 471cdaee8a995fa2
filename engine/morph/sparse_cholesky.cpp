#include "engine/morph/sparse_cholesky.hpp"

#include <cholmod.h>

#include <mutex>
#include <string>

#include "engine/core/error.hpp"

// CHOLMOD's OpenMP regions, run inline. Debian 12's CHOLMOD (3.0.14) opens an OpenMP parallel region
// (of 4 threads, its compiled-in CHOLMOD_OMP_NUM_THREADS) per supernode and per update of a supernode by
// another. GOMP_parallel, GCC's entry point for `#pragma omp parallel`, is its only OpenMP call besides
// omp_get_num_threads and omp_get_thread_num (`nm -D`), and no other library metamorph loads uses OpenMP.
// On 2 cores beside TBB, teams of 4 made the factor slower than one thread; and even a team of one costs
// libgomp a team start and a futex syscall at its end (1.6 us a region). This definition comes before
// libgomp's in the dynamic symbol lookup (the executable's symbols come first), and runs each region's
// body on the calling thread, as the one thread of its team: outside any libgomp team,
// omp_get_thread_num() is 0 and omp_get_num_threads() 1, so each work-sharing loop takes all its
// iterations. The factor of the 107k-vertex benchmark matrix took 0.78-0.93 s through libgomp with teams
// of one, against 0.47-0.49 s so (BM_FactorPoisson, side by side).
extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned /*num_threads*/, unsigned /*flags*/) {
  fn(data);
}

namespace mm {

// CHOLMOD's supernodal factor, kept as CHOLMOD made it. Supernode s holds the columns
// super[s] .. super[s+1] of L; its rows are Ls[pi[s] .. pi[s+1]), the first of them the columns
// themselves; its values a dense column-major block of those rows by those columns at Lx + px[s].
struct SparseCholesky::Factor {
  cholmod_common common;
  cholmod_factor* L = nullptr;
  ~Factor() {
    cholmod_l_free_factor(&L, &common);
    cholmod_l_finish(&common);
  }
};

namespace {

// CHOLMOD's view of the lower triangle `lower` (its index arrays copied to CHOLMOD's integer type).
struct CholmodLower {
  std::vector<SuiteSparse_long> p, i;
  cholmod_sparse A{};
  explicit CholmodLower(const Eigen::SparseMatrix<double>& lower)
      : p(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.rows() + 1),
        i(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros()) {
    A.nrow = A.ncol = lower.rows();
    A.nzmax = lower.nonZeros();
    A.p = p.data();
    A.i = i.data();
    A.x = const_cast<double*>(lower.valuePtr());
    A.stype = -1;  // the lower triangle is stored
    A.itype = CHOLMOD_LONG;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = 1;
    A.packed = 1;
  }
};

}  // namespace

SparseCholesky::SparseCholesky(const Eigen::SparseMatrix<double>& lower, bool factor)
    : f_(std::make_unique<Factor>()) {
  const int64_t n = lower.rows();
  const CholmodLower m(lower);
  cholmod_common& c = f_->common;
  cholmod_l_start(&c);
  c.print = 0;
  c.error_handler = nullptr;
  c.supernodal = CHOLMOD_SUPERNODAL;
  // AMD only: CHOLMOD's default tries METIS too when AMD fills much, which on a 1M-vertex mesh cost 5x
  // AMD's time for 30% less fill.
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_AMD;
  f_->L = cholmod_l_analyze(const_cast<cholmod_sparse*>(&m.A), &c);
  if (!f_->L || c.status != CHOLMOD_OK)
    throw Error("sparse Cholesky: the matrix (" + std::to_string(n) + " unknowns) could not be ordered (CHOLMOD"
                " status " + std::to_string(c.status) + ")");
  const auto* perm = static_cast<const SuiteSparse_long*>(f_->L->Perm);
  pos_.resize(n);
  for (int64_t k = 0; k < n; ++k) pos_[perm[k]] = static_cast<int32_t>(k);
  if (factor) factorize(lower);
}

// One factorization at a time in the process: its dense blocks go through the serial OpenBLAS, which
// Debian builds without USE_LOCKING, so two calls at once share its buffers (batch morphs on several
// threads got wrong factors, or "not positive definite", test_morph_rigid's SparseCholesky test). The
// factorization opens no TBB task, so the lock cannot hold up one that its holder waits for.
namespace {
std::mutex& blas_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

void SparseCholesky::factorize(const Eigen::SparseMatrix<double>& lower) {
  const int64_t n = lower.rows();
  const CholmodLower m(lower);
  cholmod_common& c = f_->common;
  bool ok = n == size();
  if (ok) {
    const std::lock_guard<std::mutex> lock(blas_mutex());
    ok = cholmod_l_factorize(const_cast<cholmod_sparse*>(&m.A), f_->L, &c);
  }
  if (!ok || c.status != CHOLMOD_OK || !f_->L->is_super || static_cast<int64_t>(f_->L->minor) != n)
    throw Error("sparse Cholesky: the matrix (" + std::to_string(n) + " unknowns) is not positive definite or too"
                " large (CHOLMOD status " + std::to_string(c.status) + ")");
}

SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

int64_t SparseCholesky::nonzeros() const { return static_cast<int64_t>(f_->L->xsize); }

namespace {

// The two triangular solves for W right-hand sides (Wc = W known at compile time, or 0). Inlined into
// solve_any, which is compiled twice: for AVX2 and for the baseline x86-64. Neither contracts a multiply
// and an add into one FMA, so both give the same bits.
template <int32_t Wc>
[[gnu::always_inline]] inline void solve_supernodes(const cholmod_factor& L, double* __restrict Y, int32_t Wr) {
  const int64_t W = Wc > 0 ? Wc : Wr;
  const int64_t ns = static_cast<int64_t>(L.nsuper);
  const auto* super = static_cast<const SuiteSparse_long*>(L.super);
  const auto* pi = static_cast<const SuiteSparse_long*>(L.pi);
  const auto* px = static_cast<const SuiteSparse_long*>(L.px);
  const auto* Ls = static_cast<const SuiteSparse_long*>(L.s);
  const auto* Lx = static_cast<const double*>(L.x);
  std::vector<double> buf(Wc > 0 ? 0 : W);
  double fixed[Wc > 0 ? Wc : 1];
  double* acc = Wc > 0 ? fixed : buf.data();
  // L y = b: per supernode, its diagonal block by forward substitution, then each row below it updated
  // once (accumulated over the supernode's columns).
  for (int64_t s = 0; s < ns; ++s) {
    const int64_t j0 = super[s], nc = super[s + 1] - j0, nr = pi[s + 1] - pi[s];
    const double* B = Lx + px[s];
    const SuiteSparse_long* rows = Ls + pi[s];
    double* Yd = Y + j0 * W;
    for (int64_t jj = 0; jj < nc; ++jj) {
      double* yj = Yd + jj * W;
      const double d = B[jj * nr + jj];
      for (int64_t c = 0; c < W; ++c) yj[c] /= d;
      for (int64_t ii = jj + 1; ii < nc; ++ii) {
        double* yi = Yd + ii * W;
        const double l = B[jj * nr + ii];
        for (int64_t c = 0; c < W; ++c) yi[c] -= l * yj[c];
      }
    }
    for (int64_t ii = nc; ii < nr; ++ii) {
      double* yr = Y + rows[ii] * W;
      for (int64_t c = 0; c < W; ++c) acc[c] = yr[c];
      for (int64_t jj = 0; jj < nc; ++jj) {
        const double l = B[jj * nr + ii];
        const double* yj = Yd + jj * W;
        for (int64_t c = 0; c < W; ++c) acc[c] -= l * yj[c];
      }
      for (int64_t c = 0; c < W; ++c) yr[c] = acc[c];
    }
  }
  // L^T x = y: per supernode in reverse, its rows below read once each, then the diagonal block by back
  // substitution.
  for (int64_t s = ns - 1; s >= 0; --s) {
    const int64_t j0 = super[s], nc = super[s + 1] - j0, nr = pi[s + 1] - pi[s];
    const double* B = Lx + px[s];
    const SuiteSparse_long* rows = Ls + pi[s];
    double* Yd = Y + j0 * W;
    for (int64_t ii = nc; ii < nr; ++ii) {
      const double* xr = Y + rows[ii] * W;
      for (int64_t jj = 0; jj < nc; ++jj) {
        double* yj = Yd + jj * W;
        const double l = B[jj * nr + ii];
        for (int64_t c = 0; c < W; ++c) yj[c] -= l * xr[c];
      }
    }
    for (int64_t jj = nc - 1; jj >= 0; --jj) {
      double* yj = Yd + jj * W;
      for (int64_t ii = jj + 1; ii < nc; ++ii) {
        const double l = B[jj * nr + ii];
        const double* xi = Yd + ii * W;
        for (int64_t c = 0; c < W; ++c) yj[c] -= l * xi[c];
      }
      const double d = B[jj * nr + jj];
      for (int64_t c = 0; c < W; ++c) yj[c] /= d;
    }
  }
}

// The clones are picked by an ifunc resolver, which runs while the program is being relocated, before the
// ThreadSanitizer runtime exists; GCC instruments the resolver all the same, so a TSan build would crash at
// start (every program linking mm_morph): it has the baseline only.
#if defined(__SANITIZE_THREAD__)
#define MM_SOLVE_CLONES
#else
#define MM_SOLVE_CLONES [[gnu::target_clones("avx2", "default")]]
#endif
MM_SOLVE_CLONES void solve_any(const cholmod_factor& L, double* Y, int32_t W) {
  switch (W) {
    case 3: return solve_supernodes<3>(L, Y, W);
    case 6: return solve_supernodes<6>(L, Y, W);
    case 9: return solve_supernodes<9>(L, Y, W);
    case 12: return solve_supernodes<12>(L, Y, W);
    case 15: return solve_supernodes<15>(L, Y, W);
    case 18: return solve_supernodes<18>(L, Y, W);
    case 21: return solve_supernodes<21>(L, Y, W);
    case 24: return solve_supernodes<24>(L, Y, W);
    default: return solve_supernodes<0>(L, Y, W);
  }
}

}  // namespace

void SparseCholesky::solve_in_place(double* Y, int32_t W) const { solve_any(*f_->L, Y, W); }

}  // namespace mm
