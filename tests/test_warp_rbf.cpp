// Paper 3.4, eq. (2)-(5): the CTPS C2a basis, the interpolation and side conditions of the fitted field,
// culling == exhaustive evaluation, serial == parallel bitwise, and the Kabsch alignment.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/core/error.hpp"
#include "engine/warp/align.hpp"
#include "engine/warp/rbf_fit.hpp"
#include "kernels/predicates.hpp"
#include "kernels/rbf.hpp"
#include "test_warp_shapes.hpp"

using namespace mm;

namespace {

std::vector<Vec3> random_on_sphere(size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  std::vector<Vec3> P(n);
  for (Vec3& p : P) p = snap_to_sphere(Vec3(g(rng), g(rng), g(rng)));
  return P;
}

RbfField random_field(size_t nc, double radius, double amp, std::mt19937_64& rng) {
  const std::vector<Vec3> c = random_on_sphere(nc, rng);
  std::vector<Vec3> d(nc);
  std::uniform_real_distribution<double> u(-amp, amp);
  for (Vec3& v : d) v = Vec3(u(rng), u(rng), u(rng));
  RbfField f;
  f.radius = radius;
  rbf_fit(c, d, f);
  return f;
}

}  // namespace

TEST(RbfBasis, ValuesSupportAndSmoothness) {
  EXPECT_EQ(rbf_phi(0.0), 1.0);
  EXPECT_NEAR(rbf_phi(1e-9), 1.0, 1e-15);
  EXPECT_NEAR(rbf_phi(1.0 - 1e-12), 0.0, 1e-13);  // the terms cancel: absolute rounding ~1e-14
  EXPECT_EQ(rbf_phi(1.0), 0.0);
  EXPECT_EQ(rbf_phi(1.5), 0.0);
  EXPECT_EQ(rbf_phi(1e6), 0.0);
  // C2 at the support boundary: phi, phi', phi'' vanish at 1, so phi(1 - h) = O(h^3).
  for (double h : {1e-2, 1e-3})
    EXPECT_LT(std::abs(rbf_phi(1.0 - h)), 20.0 * h * h * h) << h;
  // Decreasing on [0, 1], values in [0, 1], and no jump anywhere (up to the cancellation rounding).
  double prev = rbf_phi(0.0);
  for (int i = 1; i <= 10000; ++i) {
    const double v = rbf_phi(i / 10000.0);
    EXPECT_LE(v, prev + 1e-13) << i;
    EXPECT_GE(v, -1e-13);
    EXPECT_LT(prev - v, 1e-3) << i;
    prev = v;
  }
  // phi''(0) = -60 (the log term does not blow up the curvature).
  const double h = 1e-4;
  EXPECT_NEAR((rbf_phi(h) - 1.0) / (h * h), -30.0, 0.1);
}

TEST(RbfFit, InterpolatesAndSatisfiesSideConditions) {
  std::mt19937_64 rng(11);
  for (size_t nc : {1u, 3u, 4u, 7u, 50u}) {
    const std::vector<Vec3> c = random_on_sphere(nc, rng);
    std::vector<Vec3> d(nc);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    for (Vec3& v : d) v = Vec3(u(rng), u(rng), u(rng));
    for (double r : {0.5, 1.5, 3.0}) {
      RbfField f;
      f.radius = r;
      rbf_fit(c, d, f);
      Vec3 sum = Vec3::Zero();
      Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
      for (size_t i = 0; i < nc; ++i) {
        EXPECT_LT((rbf_eval(f, c[i]) - d[i]).norm(), 1e-12) << nc << " " << r;  // eq. (3)
        sum += f.alpha[i];
        moment += f.alpha[i] * c[i].transpose();
      }
      EXPECT_LT(sum.norm(), 1e-12);  // eq. (4), q = 1
      if (nc >= 4) {
        EXPECT_LT(moment.norm(), 1e-12);  // eq. (4), q = x, y, z
      } else {
        EXPECT_EQ(f.A.norm(), 0.0);  // constant polynomial below 4 controls
      }
      EXPECT_EQ(f.linear, nc >= 4);
    }
  }
}

TEST(RbfFit, CoincidentControlsAreRefused) {
  const std::vector<Vec3> c = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0)};
  const std::vector<Vec3> d = {Vec3(0, 0, 0.1), Vec3(0, 0, 0), Vec3(0, 0, -0.1)};
  RbfField f;
  EXPECT_THROW(rbf_fit(c, d, f), SingularFit);
}

TEST(RbfEval, CullingAddsExactlyTheSameTerms) {
  std::mt19937_64 rng(5);
  for (double r : {0.2, 0.7, 2.5}) {
    const RbfField f = random_field(50, r, 0.05, rng);
    const std::vector<Vec3> P = random_on_sphere(20000, rng);
    for (const Vec3& p : P) {
      Vec3 s = f.a0 + f.A * p;
      for (size_t i = 0; i < f.centers.size(); ++i) {
        const double d2 = (p - f.centers[i]).squaredNorm();
        if (d2 < r * r) s += rbf_phi(std::sqrt(d2) * (1.0 / r)) * f.alpha[i];
      }
      const Vec3 e = rbf_eval(f, p);
      ASSERT_TRUE(e[0] == s[0] && e[1] == s[1] && e[2] == s[2]) << r;
    }
    if (r < 1.0) {  // culling removes some
      EXPECT_LT(f.cell_centers.size(), 50u * (f.grid * f.grid * f.grid + 1));
    }
  }
}

TEST(RbfDisplace, SerialEqualsParallelBitwise) {
  std::mt19937_64 rng(9);
  for (size_t nc : {7u, 50u}) {
    const RbfField f = random_field(nc, 1.0, 0.02, rng);
    const std::vector<Vec3> P = random_on_sphere(300000, rng);
    std::vector<Vec3> a, b;
    const double ma = rbf_displace(f, P, a, Exec{true, 0});
    const double mb = rbf_displace(f, P, b, Exec{false, 0});
    ASSERT_EQ(a.size(), P.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(ma, mb);
    EXPECT_GT(ma, 0.0);
    for (size_t j = 0; j < a.size(); j += 997) EXPECT_LT(std::abs(a[j].norm() - 1.0), 1e-15);
  }
}

TEST(Kabsch, RecoversAKnownRotation) {
  std::mt19937_64 rng(3);
  for (size_t n : {2u, 3u, 7u}) {
    const Eigen::Matrix3d R = warp_test::random_rotation(rng);
    const std::vector<Vec3> from = random_on_sphere(n, rng);
    std::vector<Vec3> to;
    for (const Vec3& p : from) to.push_back(R * p);
    const Eigen::Matrix3d K = kabsch_rotation(from, to);
    EXPECT_LT((K - R).norm(), 1e-12) << n;
    EXPECT_NEAR(K.determinant(), 1.0, 1e-12);
  }
}

TEST(Kabsch, AlignEmbeddingsKeepsValidityAndMatchesFeatures) {
  std::mt19937_64 rng(4);
  const TriMesh a = warp_test::icosphere(3), b = warp_test::icosphere(2);
  const Eigen::Matrix3d R = warp_test::random_rotation(rng);
  std::vector<Vec3> Sa = warp_test::embed(a, Vec3(1, 1, 1), R), Sb = warp_test::embed(b, Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  // Pairs: target vertices and the source vertex that R sends nearest to them.
  std::vector<FeaturePair> pairs;
  for (int32_t t : {0, 5, 17, 40, 77}) pairs.push_back({"f", warp_test::nearest(Sa, R * Sb[t]), t});
  const AlignReport rep = align_embeddings(Sa, a.F, Sb, pairs, 0.6, Exec{});
  ASSERT_TRUE(rep.applied) << rep.note;
  EXPECT_LT(rep.moebius.norm(), 1e-6);  // a pure rotation: the fit finds no zoom
  EXPECT_LT(rep.rms_after, rep.rms_before);
  EXPECT_LT(rep.rms_after, 1e-12);  // level-2 vertices are level-3 vertices: the match is exact
  EXPECT_TRUE(validate_sphere_embedding(Sa, a.F, Exec{}).ok());
  EXPECT_LT((rep.rotation - R.transpose()).norm(), 1e-12);

  std::vector<FeaturePair> one = {pairs[0]};
  const AlignReport skip = align_embeddings(Sa, a.F, Sb, one, 0.6, Exec{});
  EXPECT_FALSE(skip.applied);
  EXPECT_NE(skip.note.find("fewer than 2"), std::string::npos);
}

TEST(Moebius, MapStaysOnTheSphereFixesItsAxisAndZooms) {
  std::mt19937_64 rng(5);
  const Vec3 a(0.2, -0.3, 0.4);
  const Vec3 u = a.normalized();
  EXPECT_LT((moebius_map(a, u) - u).norm(), 1e-15);
  EXPECT_LT((moebius_map(a, -u) + u).norm(), 1e-15);
  for (const Vec3& x : random_on_sphere(100, rng)) {
    EXPECT_NEAR(moebius_map(a, x).norm(), 1.0, 1e-14);
    EXPECT_EQ(moebius_map(Vec3::Zero(), x), x);
  }
  // Near u, distances grow by (1 + |a|) / (1 - |a|).
  const Vec3 t = u.cross(Vec3(1, 0, 0)).normalized(), x = (u + 1e-6 * t).normalized();
  const double zoom = (moebius_map(a, x) - u).norm() / (x - u).norm();
  EXPECT_NEAR(zoom, (1 + a.norm()) / (1 - a.norm()), 1e-4);
}

TEST(Moebius, FitRecoversAKnownConformalMap) {
  std::mt19937_64 rng(6);
  const Eigen::Matrix3d R = warp_test::random_rotation(rng);
  const Vec3 a(-0.25, 0.1, 0.3);
  const std::vector<Vec3> from = random_on_sphere(7, rng);
  std::vector<Vec3> to;
  for (const Vec3& p : from) to.push_back(R * moebius_map(a, p));
  const Vec3 fit = fit_moebius(from, to, 0.6);
  double worst = 0.0;
  for (size_t i = 0; i < from.size(); ++i) {
    std::vector<Vec3> m;
    for (const Vec3& p : from) m.push_back(moebius_map(fit, p));
    worst = std::max(worst, (kabsch_rotation(m, to) * m[i] - to[i]).norm());
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT((fit - a).norm(), 1e-3);
  // A bound below the true |a| keeps the fit inside it.
  EXPECT_LE(fit_moebius(from, to, 0.2).norm(), 0.2);
}

TEST(Moebius, AlignEmbeddingsZoomsAClusterAndStaysValid) {
  // Target features spread, source features clustered around +z: the fit zooms in there.
  const TriMesh m = warp_test::icosphere(3);
  std::vector<Vec3> Ss = warp_test::embed(m, Vec3(1, 1, 1), Eigen::Matrix3d::Identity()), St = Ss;
  const Vec3 a(0, 0, 0.5);
  for (Vec3& p : St) p = snap_to_sphere(moebius_map(a, p));
  std::vector<FeaturePair> pairs;
  for (int32_t v : {0, 3, 9, 20, 33, 101, 300}) pairs.push_back({"f", v, v});
  const AlignReport rep = align_embeddings(Ss, m.F, St, pairs, 0.6, Exec{});
  ASSERT_TRUE(rep.applied) << rep.note;
  EXPECT_NEAR(rep.zoom, 3.0, 1e-3);
  EXPECT_LT(rep.rms_after, 1e-6);
  EXPECT_TRUE(validate_sphere_embedding(Ss, m.F, Exec{}).ok());
  std::vector<Vec3> S0 = warp_test::embed(m, Vec3(1, 1, 1), Eigen::Matrix3d::Identity());
  const AlignReport rot = align_embeddings(S0, m.F, St, pairs, 0.0, Exec{});  // rotation only
  EXPECT_EQ(rot.zoom, 1.0);
  EXPECT_GT(rot.rms_after, 100 * rep.rms_after);
}
