// Point location on spherical meshes (kernels/locate.hpp): the containing face by the exact predicates,
// the lowest-index tie rule at vertices and edges, barycentrics, serial == parallel bitwise, and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/error.hpp"
#include "kernels/locate.hpp"
#include "kernels/predicates.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

namespace {

bool contains(const std::vector<Vec3>& S, const Tri& t, const Vec3& q) {
  return orient_sphere(q, S[t[0]], S[t[1]]) >= 0 && orient_sphere(q, S[t[1]], S[t[2]]) >= 0 &&
         orient_sphere(q, S[t[2]], S[t[0]]) >= 0;
}

int32_t brute_lowest(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Vec3& q) {
  for (int32_t f = 0; f < static_cast<int32_t>(F.size()); ++f)
    if (contains(S, F[f], q)) return f;
  return -1;
}

// The barycentric combination of the chord triangle points along q.
void expect_barycentrics(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Vec3& q,
                         const Location& l) {
  const Tri& t = F[l.face];
  EXPECT_NEAR(l.b[0] + l.b[1] + l.b[2], 1.0, 1e-14);
  for (double b : l.b) EXPECT_GE(b, 0.0);
  const Vec3 p = l.b[0] * S[t[0]] + l.b[1] * S[t[1]] + l.b[2] * S[t[2]];
  EXPECT_LT((p.normalized() - q.normalized()).norm(), 1e-12);
}

bool bitwise_equal(const std::vector<Location>& a, const std::vector<Location>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].face != b[i].face || std::memcmp(a[i].b, b[i].b, sizeof a[i].b) != 0) return false;
  return true;
}

}  // namespace

TEST(Locate, RandomPointsLieInTheirFace) {
  const fixtures::Input in = fixtures::make_input(0, 4, 0, 11);
  const SphereLocator loc(in.S, in.mesh.F);
  const std::vector<Vec3> Q = fixtures::random_directions(20000, 5);
  std::vector<Location> out;
  locate(loc, Q, out, Exec{});
  ASSERT_EQ(out.size(), Q.size());
  for (size_t i = 0; i < Q.size(); ++i) {
    ASSERT_GE(out[i].face, 0);
    ASSERT_TRUE(contains(in.S, in.mesh.F[out[i].face], Q[i])) << "query " << i;
    expect_barycentrics(in.S, in.mesh.F, Q[i], out[i]);
  }
  for (size_t i = 0; i < 500; ++i) EXPECT_EQ(out[i].face, brute_lowest(in.S, in.mesh.F, Q[i]));
}

TEST(Locate, VerticesGoToTheirLowestFace) {
  const fixtures::Input in = fixtures::make_input(1, 4, 0, 3);
  const SphereLocator loc(in.S, in.mesh.F);
  std::vector<Location> out;
  locate(loc, in.S, out, Exec{});
  for (size_t v = 0; v < in.S.size(); ++v) {
    int32_t lowest = -1;
    for (int32_t f = 0; f < in.mesh.num_faces() && lowest < 0; ++f)
      for (int k = 0; k < 3; ++k)
        if (in.mesh.F[f][k] == static_cast<int32_t>(v)) lowest = f;
    ASSERT_EQ(out[v].face, lowest) << "vertex " << v;
    const Tri& t = in.mesh.F[lowest];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out[v].b[k], t[k] == static_cast<int32_t>(v) ? 1.0 : 0.0);
  }
}

TEST(Locate, PointsExactlyOnEdges) {
  // The octahedral sphere, not rotated: its equator z = 0 is made of edges, and every point with z = 0
  // exactly is on one of them (orient_sphere is exactly 0 there).
  const TriMesh m = fixtures::sphere_mesh(1, 4);
  const SphereLocator loc(m.V, m.F);
  std::vector<Vec3> Q;
  for (int i = 0; i < 2000; ++i) {
    const double a = 0.00314159 * i + 1e-3;
    Q.push_back(Vec3(std::cos(a), std::sin(a), 0.0));
  }
  // and points on random edges, a + b (on the edge up to rounding: the tie rule must still hold)
  for (size_t f = 0; f < m.F.size(); f += 7) Q.push_back(m.V[m.F[f][0]] + m.V[m.F[f][1]]);
  std::vector<Location> out;
  locate(loc, Q, out, Exec{});
  int on_edge = 0;
  for (size_t i = 0; i < Q.size(); ++i) {
    ASSERT_EQ(out[i].face, brute_lowest(m.V, m.F, Q[i])) << "query " << i;
    expect_barycentrics(m.V, m.F, Q[i], out[i]);
    const Tri& t = m.F[out[i].face];
    int zeros = 0;
    for (int k = 0; k < 3; ++k) zeros += orient_sphere(Q[i], m.V[t[k]], m.V[t[(k + 1) % 3]]) == 0;
    on_edge += zeros == 1;
  }
  EXPECT_GE(on_edge, 2000);
}

TEST(Locate, SerialEqualsParallelBitwise) {
  const fixtures::Input in = fixtures::make_input(0, 5, 2, 21);
  const SphereLocator loc(in.S, in.mesh.F);
  std::vector<Vec3> Q = fixtures::random_directions(200000, 9);
  Q.insert(Q.end(), in.S.begin(), in.S.end());
  for (const Tri& t : in.mesh.F) Q.push_back(in.S[t[1]] + in.S[t[2]]);
  std::vector<Location> a, b;
  locate(loc, Q, a, Exec{true, 0});
  locate(loc, Q, b, Exec{false, 0});
  EXPECT_TRUE(bitwise_equal(a, b));
}

TEST(Locate, CoherentOrderIsTheSamePermutationOnBothPaths) {
  std::vector<Vec3> Q = fixtures::random_directions(300000, 4);  // several radix chunks of 65536
  for (int i = 0; i < 1000; ++i) Q.push_back(Q[i] * 3.0);      // equal keys: ties kept in index order
  std::vector<uint32_t> a, b;
  coherent_order(Q, a, Exec{true, 0});
  coherent_order(Q, b, Exec{false, 0});
  ASSERT_EQ(a, b);
  std::vector<char> seen(Q.size(), 0);
  for (uint32_t i : a) seen[i]++;
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(Q.size()));  // a permutation
  for (size_t j = 0; j < 1000; ++j)  // Q[i] and Q[i + 300000] have one key: i comes first
    EXPECT_LT(std::find(a.begin(), a.end(), j) - a.begin(),
              std::find(a.begin(), a.end(), j + 300000) - a.begin());
}

TEST(Locate, RejectsBadInputs) {
  TriMesh m = fixtures::sphere_mesh(0, 2);
  std::vector<Tri> flipped = m.F;
  std::swap(flipped[3][0], flipped[3][1]);
  EXPECT_THROW(SphereLocator(m.V, flipped), Error);
  std::vector<Tri> open(m.F.begin() + 1, m.F.end());
  try {
    SphereLocator bad(m.V, open);
    FAIL() << "open mesh accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
  }
  std::vector<Vec3> S = m.V;
  S[5] = -S[5];  // folds the faces around vertex 5
  EXPECT_THROW(SphereLocator(S, m.F), Error);
  const SphereLocator loc(m.V, m.F);
  std::vector<Location> out;
  EXPECT_THROW(locate(loc, {Vec3(0, 0, 0)}, out, Exec{}), Error);
  std::vector<Vec3> Q = fixtures::random_directions(200000, 5);
  Q[150000] = Vec3(0, std::nan(""), 1);  // past the first parallel chunk; both paths name it
  for (bool serial : {true, false}) {
    try {
      locate(loc, Q, out, Exec{serial, 0});
      FAIL() << "NaN query accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("query 150000"), std::string::npos) << e.what();
    }
  }
}
