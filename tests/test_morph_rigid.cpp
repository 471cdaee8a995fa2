// The as-rigid-as-possible interpolation (engine/morph/rigid_path.hpp): ends reproduced, a rigid motion
// interpolated as that motion, a 180-degree twist turning one way, a bent bar keeping its volume where eq.
// (7) loses it, slivers survived, sheared faces unfolded, serial = parallel, the same bits for any thread
// count; and CHOLMOD's OpenMP regions run inline (engine/morph/sparse_cholesky.cpp).
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include "engine/check/surface_defects.hpp"
#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/topology.hpp"
#include "engine/morph/frame_path.hpp"
#include "engine/morph/interpolate.hpp"
#include "engine/morph/rigidity.hpp"
#include "engine/morph/rigid_path.hpp"
#include "engine/morph/sparse_cholesky.hpp"

using namespace mm;

extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags);

namespace {

const Exec kSerial{true, 0}, kParallel{false, 0};

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

double volume(const std::vector<Vec3>& V, const std::vector<Tri>& F) { return signed_volume(TriMesh{V, F}); }

// An ellipsoid with semi-axes (4, 0.5, 0.5): a bar along x.
TriMesh bar() {
  TriMesh m = make_icosphere(4);
  for (Vec3& p : m.V) p = Vec3(4.0 * p.x(), 0.5 * p.y(), 0.5 * p.z());
  return m;
}

// The twist about x at x: 0 at x = -4 up to turns * 180 degrees at x = 4.
double twist_angle(double x, double turns) { return turns * std::numbers::pi * (x + 4.0) / 8.0; }

Vec3 twist(const Vec3& p, double turns) {
  const double a = twist_angle(p.x(), turns);
  return Vec3(p.x(), std::cos(a) * p.y() - std::sin(a) * p.z(), std::sin(a) * p.y() + std::cos(a) * p.z());
}

// The bar bent about z by `angle` along its length into an arc of a circle (its axis keeps its length).
std::vector<Vec3> bent_bar(const std::vector<Vec3>& V, double angle) {
  const double R = 8.0 / angle;
  std::vector<Vec3> out;
  for (const Vec3& p : V) {
    const double a = angle * p.x() / 8.0;
    out.push_back(Vec3((R - p.y()) * std::sin(a), R - (R - p.y()) * std::cos(a), p.z()));
  }
  return out;
}

// A smooth non-rigid change of a shape: bent, sheared and stretched.
std::vector<Vec3> bend(const std::vector<Vec3>& V) {
  std::vector<Vec3> out;
  for (const Vec3& p : V) out.push_back(Vec3(p.x() + 0.3 * std::sin(2 * p.y()), 1.5 * p.y(), p.z() + 0.2 * p.x() * p.x()));
  return out;
}

const std::vector<double> kNine = {0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0};

}  // namespace

TEST(RigidPath, SolveReproducesBothEndsAndFramesReturnThemBitwise) {
  const TriMesh a = make_shape("u-capsule", 8);
  const std::vector<Vec3> b = bend(a.V);
  const RigidPath path(a.V, b, a.F, kParallel);
  std::vector<std::vector<Vec3>> X;
  path.solve({0.0, 1.0}, X);
  const double diag = std::max(bbox_diagonal(a.V), bbox_diagonal(b));
  EXPECT_LT(max_distance(X[0], a.V), 1e-9 * diag);
  EXPECT_LT(max_distance(X[1], b), 1e-9 * diag);
  path.frames({0.0, 1.0}, X);
  EXPECT_EQ(X[0], a.V);
  EXPECT_EQ(X[1], b);
}

TEST(RigidPath, RigidMotionIsInterpolatedAsThatRotationWithConstantVolume) {
  TriMesh a = make_icosphere(3);
  for (Vec3& p : a.V) p = Vec3(2.0 * p.x(), p.y(), 0.5 * p.z());
  const Vec3 axis = Vec3(1, 2, 3).normalized(), move(3, -1, 2);
  const double angle = 150.0 * std::numbers::pi / 180.0;
  std::vector<Vec3> b;
  for (const Vec3& p : a.V) b.push_back(Eigen::AngleAxisd(angle, axis) * p + move);
  const RigidPath path(a.V, b, a.F, kParallel);
  std::vector<std::vector<Vec3>> X;
  path.solve(kNine, X);
  const double v0 = volume(a.V, a.F);
  for (size_t k = 0; k < kNine.size(); ++k) {
    const double t = kNine[k];
    std::vector<Vec3> expect;  // the centre of a symmetric shape moves on the straight line
    for (const Vec3& p : a.V) expect.push_back(Eigen::AngleAxisd(t * angle, axis) * p + t * move);
    EXPECT_LT(max_distance(X[k], expect), 1e-9 * bbox_diagonal(a.V)) << "t = " << t;
    EXPECT_NEAR(volume(X[k], a.F) / v0, 1.0, 1e-6) << "t = " << t;
  }
}

TEST(RigidPath, BarTwistedBy180And270DegreesTurnsOneWayWithNoFaceSpinningBy2Pi) {
  const TriMesh a = bar();
  for (double turns : {1.0, 1.5}) {  // beyond 180 degrees the principal rotations turn back: unwound
    std::vector<Vec3> b;
    for (const Vec3& p : a.V) b.push_back(twist(p, turns));
    const RigidPath path(a.V, b, a.F, kParallel);
    EXPECT_LE(path.report().max_angle, turns * std::numbers::pi + 0.05) << turns;
    std::vector<std::vector<Vec3>> X;
    path.solve({0.5}, X);
    // Half way, every cross-section has turned by about half its final twist, the same way everywhere
    // (a face that spun by 2 pi, or a part that went the other way round, would be off by 90 degrees).
    for (size_t i = 0; i < a.V.size(); ++i) {
      const Vec3 &p = a.V[i], &q = X[0][i];
      if (std::hypot(p.y(), p.z()) < 0.2) continue;  // too near the axis to read an angle
      const double turned = std::atan2(p.y() * q.z() - p.z() * q.y(), p.y() * q.y() + p.z() * q.z());
      ASSERT_NEAR(turned, 0.5 * twist_angle(p.x(), turns), 0.25) << "vertex " << i << " at x = " << p.x() << ", " << turns;
    }
    EXPECT_NEAR(volume(X[0], a.F) / volume(a.V, a.F), 1.0, 0.02) << turns;
  }
}

TEST(RigidPath, SerialAndParallelAndBatchedFramesAreBitwiseEqual) {
  const TriMesh a = make_irregular(make_shape("u-capsule", 10), 7);
  const std::vector<Vec3> b = bend(a.V);
  const RigidPath serial(a.V, b, a.F, kSerial), parallel(a.V, b, a.F, kParallel);
  std::vector<std::vector<Vec3>> batch;
  parallel.frames(kNine, batch);
  for (size_t k = 0; k < kNine.size(); ++k) {
    std::vector<std::vector<Vec3>> one;
    serial.frames({kNine[k]}, one);
    EXPECT_EQ(one[0], batch[k]) << "t = " << kNine[k];
  }
}

TEST(RigidPath, FramePathOnBothPathsGivesTheSameBits) {
  const TriMesh a = make_shape("u-capsule", 8);
  std::vector<Vec3> b = bend(a.V);
  for (Vec3& p : b) p = 2.0 * p + Vec3(1, 2, 3);
  const PosePath pose = make_pose_path(pca_pose(a.V, a.F), pca_pose(b, a.F), {}, {});
  const FramePath serial(a.V, b, a.F, Interpolation::Rigid, pose, kSerial),
      parallel(a.V, b, a.F, Interpolation::Rigid, pose, kParallel);
  std::vector<std::vector<Vec3>> batch;
  parallel.frames(kNine, batch);
  EXPECT_EQ(batch.front(), a.V);
  EXPECT_EQ(batch.back(), b);
  for (size_t k = 0; k < kNine.size(); ++k) {
    std::vector<Vec3> one;
    serial.frame(kNine[k], one);
    EXPECT_EQ(one, batch[k]) << "t = " << kNine[k];
  }
}

// The frames interpolated from the Chebyshev nodes against the least-squares solve at each frame's own t,
// on a bent, sheared, stretched shape and on a bar twisted by 270 degrees (angles up to 1.5 pi).
TEST(RigidPath, FramesFromTheNodesAreTheDirectSolvesWithin1e10OfTheDiagonal) {
  const TriMesh capsule = make_irregular(make_shape("u-capsule", 10), 5), rod = bar();
  std::vector<Vec3> twisted;
  for (const Vec3& p : rod.V) twisted.push_back(twist(p, 1.5));
  const std::vector<double> t = {0.01, 0.125, 0.3, 0.5, 0.61, 0.875, 0.999};
  for (const auto& [a, b] : {std::make_pair(capsule, bend(capsule.V)), std::make_pair(rod, twisted)}) {
    const RigidPath path(a.V, b, a.F, kParallel);
    ASSERT_GT(path.report().nodes, 2);
    std::vector<std::vector<Vec3>> X, S;
    path.frames(t, X);
    path.solve(t, S);
    const double diag = std::max(bbox_diagonal(a.V), bbox_diagonal(b));
    for (size_t k = 0; k < t.size(); ++k) EXPECT_LT(max_distance(X[k], S[k]), 1e-10 * diag) << "t = " << t[k];
  }
}

// The node count is the least N >= 2 whose error bound (header) is at most 1e-12, recomputed here from
// the factorials; beyond max_nodes the path has none, and its frames are the direct solves, bitwise.
TEST(RigidPath, NodeCountIsTheLeastThatMeetsTheBoundAndNoneBeyondTheCap) {
  auto bound = [](double theta, int N) {
    const double w = theta / 2.0;
    return 2.0 * std::pow(w / 2.0, N) * (w + N + 1.0) / std::tgamma(N + 2.0);
  };
  int32_t last = 0;
  for (double theta = 0.0; theta < 20.8; theta += 0.05) {
    const int32_t N = RigidPath::node_count(theta, 32);
    ASSERT_GE(N, 2) << theta;
    EXPECT_LE(bound(theta, N), 1e-12 * (1 + 1e-9)) << theta;
    if (N > 2) {
      EXPECT_GT(bound(theta, N - 1), 1e-12) << theta;
    }
    EXPECT_GE(N, last) << theta;
    last = N;
  }
  EXPECT_EQ(RigidPath::node_count(21.0, 32), 0);
  EXPECT_EQ(RigidPath::node_count(std::numbers::pi, 13), 0);
  const TriMesh a = make_shape("u-capsule", 8);
  const std::vector<Vec3> b = bend(a.V);
  RigidOptions none;
  none.max_nodes = 0;
  const RigidPath path(a.V, b, a.F, kParallel, none);
  EXPECT_EQ(path.report().nodes, 0);
  std::vector<std::vector<Vec3>> X, S;
  path.frames({0.25, 0.5}, X);
  path.solve({0.25, 0.5}, S);
  EXPECT_EQ(X, S);
}

TEST(RigidPath, ZeroAreaAndNeedleFacesDoNotMakeTheSolveFail) {
  TriMesh a = make_icosphere(3);
  std::vector<Vec3> b = bend(a.V);
  // Faces of zero area at t = 0 (a vertex moved onto its neighbour), a needle at t = 0 (a vertex 1e-12
  // from the opposite edge), and faces of zero area at t = 1.
  const Tri f = a.F[100];
  const Vec3 mid = 0.5 * (a.V[f[1]] + a.V[f[2]]);
  a.V[f[0]] = mid + 1e-12 * (a.V[f[0]] - mid).normalized();
  a.V[a.F[0][0]] = a.V[a.F[0][1]];
  b[a.F[200][0]] = b[a.F[200][1]];
  const RigidPath path(a.V, b, a.F, kParallel);
  EXPECT_GE(path.report().weightless_faces, 4);
  EXPECT_GE(path.report().capped_faces, 5);
  std::vector<std::vector<Vec3>> X;
  path.solve(kNine, X);
  for (const auto& V : X)
    for (const Vec3& p : V) ASSERT_TRUE(p.allFinite());
  const double diag = bbox_diagonal(a.V);
  EXPECT_LT(max_distance(X.front(), a.V), 1e-9 * diag);
  EXPECT_LT(max_distance(X.back(), b), 1e-9 * diag);
}

TEST(RigidPath, BarBentBy270DegreesKeepsItsVolumeAndRigidityWhereLinearLosesThem) {
  const TriMesh a = bar();
  const std::vector<Vec3> b = bent_bar(a.V, 1.5 * std::numbers::pi);
  const RigidPath path(a.V, b, a.F, kParallel);
  std::vector<std::vector<Vec3>> X;
  path.frames(kNine, X);
  const double ends = std::min(volume(a.V, a.F), volume(b, a.F));
  for (size_t k = 1; k + 1 < kNine.size(); ++k) {
    std::vector<Vec3> L;
    interpolate(a.V, b, kNine[k], L);
    const double rigid = volume(X[k], a.F) / ends, linear = volume(L, a.F) / ends;
    EXPECT_GT(rigid, 0.97) << "t = " << kNine[k];
    EXPECT_LT(std::abs(rigid - 1.0), std::abs(linear - 1.0)) << "t = " << kNine[k];
    EXPECT_LT(rigidity_error(a.V, X[k], a.F, kParallel).mean, rigidity_error(a.V, L, a.F, kParallel).mean)
        << "t = " << kNine[k];
    EXPECT_EQ(count_self_intersections(X[k], a.F, kParallel), 0) << "t = " << kNine[k];
    EXPECT_EQ(count_folded_edges(X[k], a.F, kParallel), 0) << "t = " << kNine[k];
  }
}

TEST(RigidPath, FramesAreTheSameBitsOnOneTwoAndAllThreads) {
  const TriMesh a = make_irregular(make_shape("u-capsule", 10), 3);
  const std::vector<Vec3> b = bend(a.V);
  const PosePath pose = make_pose_path(pca_pose(a.V, a.F), pca_pose(b, a.F), {}, {});
  auto run = [&](int threads) {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    const FramePath path(a.V, b, a.F, Interpolation::Rigid, pose, kParallel);
    std::vector<std::vector<Vec3>> out(kNine.size());
    sample_frames(path, static_cast<int32_t>(kNine.size()), kParallel,
                  [&](int32_t i, const std::vector<Vec3>& V) { out[i] = V; });
    return out;
  };
  const auto one = run(1), two = run(2), all = run(0);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, all);
}

// A sphere turned by 90 degrees whose rings about an axis are also swirled back and forth by up to
// 0.6 radians, ten edge lengths a wave (the way a correspondence between two different shapes shears
// faces): the faces between the rings are sheared, and their own polar rotations turn in their planes
// away from their neighbours'. The rotations of the mean gradients keep every middle frame unfolded;
// each face's own rotation (rings = 0) folds some, which shows that the test bites.
TEST(RigidPath, FacesShearedInTheirOwnPlanesDoNotFoldTheMiddleFrames) {
  const TriMesh a = make_icosphere(4);
  const double edge = (a.V[a.F[0][0]] - a.V[a.F[0][1]]).norm();
  const Eigen::AngleAxisd turn(std::numbers::pi / 2, Vec3(0.3, 1.0, 0.2).normalized());
  const Vec3 c = Vec3(0.2, 0.3, 1.0).normalized();
  std::vector<Vec3> b;
  for (const Vec3& p : a.V) {
    const double d = std::acos(std::clamp(p.normalized().dot(c), -1.0, 1.0));
    b.push_back(turn * (Eigen::AngleAxisd(0.6 * std::sin(2 * std::numbers::pi * d / (10 * edge)), c) * p));
  }
  ASSERT_EQ(count_folded_edges(b, a.F, kParallel), 0);
  // Folded edges and self-intersecting pairs, summed over the middle frames.
  auto middle_defects = [&](const RigidOptions& opt) {
    const RigidPath path(a.V, b, a.F, kParallel, opt);
    std::vector<std::vector<Vec3>> X;
    path.frames(kNine, X);
    std::pair<int64_t, int64_t> sum{0, 0};
    for (size_t k = 1; k + 1 < kNine.size(); ++k) {
      sum.first += count_folded_edges(X[k], a.F, kParallel);
      sum.second += count_self_intersections(X[k], a.F, kParallel);
    }
    return sum;
  };
  EXPECT_EQ(middle_defects(RigidOptions{}), std::make_pair(int64_t{0}, int64_t{0}));
  RigidOptions own;
  own.rings = 0;
  EXPECT_GT(middle_defects(own).first, 0);
}

// The GOMP_parallel that CHOLMOD's OpenMP regions bind to (the first in the global lookup) is
// sparse_cholesky.cpp's, not libgomp's, and it runs a region's body once, on the calling thread, whatever
// the number of threads asked. If the executable did not export it, libgomp's would come first.
TEST(SparseCholesky, OpenMpRegionsBindToTheInlineRunnerAndRunOnceOnTheCallingThread) {
  using Runner = void (*)(void (*)(void*), void*, unsigned, unsigned);
  const auto bound = reinterpret_cast<Runner>(dlsym(RTLD_DEFAULT, "GOMP_parallel"));
  ASSERT_NE(bound, nullptr);
  EXPECT_EQ(bound, &GOMP_parallel);
  struct Calls {
    int count = 0;
    std::thread::id on;
  } calls;
  bound([](void* d) {
    auto& c = *static_cast<Calls*>(d);
    ++c.count;
    c.on = std::this_thread::get_id();
  }, &calls, 4, 0);
  EXPECT_EQ(calls.count, 1);
  EXPECT_EQ(calls.on, std::this_thread::get_id());
}

// CHOLMOD's dense supernode blocks go through the serial OpenBLAS, whose buffers are shared and unlocked
// (built without USE_LOCKING): two factorizations at once, as a batch's concurrent morphs run them, gave
// "not positive definite" in 2 of 60 batches of tests/data/batch. Factorizations from several threads at
// once must each give the factor of one alone, bitwise.
TEST(SparseCholesky, FactorizationsOnSeveralThreadsAtOnceGiveTheFactorOfOneAlone) {
  constexpr int32_t side = 90, n = side * side;  // a grid Laplacian plus the identity: supernodes of dozens of columns
  std::vector<Eigen::Triplet<double>> t;
  for (int32_t y = 0; y < side; ++y)
    for (int32_t x = 0; x < side; ++x) {
      const int32_t i = y * side + x;
      t.emplace_back(i, i, 5.0 + 0.001 * (i % 7));
      if (x > 0) t.emplace_back(i, i - 1, -1.0);
      if (y > 0) t.emplace_back(i, i - side, -1.0);
    }
  Eigen::SparseMatrix<double> lower(n, n);
  lower.setFromTriplets(t.begin(), t.end());
  auto solved = [&] {
    const SparseCholesky f(lower);
    std::vector<double> Y(n);
    for (int32_t i = 0; i < n; ++i) Y[f.position(i)] = std::sin(0.1 * i);
    f.solve_in_place(Y.data(), 1);
    return Y;
  };
  const std::vector<double> alone = solved();
  std::atomic<int> wrong{0}, failed{0};
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([&] {
      for (int r = 0; r < 15; ++r) try {
          if (solved() != alone) ++wrong;
        } catch (const Error&) {
          ++failed;
        }
    });
  for (std::thread& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(failed.load(), 0);
}
