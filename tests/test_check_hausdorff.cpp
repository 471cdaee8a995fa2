// Closest point and Hausdorff distance: exact point-triangle distance, BVH == brute force bitwise
// (including far-from-origin meshes where float rounding matters), distance to itself is zero, to a
// translated copy it never exceeds the translation and equals it for a cube moved along a face normal,
// serial == parallel bitwise, scale invariance of the relative distance.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/check/closest_point.hpp"
#include "engine/check/hausdorff.hpp"
#include "engine/core/error.hpp"
#include "engine/gen/subdivide.hpp"
#include "tests/check_util.hpp"

using namespace mm;

namespace {
// Subdivided cube projected to a sphere of radius r around c, each vertex jittered radially.
TriMesh bumpy_sphere(int levels, double r, const Vec3& c, double jitter, uint64_t seed) {
  TriMesh m = mm::test::cube();
  for (int i = 0; i < levels; ++i) m = subdivide_midpoint(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (Vec3& p : m.V) p = c + r * (1.0 + u(rng)) * p.normalized();
  return m;
}

ClosestHit brute_force(const TriMesh& m, const Vec3& p) {
  ClosestHit best;
  for (int32_t f = 0; f < m.num_faces(); ++f) {
    const Tri& t = m.F[f];
    const double d2 = point_triangle_distance2(p, m.V[t[0]], m.V[t[1]], m.V[t[2]]);
    if (best.face < 0 || d2 < best.distance2) best.distance2 = d2, best.face = f;
  }
  return best;
}
}  // namespace

TEST(ClosestPoint, PointTriangleIsTheMinimumOverTheTriangle) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 300; ++round) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Vec3 p = 2.0 * Vec3(u(rng), u(rng), u(rng));
    Vec3 x;
    const double d2 = point_triangle_distance2(p, a, b, c, &x);
    EXPECT_EQ(d2, (x - p).squaredNorm());
    // x lies in the triangle: its barycentric coordinates are in [0, 1].
    const Vec3 n = (b - a).cross(c - a);
    const double wa = (c - b).cross(x - b).dot(n) / n.squaredNorm();
    const double wb = (a - c).cross(x - c).dot(n) / n.squaredNorm();
    EXPECT_GE(wa, -1e-9);
    EXPECT_GE(wb, -1e-9);
    EXPECT_LE(wa + wb, 1 + 1e-9);
    EXPECT_LT(std::abs((x - a).dot(n)), 1e-9 * std::sqrt(n.squaredNorm()));
    // No point of a barycentric grid is closer.
    const int k = 24;
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) {
        const Vec3 q = a + (double(i) / k) * (b - a) + (double(j) / k) * (c - a);
        EXPECT_GE((q - p).squaredNorm(), d2 - 1e-12);
      }
  }
}

TEST(ClosestPoint, DegenerateTrianglesGiveFiniteDistances) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), m(1, 0, 0), p(1, 1, 0);
  EXPECT_DOUBLE_EQ(point_triangle_distance2(p, a, b, m), 1.0);   // collinear
  EXPECT_DOUBLE_EQ(point_triangle_distance2(p, a, a, a), 2.0);   // a point
  EXPECT_DOUBLE_EQ(point_triangle_distance2(Vec3(3, 0, 0), a, b, b), 1.0);
}

TEST(ClosestPoint, BvhEqualsBruteForceBitwise) {
  // Far from the origin and small, so that float rounding of the query and the boxes matters.
  for (const Vec3& center : {Vec3(0, 0, 0), Vec3(1000.1, -2000.3, 517.7)}) {
    const TriMesh m = bumpy_sphere(3, 0.01, center, 0.2, 11);
    const ClosestPointBvh bvh(m.V, m.F);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.03, 0.03);
    for (int i = 0; i < 3000; ++i) {
      // Half of the queries exactly on vertices or very close to the surface.
      Vec3 p = center + Vec3(u(rng), u(rng), u(rng));
      if (i % 2) p = m.V[i % m.V.size()] + 1e-9 * Vec3(u(rng), u(rng), u(rng)) * (i % 4 == 1 ? 0.0 : 1.0);
      const ClosestHit got = bvh.closest(p), want = brute_force(m, p);
      ASSERT_EQ(got.distance2, want.distance2) << "query " << i;
      ASSERT_EQ(got.face, want.face) << "query " << i;
      // A bound prunes the search only: exact, loose, or too small (then searched again), same hit.
      const double d = std::sqrt(want.distance2);
      for (double bound : {d, 2 * d + 1e-12, 0.5 * d, 0.0}) {
        const ClosestHit b = bvh.closest(p, bound);
        ASSERT_EQ(b.distance2, want.distance2) << "query " << i << " bound " << bound;
        ASSERT_EQ(b.face, want.face) << "query " << i << " bound " << bound;
      }
    }
  }
}

TEST(Hausdorff, DistanceToItselfIsZero) {
  const TriMesh m = bumpy_sphere(3, 1.0, Vec3(0.3, 0.2, 0.1), 0.1, 2);
  HausdorffOptions opt;
  opt.samples = 20000;
  const HausdorffDistance h = hausdorff(m, m, opt, Exec{});
  EXPECT_LE(h.max, 1e-14);
  EXPECT_EQ(h.a_to_b.points, opt.samples + m.num_vertices());
  EXPECT_EQ(hausdorff_one_sided(m, m, opt, Exec{}).max, h.a_to_b.max);
}

TEST(Hausdorff, VerticesLeftOutOnEitherSide) {
  const TriMesh A = bumpy_sphere(3, 1.0, Vec3::Zero(), 0.1, 3);
  TriMesh B = bumpy_sphere(2, 1.0, Vec3::Zero(), 0.1, 5);
  B.V[7] *= 1.5;  // a spike on B: its tip is a vertex of B, where b_to_a peaks
  HausdorffOptions opt;
  opt.samples = 5000;
  const HausdorffDistance all = hausdorff(A, B, opt, Exec{});
  opt.b_on_a = true;  // not true of this B: only what the flag changes is tested
  const HausdorffDistance some = hausdorff(A, B, opt, Exec{});
  EXPECT_EQ(some.a_to_b.points, opt.samples + A.num_vertices());
  EXPECT_EQ(some.b_to_a.points, opt.samples);
  EXPECT_EQ(some.a_to_b.max, all.a_to_b.max);
  EXPECT_LT(some.b_to_a.max, all.b_to_a.max);  // the tip is only approached by area samples
  EXPECT_EQ(all.b_to_a.worst, B.V[7]);
}

TEST(Hausdorff, CubeMovedAlongANormalIsTheShift) {
  // Points on the face x = -1 of A are at distance delta from B (up to the rounding of the sample
  // positions); no point is farther.
  const double delta = 0.125;
  TriMesh A = mm::test::cube();
  for (int i = 0; i < 2; ++i) A = subdivide_midpoint(A);
  TriMesh B = A;
  for (Vec3& p : B.V) p[0] += delta;
  HausdorffOptions opt;
  opt.samples = 5000;
  const HausdorffDistance h = hausdorff(A, B, opt, Exec{});
  EXPECT_NEAR(h.a_to_b.max, delta, 1e-15);
  EXPECT_NEAR(h.b_to_a.max, delta, 1e-15);
  EXPECT_GT(h.mean, 0.0);
  EXPECT_LT(h.mean, delta);
  EXPECT_NEAR(hausdorff_relative(A, B, opt, Exec{}), delta / std::sqrt(12.0), 1e-15);
}

TEST(Hausdorff, NeverExceedsATranslation) {
  const TriMesh A = bumpy_sphere(3, 1.0, Vec3::Zero(), 0.15, 4);
  const Vec3 t(0.031, -0.017, 0.042);
  TriMesh B = A;
  for (Vec3& p : B.V) p += t;
  HausdorffOptions opt;
  opt.samples = 20000;
  const HausdorffDistance h = hausdorff(A, B, opt, Exec{});
  EXPECT_LE(h.max, t.norm() * (1 + 1e-12));
  EXPECT_GT(h.max, 0.3 * t.norm());  // a bumpy surface cannot absorb the shift everywhere
}

TEST(Hausdorff, SerialEqualsParallelBitwise) {
  const TriMesh A = bumpy_sphere(4, 1.0, Vec3::Zero(), 0.05, 7);
  const TriMesh B = bumpy_sphere(3, 1.02, Vec3(0.01, 0, 0), 0.08, 8);
  HausdorffOptions opt;
  opt.samples = 30000;
  opt.seed = 99;
  Exec serial{true, 0}, two{false, 2}, one{false, 1};
  const HausdorffDistance s = hausdorff(A, B, opt, serial);
  for (const Exec& e : {two, one, Exec{}}) {
    const HausdorffDistance p = hausdorff(A, B, opt, e);
    EXPECT_EQ(s.max, p.max);
    EXPECT_EQ(s.mean, p.mean);
    EXPECT_EQ(s.a_to_b.worst, p.a_to_b.worst);
    EXPECT_EQ(s.b_to_a.mean, p.b_to_a.mean);
  }
  EXPECT_GT(s.max, 0.0);
}

TEST(Hausdorff, RelativeIsScaleInvariant) {
  TriMesh A = bumpy_sphere(3, 1.0, Vec3(0.5, 0, 0), 0.05, 9);
  TriMesh B = bumpy_sphere(2, 1.0, Vec3(0.5, 0, 0), 0.05, 10);
  HausdorffOptions opt;
  opt.samples = 10000;
  const double r1 = hausdorff_relative(A, B, opt, Exec{});
  for (Vec3& p : A.V) p *= 8.0;
  for (Vec3& p : B.V) p *= 8.0;
  EXPECT_DOUBLE_EQ(hausdorff_relative(A, B, opt, Exec{}), r1);
  EXPECT_GT(r1, 0.0);
}

TEST(Hausdorff, RejectsBadInput) {
  TriMesh A = mm::test::cube(), empty;
  EXPECT_THROW(hausdorff(A, empty, HausdorffOptions{}, Exec{}), Error);
  TriMesh bad = A;
  bad.F[3][1] = 8;
  EXPECT_THROW(hausdorff(A, bad, HausdorffOptions{}, Exec{}), Error);
}
