#include "engine/morph/rigid_path.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <numeric>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/sin_cos.hpp"
#include "engine/core/timer.hpp"

namespace mm {
namespace {

using Mat3 = Eigen::Matrix3d;

// One face's weights: gamma (its weight over its t = 0 area, see the header) and the weights of its three
// halfedges (halfedge i runs from corner i to corner i + 1): gamma cot / 2 of the angle at corner i + 2,
// plus eps / 2. gamma = 0 where an end has no area.
struct FaceWeights {
  double gamma;
  double w[3];
};

FaceWeights face_weights(const Vec3 p[3], const Vec3 q[3], double max_cot, double eps) {
  FaceWeights s{1.0, {eps / 2.0, eps / 2.0, eps / 2.0}};
  const double a0 = (p[1] - p[0]).cross(p[2] - p[0]).norm(), a1 = (q[1] - q[0]).cross(q[2] - q[0]).norm();
  double dot0[3], big = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    dot0[k] = (p[i] - p[k]).dot(p[j] - p[k]);
    big = std::max({big, std::abs(dot0[k]) / a0, std::abs((q[i] - q[k]).dot(q[j] - q[k])) / a1});
  }
  if (big > max_cot) s.gamma = std::sqrt(max_cot / big);
  if (!(a0 > 0.0 && a1 > 0.0 && std::isfinite(big) && s.gamma > 0.0)) {
    s.gamma = 0.0;
    return s;
  }
  for (int k = 0; k < 3; ++k) s.w[(k + 1) % 3] += s.gamma * dot0[k] / a0 / 2.0;  // the halfedge opposite k
  return s;
}

// J, the map from the t = 0 triangle p to the t = 1 triangle q with the normals n / sqrt|n| (so det J > 0);
// zero if an end has no area.
Mat3 face_gradient(const Vec3 p[3], const Vec3 q[3]) {
  const Vec3 n0 = (p[1] - p[0]).cross(p[2] - p[0]), n1 = (q[1] - q[0]).cross(q[2] - q[0]);
  const double a0 = n0.norm(), a1 = n1.norm();
  if (!(a0 > 0.0 && a1 > 0.0)) return Mat3::Zero();
  Mat3 P, Q;
  P << p[1] - p[0], p[2] - p[0], n0 / std::sqrt(a0);
  Q << q[1] - q[0], q[2] - q[0], n1 / std::sqrt(a1);
  const Mat3 J = Q * P.inverse();
  return J.allFinite() ? J : Mat3::Zero();
}

// The rotation of the polar decomposition of X, by Newton's iteration with determinant scaling (Higham
// 1986): X <- (g X + X^-T / g) / 2, g = det(X)^(-1/3). Fails (false) unless det X > 0.
bool polar_rotation(Mat3 X, Eigen::AngleAxisd& r) {
  for (int it = 0; it < 100; ++it) {
    const double d = X.determinant();
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double g = 1.0 / std::cbrt(d);
    const Mat3 next = 0.5 * (g * X + X.inverse().transpose() / g);
    const double change = (next - X).cwiseAbs().maxCoeff();
    X = next;
    if (change < 1e-15) break;
  }
  if (!X.allFinite()) return false;
  r = Eigen::AngleAxisd(Eigen::Quaterniond(X).normalized());
  return true;
}

// Every face's rotation (header, step 2): the polar rotation of the weighted mean of the gradients J
// around it, `rings` times spread from faces to their vertices and back; the face's own polar rotation
// where the mean has no positive determinant, the identity where J has none either.
void face_rotations(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
                    const std::vector<double>& weight, int rings, const Exec& exec, std::vector<double>& angle,
                    std::vector<Vec3>& axis) {
  const int32_t m = static_cast<int32_t>(F.size());
  auto gradient = [&](int32_t f) {
    const Tri& t = F[f];
    const Vec3 p[3] = {P0[t[0]], P0[t[1]], P0[t[2]]}, q[3] = {P1[t[0]], P1[t[1]], P1[t[2]]};
    return face_gradient(p, q);
  };
  const int32_t n = static_cast<int32_t>(P0.size());
  std::vector<Mat3> G(m), M(rings > 0 ? n : 0);
  mm::for_range(exec, int32_t(0), m, 1024, [&](int32_t lo, int32_t hi) {
    for (int32_t f = lo; f < hi; ++f) G[f] = weight[f] * gradient(f);
  });
  // The faces around each vertex in ascending order (CSR), so that a vertex's sum is gathered in face
  // order, in parallel over the vertices.
  std::vector<int32_t> start(rings > 0 ? n + 1 : 0, 0), around(rings > 0 ? 3 * static_cast<size_t>(m) : 0);
  if (rings > 0) {
    for (const Tri& t : F)
      for (int32_t v : t) ++start[v + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t f = 0; f < m; ++f)
      for (int32_t v : F[f]) around[fill[v]++] = f;
  }
  for (int r = 0; r < rings; ++r) {
    mm::for_range(exec, int32_t(0), n, 1024, [&](int32_t lo, int32_t hi) {
      for (int32_t v = lo; v < hi; ++v) {
        Mat3 sum = Mat3::Zero();
        for (int32_t k = start[v]; k < start[v + 1]; ++k) sum += G[around[k]];
        M[v] = sum;
      }
    });
    mm::for_range(exec, int32_t(0), m, 1024, [&](int32_t lo, int32_t hi) {
      for (int32_t f = lo; f < hi; ++f) {
        G[f] = M[F[f][0]] + M[F[f][1]] + M[F[f][2]];
        const double s = G[f].norm();
        if (s > 0.0) G[f] /= s;
      }
    });
  }
  mm::for_range(exec, int32_t(0), m, 1024, [&](int32_t lo, int32_t hi) {
    for (int32_t f = lo; f < hi; ++f) {
      Eigen::AngleAxisd rot(0.0, Vec3::UnitX());
      if (!polar_rotation(G[f], rot)) polar_rotation(gradient(f), rot);
      angle[f] = rot.angle();
      axis[f] = rot.axis();
    }
  });
}

// The rotation vector angle * axis of every face moved to its branch (angle + 2 pi k) nearest the one of
// the face it is reached from, on a 0-1 breadth-first walk: entering an uncapped face costs 0, a capped
// one 1, so the walk crosses slivers last and their noisy rotations steer no one. Returns the number of
// faces moved off the principal branch.
int64_t unwind_rotations(const Halfedges& he, const std::vector<char>& capped, const std::vector<double>& weight,
                         std::vector<double>& angle, const std::vector<Vec3>& axis) {
  const int32_t m = static_cast<int32_t>(capped.size());
  std::vector<int32_t> dist(m, std::numeric_limits<int32_t>::max()), parent(m, -1);
  std::vector<char> done(m, 0);
  int64_t moved = 0;
  for (;;) {
    int32_t seed = -1;  // the heaviest face not yet reached (one seed per component)
    for (int32_t f = 0; f < m; ++f)
      if (!done[f] && dist[f] == std::numeric_limits<int32_t>::max() && (seed < 0 || weight[f] > weight[seed]))
        seed = f;
    if (seed < 0) break;
    std::deque<int32_t> queue{seed};
    dist[seed] = 0;
    while (!queue.empty()) {
      const int32_t f = queue.front();
      queue.pop_front();
      if (done[f]) continue;
      done[f] = 1;
      const int32_t p = parent[f];
      // Only a face whose rotation is near its parent's (relative angle below 90 degrees: the halves'
      // quaternions' |dot| above cos 45) follows its branch; across a fold the two rotations have
      // nothing in common, and taking the nearest vector there would wind the faces beyond up by 2 pi.
      const double dot = p < 0 ? 0.0
                               : std::cos(angle[f] / 2) * std::cos(angle[p] / 2) +
                                     std::sin(angle[f] / 2) * std::sin(angle[p] / 2) * axis[f].dot(axis[p]);
      if (std::abs(dot) > std::cos(std::numbers::pi / 4)) {
        const Vec3 ref = angle[p] * axis[p];
        const double k = std::round((axis[f].dot(ref) - angle[f]) / (2.0 * std::numbers::pi));
        if (k != 0.0) {
          angle[f] += 2.0 * std::numbers::pi * k;
          ++moved;
        }
      }
      for (int i = 0; i < 3; ++i) {
        const int32_t t = he.twin[3 * f + i];
        if (t < 0) continue;
        const int32_t g = t / 3;
        const int32_t d = dist[f] + (capped[g] ? 1 : 0);
        if (done[g] || d >= dist[g]) continue;
        dist[g] = d;
        parent[g] = f;
        if (capped[g])
          queue.push_back(g);
        else
          queue.push_front(g);
      }
    }
  }
  return moved;
}

// The rotation about the unit axis a by the given angle (Rodrigues), row-major into R[0..9).
void rotation(const Vec3& a, double angle, double* R) {
  double s, c;
  sin_cos(angle, s, c);
  const double C = 1.0 - c, x = a.x(), y = a.y(), z = a.z();
  R[0] = c + C * x * x, R[1] = C * x * y - s * z, R[2] = C * x * z + s * y;
  R[3] = C * y * x + s * z, R[4] = c + C * y * y, R[5] = C * y * z - s * x;
  R[6] = C * z * x - s * y, R[7] = C * z * y + s * x, R[8] = c + C * z * z;
}

Mat3 rotation(const Vec3& a, double angle) {
  double r[9];
  rotation(a, angle, r);
  Mat3 R;
  R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  return R;
}

// The Poisson matrix over vertices 1..n-1 (vertex 0 pinned at the origin; the centroid is set after the
// solve), lower triangle: each edge weighs the sum of its two halfedges' weights hw (halfedge i of face f
// at 3 f + i), which setFromTriplets adds up. From the faces alone, so that the ordering need not wait
// for the halfedges.
Eigen::SparseMatrix<double> poisson_lower(const std::vector<Tri>& F, const double* hw, int32_t n) {
  std::vector<double> diag(n, 0.0);
  std::vector<Eigen::Triplet<double>> lower;
  lower.reserve(3 * F.size() + n);
  for (size_t f = 0; f < F.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int32_t a = F[f][i], b = F[f][(i + 1) % 3];
      const double w = hw[3 * f + i];
      diag[a] += w;
      diag[b] += w;
      if (a > 0 && b > 0) lower.emplace_back(std::max(a, b) - 1, std::min(a, b) - 1, -w);
    }
  for (int32_t v = 1; v < n; ++v) lower.emplace_back(v - 1, v - 1, diag[v]);
  Eigen::SparseMatrix<double> A(n - 1, n - 1);
  A.setFromTriplets(lower.begin(), lower.end());
  return A;
}

// A face's share of the right-hand sides, in the edge form of the fit: for each halfedge a -> b, w_h T_f(t)
// e_h at b and minus it at a. T_f(t) e = R(t) ((1 - t) e + t S e), and S e = R^T e(1) for the face's own
// edges (R S maps them onto their t = 1 edges): no stretch is stored, nor amplified where a face is thin.
// T_f is linear, so corner i gets R(t) (E_i + t (V_i - E_i)), E_i and V_i its two halfedges' signed,
// weighted e and S e; the three corners' shares sum to zero. A weightless face aims its eps edges at the
// straight line (1 - t) e + t e(1), with R = I. Corners 0 and 1 into E and D (D = V - E).
void face_terms(const RigidPath::Face& fc, const Tri& tri, const Vec3* P0, const Vec3* P1, double E[2][3],
                double D[2][3]) {
  const Mat3 Rt = rotation(fc.axis, fc.angle).transpose();
  Vec3 we[3], wv[3];
  for (int i = 0; i < 3; ++i) {
    const int32_t a = tri[i], b = tri[(i + 1) % 3];
    const Vec3 e1 = P1[b] - P1[a];
    we[i] = fc.w[i] * (P0[b] - P0[a]);
    wv[i] = fc.w[i] * (fc.weightless ? e1 : Vec3(Rt * e1));
  }
  for (int i = 0; i < 2; ++i) {
    const int h = (i + 2) % 3;  // the halfedge into corner i; halfedge i leaves it
    const Vec3 e = we[h] - we[i], d = (wv[h] - wv[i]) - e;
    for (int c = 0; c < 3; ++c) E[i][c] = e[c], D[i][c] = d[c];
  }
}

constexpr int32_t kChunk = 8;  // frames whose rotations are held at once

// The clones are picked by an ifunc resolver, which a ThreadSanitizer build cannot run (sparse_cholesky.cpp).
#if defined(__SANITIZE_THREAD__)
#define MM_CLONES
#else
#define MM_CLONES [[gnu::target_clones("avx2", "default")]]
#endif

// Adds the shares of all faces at the kn <= kChunk times t[0..kn) to Y, whose rows (unknown v - 1 at row
// pos[v]) hold the W = 3 K columns coordinate-major: x of the K frames, then y, then z; these are frames
// k0 .. k0 + kn. Every loop over the frames is innermost and element-wise (a frame's bits do not depend
// on the others), so it vectorizes across frames. Compiled for AVX2 and the baseline: neither contracts
// a multiply and an add, so both give the same bits.
MM_CLONES void add_right_hand_sides(const RigidPath::Face* face, const Tri* F, size_t m, const Vec3* P0,
                                    const Vec3* P1, const int32_t* pos, const double* t, int32_t kn, int32_t k0,
                                    int32_t K, double* __restrict Y) {
  const int64_t W = 3 * K;
  double R[9][kChunk], u[3][kChunk], share[3][kChunk], E[2][3], D[2][3];
  for (size_t f = 0; f < m; ++f) {
    const RigidPath::Face& fc = face[f];
    face_terms(fc, F[f], P0, P1, E, D);
    const double angle = fc.weightless ? 0.0 : fc.angle;
    const double x = fc.axis.x(), y = fc.axis.y(), z = fc.axis.z();
    double a[kChunk], sn[kChunk], cs[kChunk];
    for (int32_t k = 0; k < kChunk; ++k) a[k] = k < kn ? t[k] * angle : 0.0;
    sin_cos<kChunk>(a, sn, cs);
    for (int32_t k = 0; k < kn; ++k) {
      const double C = 1.0 - cs[k];
      R[0][k] = cs[k] + C * x * x, R[1][k] = C * x * y - sn[k] * z, R[2][k] = C * x * z + sn[k] * y;
      R[3][k] = C * y * x + sn[k] * z, R[4][k] = cs[k] + C * y * y, R[5][k] = C * y * z - sn[k] * x;
      R[6][k] = C * z * x - sn[k] * y, R[7][k] = C * z * y + sn[k] * x, R[8][k] = cs[k] + C * z * z;
    }
    double first[3][kChunk] = {};  // minus the sum of corners 0 and 1: corner 2's share
    for (int i = 0; i < 3; ++i) {
      if (i < 2) {
        for (int d = 0; d < 3; ++d)
          for (int32_t k = 0; k < kn; ++k) u[d][k] = E[i][d] + t[k] * D[i][d];
        for (int d = 0; d < 3; ++d)
          for (int32_t k = 0; k < kn; ++k) {
            share[d][k] = R[3 * d][k] * u[0][k] + R[3 * d + 1][k] * u[1][k] + R[3 * d + 2][k] * u[2][k];
            first[d][k] -= share[d][k];
          }
      }
      const int32_t v = F[f][i];
      if (v == 0) continue;  // pinned
      double* row = Y + static_cast<int64_t>(pos[v]) * W + k0;
      const double(*add)[kChunk] = i < 2 ? share : first;
      for (int d = 0; d < 3; ++d)
        for (int32_t k = 0; k < kn; ++k) row[d * K + k] += add[d][k];
    }
  }
}

// x[k][i] += c[k (N + 1) + j] y[j][i] for i < size, over the nodes j = 0..N in order, `block` elements
// at a time: each block of the nodes is read once for all K frames. Compiled for AVX2 and the baseline,
// neither of which contracts the multiply and the add: the same bits.
MM_CLONES void add_interpolants(const double* const* y, int32_t N, const double* c, double* const* x, int32_t K,
                                size_t size, size_t block) {
  for (size_t lo = 0; lo < size; lo += block) {
    const size_t hi = std::min(size, lo + block);
    for (int32_t j = 0; j <= N; ++j) {
      const double* __restrict yj = y[j];
      for (int32_t k = 0; k < K; ++k) {
        const double cj = c[static_cast<size_t>(k) * (N + 1) + j];
        double* __restrict xk = x[k];
        for (size_t i = lo; i < hi; ++i) xk[i] += cj * yj[i];
      }
    }
  }
}

}  // namespace

Eigen::SparseMatrix<double> RigidPath::poisson_matrix(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1,
                                                      const std::vector<Tri>& F, const RigidOptions& opt) {
  std::vector<double> hw(3 * F.size());
  for (size_t f = 0; f < F.size(); ++f) {
    const Tri& t = F[f];
    const Vec3 p[3] = {P0[t[0]], P0[t[1]], P0[t[2]]}, q[3] = {P1[t[0]], P1[t[1]], P1[t[2]]};
    const FaceWeights s = face_weights(p, q, opt.max_cot, opt.eps);
    for (int i = 0; i < 3; ++i) hw[3 * f + i] = s.w[i];
  }
  return poisson_lower(F, hw.data(), static_cast<int32_t>(P0.size()));
}

nlohmann::json RigidReport::to_json() const {
  return {{"faces", faces},
          {"capped_faces", capped_faces},
          {"weightless_faces", weightless_faces},
          {"unwound_faces", unwound_faces},
          {"max_angle_degrees", max_angle * 180.0 / std::numbers::pi},
          {"factor_nonzeros", factor_nonzeros},
          {"nodes", nodes},
          {"node_seconds", node_seconds},
          {"setup_seconds", setup_seconds},
          {"factor_seconds", factor_seconds}};
}

RigidPath::RigidPath(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
                     const Exec& exec, const RigidOptions& opt)
    : P0_(P0), P1_(P1), F_(F) {
  Timer total;
  const int32_t n = static_cast<int32_t>(P0.size()), m = static_cast<int32_t>(F.size());
  if (P1.size() != P0.size() || n < 2 || m == 0)
    throw Error("rigid interpolation: the two ends differ in size or the mesh is empty");
  face_.resize(m);
  std::vector<char> capped(m);
  std::vector<double> weight(m), angle(m);
  std::vector<Vec3> axis(m);
  double order_seconds = 0.0, numeric_seconds = 0.0;
  std::vector<double> hw(3 * static_cast<size_t>(m)), area(m);
  mm::for_range(exec, int32_t(0), m, 1024, [&](int32_t lo, int32_t hi) {
    for (int32_t f = lo; f < hi; ++f) {
      const Tri& t = F[f];
      const Vec3 p[3] = {P0[t[0]], P0[t[1]], P0[t[2]]}, q[3] = {P1[t[0]], P1[t[1]], P1[t[2]]};
      const FaceWeights s = face_weights(p, q, opt.max_cot, opt.eps);
      const double a0 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
      area[f] = (a0 + (q[1] - q[0]).cross(q[2] - q[0]).norm()) / 6.0;  // a third of both ends' areas
      weight[f] = s.gamma * a0;
      capped[f] = s.gamma < 1.0;
      Face& fc = face_[f];
      for (int i = 0; i < 3; ++i) fc.w[i] = hw[3 * f + i] = s.w[i];
      fc.weightless = s.gamma == 0.0;
    }
  });
  // Then side by side: the Poisson matrix and the ordering of its unknowns, beside the faces' rotations
  // (themselves beside the halfedges and the centroids' weights) and their unwinding. Then the numeric
  // factor beside the nodes' right-hand sides (which need the ordering and the rotations); then their
  // solves.
  Eigen::SparseMatrix<double> A;
  mm::parallel_invoke(
      exec,
      [&] {
        Timer timer;
        A = poisson_lower(F, hw.data(), n);
        chol_ = std::make_unique<SparseCholesky>(A, false);
        order_seconds = timer.seconds();
      },
      [&] {
        Halfedges he;
        mm::parallel_invoke(
            exec, [&] { face_rotations(P0, P1, F, weight, opt.rings, exec, angle, axis); },
            [&] {
              he = build_halfedges(F, n);
              mass_.assign(n, 0.0);
              for (int32_t f = 0; f < m; ++f)
                for (int32_t v : F[f]) mass_[v] += area[f];
            });
        report_.unwound_faces = unwind_rotations(he, capped, weight, angle, axis);
      });
  report_.faces = m;
  for (int32_t f = 0; f < m; ++f) {
    report_.capped_faces += capped[f];
    report_.weightless_faces += face_[f].weightless;
  }
  mass_sum_ = 0.0;
  c0_ = c1_ = Vec3::Zero();
  for (int32_t v = 0; v < n; ++v) {
    mass_sum_ += mass_[v];
    c0_ += mass_[v] * P0[v];
    c1_ += mass_[v] * P1[v];
  }
  c0_ /= mass_sum_;
  c1_ /= mass_sum_;
  report_.factor_nonzeros = chol_->nonzeros();
  for (int32_t f = 0; f < m; ++f) {
    face_[f].angle = angle[f];
    face_[f].axis = axis[f];
    report_.max_angle = std::max(report_.max_angle, std::abs(angle[f]));
  }
  // The faces kept in the order of the first unknown they touch (a counting sort, so ties stay in face
  // order): the right-hand sides then fill Y almost row by row instead of at random.
  std::vector<int32_t> key(m), order(m), start(static_cast<size_t>(n) + 2, 0);
  for (int32_t f = 0; f < m; ++f) {
    key[f] = n;
    for (int32_t v : F[f])
      if (v > 0) key[f] = std::min(key[f], chol_->position(v - 1));
    ++start[key[f] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  for (int32_t f = 0; f < m; ++f) order[start[key[f]]++] = f;
  std::vector<Face> faces(m);
  for (int32_t i = 0; i < m; ++i) {
    faces[i] = face_[order[i]];
    F_[i] = F[order[i]];
  }
  face_.swap(faces);
  pos_.assign(n, -1);
  for (int32_t v = 1; v < n; ++v) pos_[v] = chol_->position(v - 1);

  double theta = 0.0;  // the largest angle the right-hand sides turn by
  for (const Face& fc : face_)
    if (!fc.weightless) theta = std::max(theta, std::abs(fc.angle));
  const int32_t N = report_.nodes = node_count(theta, opt.max_nodes);
  // The interior nodes in balanced batches of at most 8 (24 right-hand sides), one batch per task in the
  // solves; a column's bits do not depend on the batch it is solved in.
  const int32_t interior = std::max(0, N - 1), lanes = exec.serial ? 1 : tbb::this_task_arena::max_concurrency();
  const int32_t batches = N == 0 ? 0 : std::max({1, (interior + 7) / 8, std::min(lanes, interior)});
  auto first = [&](int32_t b) { return 1 + b * interior / batches; };  // batch b: nodes first(b) .. first(b + 1)
  std::vector<std::vector<double>> Y(batches);
  if (N > 0) {
    node_t_.resize(N + 1);
    for (int32_t j = 0; j <= N; ++j) node_t_[j] = (1.0 - std::cos(j * std::numbers::pi / N)) / 2.0;
    node_t_[0] = 0.0;
    node_t_[N] = 1.0;
  }
  double rhs_seconds = 0.0;
  mm::parallel_invoke(
      exec,
      [&] {
        Timer timer;
        chol_->factorize(A);
        numeric_seconds = timer.seconds();
      },
      [&] {
        Timer timer;
        mm::for_range(exec, int32_t(0), batches, 1, [&](int32_t lo, int32_t hi) {
          for (int32_t b = lo; b < hi; ++b) {
            const int32_t K = first(b + 1) - first(b);
            Y[b].assign(static_cast<size_t>(n - 1) * 3 * K, 0.0);
            right_hand_sides(node_t_.data() + first(b), K, Y[b].data());
          }
        });
        rhs_seconds = timer.seconds();
      });
  report_.factor_seconds = order_seconds + numeric_seconds;
  if (N > 0) {
    Timer timer;
    node_X_.resize(N + 1);
    node_X_[0] = P0_;
    node_X_[N] = P1_;
    mm::for_range(exec, int32_t(0), batches, 1, [&](int32_t lo, int32_t hi) {
      for (int32_t b = lo; b < hi; ++b) {
        const int32_t K = first(b + 1) - first(b);
        chol_->solve_in_place(Y[b].data(), 3 * K);
        positions(Y[b].data(), node_t_.data() + first(b), K, node_X_.data() + first(b));
        std::vector<double>().swap(Y[b]);
      }
    });
    report_.node_seconds = rhs_seconds + timer.seconds();
  }
  report_.setup_seconds = total.seconds();
}

int32_t RigidPath::node_count(double theta_max, int32_t max_nodes) {
  const double w = theta_max / 2.0;
  double bound = 2.0 * (w / 2.0) * (w / 2.0) * (w + 3.0) / 6.0;  // at N = 2
  for (int32_t N = 2; N <= max_nodes; ++N) {
    if (bound <= 1e-12) return N;
    bound *= (w / 2.0) * (w + N + 2.0) / (w + N + 1.0) / (N + 2.0);
  }
  return 0;
}

void RigidPath::right_hand_sides(const double* t, int32_t K, double* Y) const {
  for (int32_t k0 = 0; k0 < K; k0 += kChunk)
    add_right_hand_sides(face_.data(), F_.data(), face_.size(), P0_.data(), P1_.data(), pos_.data(), t + k0,
                         std::min(kChunk, K - k0), k0, K, Y);
}

// out[k] from the solved Y: vertex 0 at the origin, then all moved so that the centroid is on its line.
// One pass over the vertices reads each row of Y once for all K frames; each frame's centroid is still
// summed in vertex order.
void RigidPath::positions(const double* Y, const double* t, int32_t K, std::vector<Vec3>* out) const {
  const int32_t n = static_cast<int32_t>(P0_.size()), W = 3 * K;
  std::vector<Vec3> centroid(K, Vec3::Zero());
  for (int32_t k = 0; k < K; ++k) {
    out[k].resize(n);
    out[k][0] = Vec3::Zero();
  }
  for (int32_t v = 1; v < n; ++v) {
    const double* y = Y + static_cast<int64_t>(pos_[v]) * W;
    for (int32_t k = 0; k < K; ++k) {
      const Vec3 x(y[k], y[K + k], y[2 * K + k]);
      out[k][v] = x;
      centroid[k] += mass_[v] * x;
    }
  }
  for (int32_t k = 0; k < K; ++k) {
    const Vec3 shift = (1.0 - t[k]) * c0_ + t[k] * c1_ - centroid[k] / mass_sum_;
    for (Vec3& x : out[k]) x += shift;
  }
}

// The barycentric interpolants of the nodes at the times t[k] (second form; Lobatto weights (-1)^j,
// halved at the ends), into *X[k]: each block of the nodes is read once for all the frames. A frame's
// element is the sum over the nodes in node order whatever the other frames, so its bits do not depend on
// them.
void RigidPath::interpolate(const std::vector<double>& t, const std::vector<std::vector<Vec3>*>& X) const {
  const int32_t N = report_.nodes, K = static_cast<int32_t>(t.size());
  std::vector<double> c(static_cast<size_t>(K) * (N + 1));
  for (int32_t k = 0; k < K; ++k) {
    double* ck = c.data() + static_cast<size_t>(k) * (N + 1);
    double sum = 0.0;
    for (int32_t j = 0; j <= N; ++j) {
      ck[j] = ((j % 2) ? -1.0 : 1.0) * ((j == 0 || j == N) ? 0.5 : 1.0) / (t[k] - node_t_[j]);
      sum += ck[j];
    }
    for (int32_t j = 0; j <= N; ++j) ck[j] /= sum;
  }
  const size_t size = 3 * P0_.size();
  // The K frames' blocks together stay within about 96 KiB (the L2 cache).
  const size_t block = std::max<size_t>(3 * 64, (12288 / std::max<size_t>(K, 1)) / 3 * 3);
  std::vector<double*> x(K);
  for (int32_t k = 0; k < K; ++k) {
    X[k]->resize(P0_.size());
    x[k] = X[k]->data()->data();
    std::fill(x[k], x[k] + size, 0.0);
  }
  std::vector<const double*> y(N + 1);
  for (int32_t j = 0; j <= N; ++j) y[j] = node_X_[j].data()->data();
  add_interpolants(y.data(), N, c.data(), x.data(), K, size, block);
}

void RigidPath::frames(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const {
  out.resize(t.size());
  std::vector<double> mid;
  std::vector<std::vector<Vec3>*> at;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] == 0.0) {
      out[k] = P0_;
    } else if (t[k] == 1.0) {
      out[k] = P1_;
    } else if (const auto hit = std::find(node_t_.begin(), node_t_.end(), t[k]); hit != node_t_.end()) {
      out[k] = node_X_[hit - node_t_.begin()];
    } else {
      mid.push_back(t[k]);
      at.push_back(&out[k]);
    }
  }
  if (mid.empty()) return;
  if (report_.nodes > 0) return interpolate(mid, at);
  std::vector<std::vector<Vec3>> res(mid.size());
  for (size_t k = 0; k < mid.size(); ++k) res[k].swap(*at[k]);
  solve(mid, res);
  for (size_t k = 0; k < mid.size(); ++k) res[k].swap(*at[k]);
}

void RigidPath::solve(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const {
  const int32_t K = static_cast<int32_t>(t.size()), n = static_cast<int32_t>(P0_.size());
  out.resize(K);
  thread_local std::vector<double> Y;  // reused from call to call
  Y.assign(static_cast<size_t>(n - 1) * 3 * K, 0.0);
  right_hand_sides(t.data(), K, Y.data());
  chol_->solve_in_place(Y.data(), 3 * K);
  positions(Y.data(), t.data(), K, out.data());
}

}  // namespace mm
