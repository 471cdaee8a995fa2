// The two-ended simplification of the overlay (engine/metamesh/simplify_two_ended.hpp): a valid, fold-free
// morph mesh within the tolerance of both inputs, far smaller than the overlay.
#include <gtest/gtest.h>

#include "engine/check/hausdorff.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/metamesh/overlay.hpp"
#include "engine/metamesh/simplify_two_ended.hpp"
#include "metamesh_fixtures.hpp"

namespace mm {
namespace {

using fixtures::Input;
using fixtures::make_input;

// Interior edges whose two unit face normals have a dot product below -0.9.
int64_t folded_edges(const std::vector<Vec3>& V, const std::vector<Tri>& F) {
  std::map<std::pair<int32_t, int32_t>, Vec3> first;
  int64_t folded = 0;
  for (const Tri& t : F) {
    const Vec3 n = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).normalized();
    for (int i = 0; i < 3; ++i) {
      const int32_t a = t[i], b = t[(i + 1) % 3];
      const auto key = std::minmax(a, b);
      auto [it, fresh] = first.emplace(key, n);
      if (!fresh && it->second.dot(n) < -0.9) ++folded;
    }
  }
  return folded;
}

struct Pair {
  Input a, b;
  Overlay o;
};

Pair make_pair_overlay(uint64_t seed) {
  Pair p{make_input(0, 4, 2, seed), make_input(1, 5, 1, seed + 7), {}};
  p.o = build_overlay(p.a.mesh, p.a.S, p.b.mesh, p.b.S, {});
  return p;
}

TEST(TwoEnded, ValidSmallerAndWithinToleranceAtBothEnds) {
  Pair p = make_pair_overlay(3);
  const int64_t before = p.o.report.vertices;
  TwoEndedOptions opt;
  opt.tolerance = 0.004;
  const TwoEndedReport r = simplify_two_ended(p.o, opt, {});
  EXPECT_NO_THROW(validate(p.o, {}));
  EXPECT_EQ(r.vertices, static_cast<int64_t>(p.o.S.size()));
  EXPECT_LT(r.vertices, before / 2);
  EXPECT_LE(r.max_error_source, opt.tolerance);
  EXPECT_LE(r.max_error_target, opt.tolerance);
  HausdorffOptions h;
  h.samples = 20000;
  h.b_on_a = true;
  const double hs = hausdorff_relative(p.a.mesh, TriMesh{p.o.source_pos, p.o.F}, h, Exec{});
  const double ht = hausdorff_relative(p.b.mesh, TriMesh{p.o.target_pos, p.o.F}, h, Exec{});
  EXPECT_LE(hs, 2 * opt.tolerance);
  EXPECT_LE(ht, 2 * opt.tolerance);
}

TEST(TwoEnded, FoldFreeAtBothEndsWhereTheInputsAre) {
  Pair p = make_pair_overlay(5);
  ASSERT_EQ(folded_edges(p.a.mesh.V, p.a.mesh.F), 0);
  ASSERT_EQ(folded_edges(p.b.mesh.V, p.b.mesh.F), 0);
  simplify_two_ended(p.o, TwoEndedOptions{}, {});
  EXPECT_EQ(folded_edges(p.o.source_pos, p.o.F), 0);
  EXPECT_EQ(folded_edges(p.o.target_pos, p.o.F), 0);
}

// With the check at both ends, no new face meets another at either end: neither a face of the mesh as a
// pass found it, nor one made earlier in the same pass (whose collapses are checked side by side). The
// inputs are thin lenses (z squashed 40 times), so that collapses on the two sides of the lens can cross.
TEST(TwoEnded, NoSelfIntersectionAtEitherEndWhereTheInputsHaveNone) {
  for (uint64_t seed : {5, 21}) {
    Pair p{make_input(0, 4, 1, seed), make_input(1, 5, 1, seed + 7), {}};
    for (Input* in : {&p.a, &p.b})
      for (Vec3& v : in->mesh.V) v.z() /= 40;
    ASSERT_EQ(count_self_intersections(p.a.mesh.V, p.a.mesh.F, {}), 0);
    ASSERT_EQ(count_self_intersections(p.b.mesh.V, p.b.mesh.F, {}), 0);
    p.o = build_overlay(p.a.mesh, p.a.S, p.b.mesh, p.b.S, {});
    TwoEndedOptions opt;
    opt.tolerance = 0.01;
    const TwoEndedReport r = simplify_two_ended(p.o, opt, {});
    EXPECT_GT(r.collapses, 0);
    EXPECT_EQ(count_self_intersections(p.o.source_pos, p.o.F, {}), 0) << "seed " << seed;
    EXPECT_EQ(count_self_intersections(p.o.target_pos, p.o.F, {}), 0) << "seed " << seed;
  }
}

TEST(TwoEnded, PinnedVerticesSurviveWithTheirPositions) {
  Pair p = make_pair_overlay(9);
  TwoEndedOptions opt;
  opt.pinned = {0, 17, 123};
  const std::vector<Vec3> S0 = p.o.S;
  simplify_two_ended(p.o, opt, {});
  for (int32_t v : opt.pinned) {
    bool found = false;
    for (size_t i = 0; i < p.o.S.size(); ++i) found = found || (p.o.source_vertex[i] == v && p.o.S[i] == S0[v]);
    EXPECT_TRUE(found) << "pinned vertex " << v;
  }
}

TEST(TwoEnded, OverlayEstimateIsWithinAFactorOfTwoOfTheOverlay) {
  const Pair p = make_pair_overlay(13);
  const TwoEndedEstimate e = estimate_two_ended(p.a.mesh.num_vertices(), p.a.mesh.num_faces(), p.b.mesh.num_vertices(),
                                                p.b.mesh.num_faces());
  const double ratio = static_cast<double>(e.overlay_vertices) / static_cast<double>(p.o.S.size());
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  EXPECT_NEAR(e.bytes, 2200.0 * static_cast<double>(e.overlay_vertices), 1.0);
}

TEST(TwoEnded, SerialEqualsParallelBitwise) {
  Pair s = make_pair_overlay(11);
  Pair p = s;
  simplify_two_ended(s.o, TwoEndedOptions{}, Exec{true, 0});
  simplify_two_ended(p.o, TwoEndedOptions{}, Exec{false, 0});
  EXPECT_EQ(s.o.F, p.o.F);
  EXPECT_EQ(s.o.source_pos, p.o.source_pos);
  EXPECT_EQ(s.o.target_pos, p.o.target_pos);
}

}  // namespace
}  // namespace mm
