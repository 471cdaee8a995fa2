// Exact predicates and the spherical-embedding validity check (including: the check must fail when a
// single face is flipped).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/sphere_embedding.hpp"
#include "kernels/predicates.hpp"

using namespace mm;

TEST(Predicates, SignsOfSimpleTriangles) {
  const Vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  EXPECT_EQ(orient_sphere(x, y, z), 1);
  EXPECT_EQ(orient_sphere(y, x, z), -1);
  EXPECT_EQ(orient_sphere(x, x, z), 0);
  EXPECT_EQ(orient3d(x, y, z, Vec3(0, 0, 0)), 1);
  EXPECT_EQ(orient3d(x, y, z, Vec3(1, 1, 1)), -1);
}

TEST(Predicates, NearlyDegenerateAgreesWithExact) {
  // Points on a great circle perturbed by one ulp: the filter must defer to the exact path.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int nonzero = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3 a(u(rng), u(rng), 0), b(u(rng), u(rng), 0);
    Vec3 c = 0.3 * a + 0.7 * b;
    c[2] = (i % 3 - 1) * 1e-300 * (i % 5);
    const int s = orient_sphere(a, b, c);
    EXPECT_EQ(s, orient_sphere_exact(a, b, c));
    Vec3 d = 0.5 * (a + b);
    d[2] = std::nextafter(0.0, (i % 2) ? 1.0 : -1.0) * 0.0 + ((i % 2) ? 1e-17 : -1e-17);
    EXPECT_EQ(orient3d(a, b, c, d), orient3d_exact(a, b, c, d));
    nonzero += s != 0;
  }
  EXPECT_GT(nonzero, 0);
}

TEST(Predicates, ExactDetectsTinyOrientation) {
  // det = 1e-40 exactly representable signs that a plain double determinant of this form loses.
  const Vec3 a(1.0, 1.0, 1.0), b(1.0, 1.0 + 0x1p-52, 1.0), c(1.0, 1.0, 1.0 + 0x1p-52);
  EXPECT_EQ(orient_sphere(a, b, c), 1);
  EXPECT_EQ(orient_sphere(a, c, b), -1);
}

namespace {
// Octahedron on the unit sphere, counter-clockwise from outside.
void octahedron(std::vector<Vec3>& S, std::vector<Tri>& F) {
  S = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}
}  // namespace

TEST(SphereEmbedding, OctahedronIsValid) {
  std::vector<Vec3> S;
  std::vector<Tri> F;
  octahedron(S, F);
  const SphereValidity v = validate_sphere_embedding(S, F, Exec{});
  EXPECT_TRUE(v.ok()) << v.summary();
  EXPECT_NEAR(v.degree, 1.0, 1e-12);
}

TEST(SphereEmbedding, OneFlippedFaceFails) {
  std::vector<Vec3> S;
  std::vector<Tri> F;
  octahedron(S, F);
  std::swap(F[3][0], F[3][1]);
  const SphereValidity v = validate_sphere_embedding(S, F, Exec{});
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.flipped, 1);
  EXPECT_EQ(v.first_bad_face, 3);
}

TEST(SphereEmbedding, FoldedVertexFails) {
  // Moving a vertex across its neighbours' great circles flips its faces.
  std::vector<Vec3> S;
  std::vector<Tri> F;
  octahedron(S, F);
  S[4] = snap_to_sphere(Vec3(-0.2, -0.2, -1));
  const SphereValidity v = validate_sphere_embedding(S, F, Exec{true, 0});
  EXPECT_FALSE(v.ok());
  EXPECT_GT(v.flipped, 0);
}

TEST(SphereEmbedding, SerialAndParallelAgree) {
  std::vector<Vec3> S;
  std::vector<Tri> F;
  octahedron(S, F);
  const SphereValidity a = validate_sphere_embedding(S, F, Exec{true, 0});
  const SphereValidity b = validate_sphere_embedding(S, F, Exec{false, 0});
  EXPECT_EQ(a.degree, b.degree);
  EXPECT_EQ(a.flipped, b.flipped);
}
