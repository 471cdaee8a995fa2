// Paper 3.3.3 vertex splits: exact validity of placed vertices (including a star whose kernel misses
// every grid candidate), faithful connectivity replay, and the validity check catching one flipped face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/core/sphere_embedding.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/simplify/simplify.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/predicates.hpp"
#include "kernels/split.hpp"
#include "kernels/split_mesh.hpp"

using namespace mm;

namespace {

std::vector<Tri> canonical(std::vector<Tri> F) {
  for (Tri& t : F) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  std::sort(F.begin(), F.end());
  return F;
}

}  // namespace

// Regression "tiny_kernel_notched_star": a star of k (north pole) with reflex notches so close to k
// that none of the 3-level grid points of the fan triangles lies in the kernel; the kernel clipping (or
// the search along the angle at k) must find a position, and it must be exactly valid.
TEST(VertexSplit, TinyKernelNotchedStar) {
  const std::vector<Vec3> S = {
      {0, 0, 1},
      {0.00054923272849809483, 0, 0.9999998491716936},
      {0.0033483206501070686, 0.0046688831578353737, 0.9999834950032338},
      {-0.008511568790687294, 0.0060834840131390568, 0.99994527071184425},
      {-0.00053595925969643007, -0.00018907213368218322, 0.99999983849968699},
      {0.00012663834364412519, -0.0022525667993056734, 0.99999745494953363},
      {0.00010279010233823477, -0.00020922992368964816, 0.9999999728285166}};
  const int32_t y[6] = {1, 2, 3, 4, 5, 6};
  for (int m = 1; m < 6; ++m) ASSERT_GT(orient_sphere(S[0], S[m], S[m + 1]), 0);  // k's old fan is valid
  SplitScratch scratch;
  Vec3 r;
  const SplitPlacement how = place_split_vertex(S, 0, y, 6, scratch, r);
  EXPECT_NE(how, SplitPlacement::Grid);
  EXPECT_NE(how, SplitPlacement::None);
  EXPECT_TRUE(split_position_valid(r, scratch.P));
  EXPECT_NE(r, S[0]);
}

// Random fans around k: whatever the placement path, the position is exactly valid.
TEST(VertexSplit, RandomStarsGiveValidPositions) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  int placed = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int j = 3 + trial % 6;
    const double total = (0.2 + 1.7 * u(rng)) * std::numbers::pi;
    std::vector<double> ang(j);
    for (double& a : ang) a = u(rng);
    std::sort(ang.begin(), ang.end());
    std::vector<Vec3> S(j + 1);
    S[0] = Vec3(0, 0, 1);
    for (int i = 0; i < j; ++i) {
      const double a = (ang[i] - ang[0]) / (ang[j - 1] - ang[0]) * total;
      const double rad = 0.5 * std::pow(10.0, -3.0 * u(rng));
      S[i + 1] = snap_to_sphere(Vec3(rad * std::cos(a), rad * std::sin(a), 1));
    }
    bool fan_ok = true;
    for (int m = 1; m < j; ++m) fan_ok = fan_ok && orient_sphere(S[0], S[m], S[m + 1]) > 0;
    if (!fan_ok) continue;
    std::vector<int32_t> y(j);
    for (int i = 0; i < j; ++i) y[i] = i + 1;
    SplitScratch scratch;
    Vec3 r;
    ASSERT_NE(place_split_vertex(S, 0, y.data(), j, scratch, r), SplitPlacement::None) << trial;
    ASSERT_TRUE(split_position_valid(r, scratch.P)) << trial;
    ++placed;
  }
  EXPECT_GT(placed, 1000);
}

// Replaying the whole record through split_vertex restores the input's faces exactly.
TEST(VertexSplit, ReplayRestoresConnectivity) {
  const TriMesh m = make_irregular(make_icosphere(3), 5);
  SimplifyOptions o;
  o.use_error_rule = false;
  o.target_vertices = 4;
  SimplifyResult s = simplify(m, o);
  ASSERT_EQ(s.vertices, 4);
  SplitMesh dm = make_split_mesh(s.F, m.num_vertices(), m.F.size());
  const CollapseRecord& rec = s.record;
  for (size_t i = rec.size(); i-- > 0;)
    split_vertex(dm, rec.removed[i], rec.kept[i], &rec.ring[rec.ring_offset[i] + 1],
                 rec.ring_offset[i + 1] - rec.ring_offset[i] - 1);
  EXPECT_EQ(canonical(dm.F), canonical(m.F));
  for (size_t h = 0; h < dm.twin.size(); ++h) {
    ASSERT_EQ(dm.twin[dm.twin[h]], static_cast<int32_t>(h));
    ASSERT_EQ(dm.from(dm.twin[h]), dm.to(h));
  }
}

TEST(VertexSplit, ValidityCheckCatchesOneFlippedFace) {
  const TriMesh m = make_icosphere(2);
  SphereOptions opt;
  opt.force_tetrahedron = true;
  const SphereResult res = sphere_map(m, opt, Exec{});
  ASSERT_TRUE(validate_sphere_embedding(res.S, m.F, Exec{}).ok());
  std::vector<Tri> F = m.F;
  std::swap(F[17][1], F[17][2]);
  const SphereValidity v = validate_sphere_embedding(res.S, F, Exec{});
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.flipped, 1);
  EXPECT_EQ(v.first_bad_face, 17);
  // Moving one vertex across its ring folds faces too.
  std::vector<Vec3> S = res.S;
  S[m.F[0][0]] = -S[m.F[0][0]];
  EXPECT_FALSE(validate_sphere_embedding(S, m.F, Exec{}).ok());
}
