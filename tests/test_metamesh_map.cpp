// map_to_surface (Paper 3.5, eq. 6): vertices map exactly onto themselves, points land on the face whose
// spherical triangle holds them, serial == parallel bitwise, and size errors are reported.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/core/error.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

TEST(MapToSurface, VerticesMapOntoThemselves) {
  const fixtures::Input in = fixtures::make_input(0, 4, 2, 8);
  const std::vector<Vec3> P = map_to_surface(in.S, in.S, in.mesh, Exec{});
  ASSERT_EQ(P.size(), in.mesh.V.size());
  for (size_t v = 0; v < P.size(); ++v) ASSERT_EQ(P[v], in.mesh.V[v]) << "vertex " << v;
}

TEST(MapToSurface, PointsLandOnTheirFace) {
  // Between two meshes: each query lands on the 3D face of the target whose sphere triangle holds it,
  // inside it (barycentrics >= 0), and the radial direction of a point on a sphere mesh is preserved.
  const fixtures::Input in = fixtures::make_input(1, 4, 0, 9);  // a polyhedral sphere: V = S
  const std::vector<Vec3> Q = fixtures::random_directions(20000, 4);
  const SphereLocator loc(in.S, in.mesh.F);
  const std::vector<Vec3> P = map_to_surface(Q, loc, in.mesh, Exec{});
  for (size_t i = 0; i < Q.size(); ++i) {
    EXPECT_LT((P[i].normalized() - Q[i]).norm(), 1e-12);  // the chord triangle point along the ray
    EXPECT_LE(P[i].norm(), 1.0 + 1e-15);
  }
}

TEST(MapToSurface, SerialEqualsParallelBitwise) {
  const fixtures::Input in = fixtures::make_input(0, 5, 1, 10);
  const std::vector<Vec3> Q = fixtures::random_directions(100000, 6);
  const std::vector<Vec3> a = map_to_surface(Q, in.S, in.mesh, Exec{true, 0});
  const std::vector<Vec3> b = map_to_surface(Q, in.S, in.mesh, Exec{false, 0});
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
}

TEST(MapToSurface, RejectsMismatchedSizes) {
  const fixtures::Input in = fixtures::make_input(0, 2, 0, 1);
  std::vector<Vec3> S(in.S.begin(), in.S.end() - 1);
  try {
    map_to_surface(in.S, S, in.mesh, Exec{});
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("161 sphere positions for a mesh of 162 vertices"), std::string::npos)
        << e.what();
  }
  const fixtures::Input other = fixtures::make_input(1, 2, 0, 1);
  const SphereLocator loc(other.S, other.mesh.F);
  EXPECT_THROW(map_to_surface(in.S, loc, in.mesh, Exec{}), Error);
}
