// Regression "sliver_fan_split" (1M-face armadillo/horse: "vertex split ...: no valid position, even
// after local repair"): every failing split had a kept vertex k whose fan holds faces that are exactly
// positive but with an angle at k of 1e-10 .. 1e-15, below what points with coordinates near 0.5 can
// resolve. This tiny mesh rebuilds such a sliver fan (y1, y2, y3 on one ray from k); moving k and its
// neighbours to their best-angled star positions (best_star_position, as the local repair does) must
// remove the sliver, keep the embedding valid, and leave the split placeable and valid.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/sphere_embedding.hpp"
#include "kernels/predicates.hpp"
#include "kernels/split.hpp"
#include "kernels/split_mesh.hpp"

using namespace mm;

namespace {

// Smallest sine of the angle at k over k's faces (k, a_m, a_m+1).
double min_sine_at(const std::vector<Vec3>& S, int32_t k, const std::vector<int32_t>& ring) {
  double s = 1.0;
  for (size_t m = 0; m < ring.size(); ++m) {
    const Vec3 a = S[ring[m]] - S[k], b = S[ring[(m + 1) % ring.size()]] - S[k];
    s = std::min(s, a.cross(b).dot(S[k]) / (a.norm() * b.norm()));
  }
  return s;
}

// Nudges p by ulps along its last coordinate until det(k, a, p) > 0 exactly (or gives up).
Vec3 nudge_positive(const Vec3& k, const Vec3& a, Vec3 p) {
  for (int i = 0; i < 64 && orient_sphere(k, a, p) <= 0; ++i) p[2] = std::nextafter(p[2], 2.0);
  return p;
}

}  // namespace

TEST(SphereSplit, SliverFanSplitIsRepaired) {
  // k at a generic position (coordinates ~0.5, ulp ~1e-16), tangent frame (e1, e2).
  const Vec3 k = snap_to_sphere(Vec3(0.853, 0.518, 0.059));
  const Vec3 e1 = Vec3(0.31, -0.47, 0.83).cross(k).normalized(), e2 = k.cross(e1);
  auto at = [&](double deg, double dist) {
    const double t = deg * M_PI / 180.0;
    return snap_to_sphere(k + dist * (std::cos(t) * e1 + std::sin(t) * e2));
  };
  // Vertices: 0 = k, 1..8 = k's CCW ring, 9 = antipode closing the sphere, 10 = the split vertex.
  std::vector<Vec3> S(11, Vec3::Zero());
  S[0] = k;
  S[1] = at(0.0, 1.6e-4);
  S[2] = nudge_positive(k, S[1], at(0.0, 1.2e-4));  // y1, y2, y3 on one ray from k: slivers
  S[3] = nudge_positive(k, S[2], at(0.0, 2.6e-5));
  S[4] = at(90.0, 5e-3);
  S[5] = at(172.0, 5.5e-3);
  S[6] = at(220.0, 1e-3);
  S[7] = at(280.0, 1e-3);
  S[8] = at(330.0, 1e-3);
  S[9] = -k;
  S[10] = -k;  // placeholder until the split places it
  std::vector<Tri> F;
  std::vector<int32_t> ring;
  for (int32_t m = 1; m <= 8; ++m) {
    const int32_t n = m == 8 ? 1 : m + 1;
    F.push_back({0, m, n});
    F.push_back({9, n, m});
    ring.push_back(m);
  }
  const SphereValidity v0 = validate_sphere_embedding(S, F, Exec{});
  ASSERT_TRUE(v0.ok()) << v0.summary();
  ASSERT_LT(min_sine_at(S, 0, ring), 1e-12);  // the failing configuration: a sliver fan at k

  const int32_t y[5] = {1, 2, 3, 4, 5};
  SplitScratch scratch;
  SplitMesh m = make_split_mesh(F, 11, F.size() + 2);
  // The local repair: k and its neighbours to their best star positions.
  std::vector<int32_t> verts = {0, 1, 2, 3, 4, 5, 6, 7, 8}, offset, nbr;
  split_mesh_rings(m, verts, offset, nbr);
  for (size_t i = 0; i < verts.size(); ++i) {
    Vec3 x;
    best_star_position(S, verts[i], &nbr[offset[i]], offset[i + 1] - offset[i], scratch, x);
    S[verts[i]] = x;
  }
  ASSERT_TRUE(validate_sphere_embedding(S, F, Exec{}).ok());
  EXPECT_GT(min_sine_at(S, 0, ring), 1e-6);

  Vec3 r;
  ASSERT_NE(place_split_vertex(S, 0, y, 5, scratch, r), SplitPlacement::None);
  S[10] = r;
  split_vertex(m, 10, 0, y, 5);
  const SphereValidity v = validate_sphere_embedding(S, m.F, Exec{});
  EXPECT_TRUE(v.ok()) << v.summary();
}
