#include "engine/morph/rigid_path.hpp"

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
  if (big > max_cot) s.gamma = (max_cot / big) * (max_cot / big);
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
  std::vector<Mat3> G(m), M(rings > 0 ? P0.size() : 0);
  mm::for_range(exec, int32_t(0), m, 1024, [&](int32_t lo, int32_t hi) {
    for (int32_t f = lo; f < hi; ++f) G[f] = weight[f] * gradient(f);
  });
  for (int r = 0; r < rings; ++r) {
    std::fill(M.begin(), M.end(), Mat3::Zero());
    for (int32_t f = 0; f < m; ++f)
      for (int32_t v : F[f]) M[v] += G[f];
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
// solve), lower triangle: each edge weighs the sum of its two halfedges' weights hw.
Eigen::SparseMatrix<double> poisson_lower(const Halfedges& he, const std::vector<double>& hw, int32_t n) {
  std::vector<double> diag(n, 0.0);
  std::vector<Eigen::Triplet<double>> lower;
  lower.reserve(hw.size() / 2 + n);
  for (int32_t h = 0; h < he.num_halfedges(); ++h) {
    const int32_t t = he.twin[h];
    if (t >= 0 && t < h) continue;  // each edge once
    const int32_t a = he.from(h), b = he.to(h);
    const double w = hw[h] + (t >= 0 ? hw[t] : 0.0);
    diag[a] += w;
    diag[b] += w;
    if (a > 0 && b > 0) lower.emplace_back(std::max(a, b) - 1, std::min(a, b) - 1, -w);
  }
  for (int32_t v = 1; v < n; ++v) lower.emplace_back(v - 1, v - 1, diag[v]);
  Eigen::SparseMatrix<double> A(n - 1, n - 1);
  A.setFromTriplets(lower.begin(), lower.end());
  return A;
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
  return poisson_lower(build_halfedges(F, static_cast<int32_t>(P0.size())), hw, static_cast<int32_t>(P0.size()));
}

nlohmann::json RigidReport::to_json() const {
  return {{"faces", faces},
          {"capped_faces", capped_faces},
          {"weightless_faces", weightless_faces},
          {"unwound_faces", unwound_faces},
          {"max_angle_degrees", max_angle * 180.0 / std::numbers::pi},
          {"factor_nonzeros", factor_nonzeros},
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
  std::vector<double> weight(m), hw(3 * static_cast<size_t>(m)), area(m);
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
  report_.faces = m;
  for (int32_t f = 0; f < m; ++f) {
    report_.capped_faces += capped[f];
    report_.weightless_faces += face_[f].weightless;
  }

  const Halfedges he = build_halfedges(F, n);
  const Eigen::SparseMatrix<double> A = poisson_lower(he, hw, n);
  mass_.assign(n, 0.0);
  for (int32_t f = 0; f < m; ++f)
    for (int32_t v : F[f]) mass_[v] += area[f];
  mass_sum_ = 0.0;
  c0_ = c1_ = Vec3::Zero();
  for (int32_t v = 0; v < n; ++v) {
    mass_sum_ += mass_[v];
    c0_ += mass_[v] * P0[v];
    c1_ += mass_[v] * P1[v];
  }
  c0_ /= mass_sum_;
  c1_ /= mass_sum_;

  // The factorization beside the faces' rotations and their unwinding (independent of each other).
  std::vector<double> angle(m);
  std::vector<Vec3> axis(m);
  mm::parallel_invoke(
      exec,
      [&] {
        Timer tf;
        chol_ = std::make_unique<SparseCholesky>(A);
        report_.factor_seconds = tf.seconds();
      },
      [&] {
        face_rotations(P0, P1, F, weight, opt.rings, exec, angle, axis);
        report_.unwound_faces = unwind_rotations(he, capped, weight, angle, axis);
      });
  report_.factor_nonzeros = chol_->nonzeros();
  for (int32_t f = 0; f < m; ++f) {
    face_[f].angle = angle[f];
    face_[f].axis = axis[f];
    report_.max_angle = std::max(report_.max_angle, std::abs(angle[f]));
  }
  // The faces kept in the order of the first unknown they touch: the right-hand sides then fill Y almost
  // row by row instead of at random.
  std::vector<int32_t> key(m), order(m);
  for (int32_t f = 0; f < m; ++f) {
    key[f] = n;
    for (int32_t v : F[f])
      if (v > 0) key[f] = std::min(key[f], chol_->position(v - 1));
  }
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  std::vector<Face> faces(m);
  for (int32_t i = 0; i < m; ++i) {
    faces[i] = face_[order[i]];
    F_[i] = F[order[i]];
  }
  face_.swap(faces);
  report_.setup_seconds = total.seconds();
}

void RigidPath::frames(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const {
  out.resize(t.size());
  std::vector<double> mid;
  std::vector<size_t> at;
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] == 0.0) {
      out[k] = P0_;
    } else if (t[k] == 1.0) {
      out[k] = P1_;
    } else {
      mid.push_back(t[k]);
      at.push_back(k);
    }
  }
  if (mid.empty()) return;
  std::vector<std::vector<Vec3>> res(mid.size());
  for (size_t k = 0; k < mid.size(); ++k) res[k].swap(out[at[k]]);
  solve(mid, res);
  for (size_t k = 0; k < mid.size(); ++k) res[k].swap(out[at[k]]);
}

void RigidPath::solve(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const {
  const int32_t K = static_cast<int32_t>(t.size()), W = 3 * K;
  const int32_t n = static_cast<int32_t>(P0_.size());
  out.resize(K);
  thread_local std::vector<double> Y;  // reused from call to call
  Y.assign(static_cast<size_t>(n - 1) * W, 0.0);
  auto row = [&](int32_t v) { return Y.data() + static_cast<int64_t>(chol_->position(v - 1)) * W; };
  std::vector<double> R(9 * static_cast<size_t>(K));  // the faces' rotations at the K times, row-major
  // Right-hand sides, in the edge form of the fit: for each halfedge a -> b of a face, w_h T_f(t) e_h at b
  // and minus it at a. T_f(t) e = R(t) ((1 - t) e + t S e), and S e = R^T e(1) for the face's own edges
  // (R S maps them onto their t = 1 edges): no stretch is stored, nor amplified where a face is thin. T_f
  // is linear, so each corner gets R(t) ((1 - t) E + t V), E and V its two halfedges' signed, weighted
  // e and S e. A weightless face aims its eps edges at the straight line (1 - t) e + t e(1).
  for (size_t f = 0; f < face_.size(); ++f) {
    const Face& fc = face_[f];
    const Tri& tri = F_[f];
    const Mat3 Rt = rotation(fc.axis, fc.angle).transpose();
    Vec3 we[3], wv[3];
    for (int i = 0; i < 3; ++i) {
      const int32_t a = tri[i], b = tri[(i + 1) % 3];
      const Vec3 e1 = P1_[b] - P1_[a];
      we[i] = fc.w[i] * (P0_[b] - P0_[a]);
      wv[i] = fc.w[i] * (fc.weightless ? e1 : Vec3(Rt * e1));
    }
    for (int32_t k = 0; k < K; ++k) rotation(fc.axis, fc.weightless ? 0.0 : t[k] * fc.angle, &R[9 * k]);
    for (int i = 0; i < 3; ++i) {
      if (tri[i] == 0) continue;
      const int h = (i + 2) % 3;  // the halfedge into corner i; halfedge i leaves it
      const double E[3] = {we[h].x() - we[i].x(), we[h].y() - we[i].y(), we[h].z() - we[i].z()};
      const double V[3] = {wv[h].x() - wv[i].x(), wv[h].y() - wv[i].y(), wv[h].z() - wv[i].z()};
      double* y = row(tri[i]);
      for (int32_t k = 0; k < K; ++k) {
        const double a = 1.0 - t[k], b = t[k];
        const double u0 = a * E[0] + b * V[0], u1 = a * E[1] + b * V[1], u2 = a * E[2] + b * V[2];
        const double* r = &R[9 * k];
        y[3 * k] += r[0] * u0 + r[1] * u1 + r[2] * u2;
        y[3 * k + 1] += r[3] * u0 + r[4] * u1 + r[5] * u2;
        y[3 * k + 2] += r[6] * u0 + r[7] * u1 + r[8] * u2;
      }
    }
  }
  chol_->solve_in_place(Y.data(), W);
  for (int32_t k = 0; k < K; ++k) {
    std::vector<Vec3>& X = out[k];
    X.resize(n);
    X[0] = Vec3::Zero();
    Vec3 centroid = Vec3::Zero();
    for (int32_t v = 1; v < n; ++v) {
      const double* y = row(v) + 3 * k;
      X[v] = Vec3(y[0], y[1], y[2]);
      centroid += mass_[v] * X[v];
    }
    const Vec3 shift = (1.0 - t[k]) * c0_ + t[k] * c1_ - centroid / mass_sum_;
    for (Vec3& x : X) x += shift;
  }
}

}  // namespace mm
