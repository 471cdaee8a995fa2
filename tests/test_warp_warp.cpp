// Paper 3.4: warping two spherical embeddings of different connectivity so that the feature pairs meet.
// Checks: pairs coincide exactly and both embeddings stay valid; fold-overs trigger smaller steps, then
// the vertex-by-vertex path (never a failure);
// serial == parallel bitwise and repeatable; bad pairs and options are refused with precise messages.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/warp/warp.hpp"
#include "kernels/predicates.hpp"
#include "test_warp_shapes.hpp"

using namespace mm;

namespace {

struct Case {
  TriMesh a, b;               // source (level 4, jittered) and target (level 3, ellipsoid)
  std::vector<Vec3> Sa, Sb;   // their embeddings
  std::vector<FeaturePair> pairs;
};

// Seven features spread over the sphere; the target's are the same directions turned by `turn` (a
// rotation the alignment can undo) and each moved by up to `wobble` (what only the warp can fix).
Case make_case(uint64_t seed, double wobble, double turn_angle) {
  std::mt19937_64 rng(seed);
  Case c;
  c.a = warp_test::icosphere(4);
  c.b = warp_test::icosphere(3);
  c.Sa = warp_test::embed(c.a, Vec3(1, 1, 1), warp_test::random_rotation(rng));
  warp_test::jitter(c.Sa, 0.2, 0.08, rng);
  c.Sb = warp_test::embed(c.b, Vec3(1.5, 1.0, 0.7), warp_test::random_rotation(rng));
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(turn_angle, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<Vec3> dirs = {Vec3(1, 0, 0),  Vec3(-1, 0, 0), Vec3(0, 1, 0),  Vec3(0, -1, 0),
                                  Vec3(0, 0, 1),  Vec3(0.6, 0.6, -0.5), Vec3(-0.5, -0.6, -0.6)};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t k = 0; k < dirs.size(); ++k) {
    const Vec3 ds = dirs[k].normalized();
    const Vec3 dt = snap_to_sphere(turn * ds + wobble * Vec3(u(rng), u(rng), u(rng)));
    c.pairs.push_back({std::string(1, 'f').append(std::to_string(k)), warp_test::nearest(c.Sa, ds), warp_test::nearest(c.Sb, dt)});
  }
  return c;
}

void expect_met(const Case& c, const WarpReport& rep) {
  EXPECT_TRUE(validate_sphere_embedding(c.Sa, c.a.F, Exec{}).ok()) << validate_sphere_embedding(c.Sa, c.a.F, Exec{}).summary();
  EXPECT_TRUE(validate_sphere_embedding(c.Sb, c.b.F, Exec{}).ok()) << validate_sphere_embedding(c.Sb, c.b.F, Exec{}).summary();
  for (const FeaturePair& p : c.pairs) {
    const Vec3 &s = c.Sa[p.source], &t = c.Sb[p.target];
    EXPECT_TRUE(s[0] == t[0] && s[1] == t[1] && s[2] == t[2]) << p.name;
  }
  EXPECT_LT(rep.max_residual, 1e-9);
}

}  // namespace

TEST(Warp, FarApartFeaturesMeetOnDifferentConnectivity) {
  Case c = make_case(1, 0.35, 0.8);
  double before = 0.0;  // largest pair distance the warp has to close (after the alignment, below)
  WarpOptions opt;
  const WarpReport rep = warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, opt, Exec{});
  before = rep.align.rms_after;
  ASSERT_TRUE(rep.align.applied) << rep.align.note;
  EXPECT_LT(rep.align.rms_after, rep.align.rms_before);
  EXPECT_GT(before, 0.1);  // the warp had real work to do
  EXPECT_GE(rep.source.steps, opt.steps);
  EXPECT_EQ(rep.source.step_max_displacement.size(), static_cast<size_t>(rep.source.steps));
  expect_met(c, rep);
  const nlohmann::json j = rep.to_json();
  EXPECT_EQ(j["pairs"], 7);
  EXPECT_TRUE(j["align"]["applied"].get<bool>());
}

TEST(Warp, TwoPairsUseTheConstantPolynomial) {
  Case c = make_case(2, 0.3, 0.0);
  c.pairs.resize(2);
  const WarpReport rep = warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, WarpOptions{}, Exec{});
  expect_met(c, rep);
  EXPECT_GT(rep.source.steps, 0);
  EXPECT_EQ(rep.source.linear_steps, 0);
  EXPECT_EQ(rep.target.linear_steps, 0);
  // Seven pairs spread over the sphere: every step has the linear polynomial (eq. 2's a0 + A p).
  Case d = make_case(2, 0.3, 0.0);
  const WarpReport all = warp_embeddings(d.Sa, d.a.F, d.Sb, d.b.F, d.pairs, WarpOptions{}, Exec{});
  EXPECT_GT(all.source.steps, 0);
  EXPECT_EQ(all.source.linear_steps, all.source.steps);
}

TEST(Warp, FoldOversTriggerSmallerSteps) {
  // One step with a small support would fold the source over; two half steps do not.
  Case c = make_case(1, 0.35, 0.6);
  WarpOptions opt;
  opt.steps = 1;
  opt.radius = 0.35;
  opt.max_moebius = 0.0;        // rotation only: a Moebius zoom would take most of the deformation
  opt.max_held_fraction = 0.0;  // halving only
  const WarpReport rep = warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, opt, Exec{});
  EXPECT_GT(rep.source.retries + rep.target.retries, 0);
  EXPECT_GT(rep.source.steps, 1);
  expect_met(c, rep);

  // No halving allowed: the folded step is applied vertex by vertex instead, and still meets.
  Case d = make_case(1, 0.35, 0.6);
  opt.max_retries = 0;
  const WarpReport r0 = warp_embeddings(d.Sa, d.a.F, d.Sb, d.b.F, d.pairs, opt, Exec{});
  EXPECT_EQ(r0.source.retries + r0.target.retries, 0);
  EXPECT_GT(r0.source.vertex_steps + r0.target.vertex_steps, 0);
  expect_met(d, r0);
}

TEST(Warp, SliversAreRepairedByHoldingVertices) {
  // Long slivers (a vertex pushed almost onto the opposite edge) cannot follow a curved deformation:
  // halving never helps, holding their vertices back does.
  Case c = make_case(6, 0.35, 0.0);
  const Halfedges he = build_halfedges(c.b.F, c.b.num_vertices());
  std::vector<uint8_t> used(c.Sb.size(), 0);
  for (const FeaturePair& p : c.pairs) used[p.target] = 1;
  int slivers = 0;
  for (int32_t h = 0; h < he.num_halfedges() && slivers < 8; h += 37) {
    const int32_t a = he.from(h), b = he.to(h), v = he.from(Halfedges::prev(h));  // face (a, b, v)
    if (used[a] || used[b] || used[v]) continue;
    const Vec3 keep = c.Sb[v], mid = snap_to_sphere(c.Sb[a] + c.Sb[b]);
    c.Sb[v] = snap_to_sphere(mid + 1e-4 * (keep - mid));
    if (!validate_sphere_embedding(c.Sb, c.b.F, Exec{}).ok()) {
      c.Sb[v] = keep;
      continue;
    }
    for (int32_t k : {a, b, v})
      for (int32_t g = he.out[k], first = g;;) {  // lock the ring so slivers do not touch
        used[he.to(g)] = 1;
        g = he.ccw(g);
        if (g == first) break;
      }
    used[v] = 1;
    ++slivers;
  }
  ASSERT_EQ(slivers, 8);
  WarpOptions halve_only;
  halve_only.max_held_fraction = 0.0;
  halve_only.max_retries = 6;
  Case d = c;  // halving cannot save the slivers: the vertex-by-vertex path must
  const WarpReport rh = warp_embeddings(d.Sa, d.a.F, d.Sb, d.b.F, d.pairs, halve_only, Exec{});
  EXPECT_EQ(rh.target.retries, halve_only.max_retries);
  EXPECT_GT(rh.target.vertex_steps, 0);
  expect_met(d, rh);
  const WarpReport rep = warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, WarpOptions{}, Exec{});
  EXPECT_GT(rep.target.repaired_steps, 0);
  EXPECT_GT(rep.target.held_vertices, 0);
  expect_met(c, rep);
}

// Both the RBF steps and the vertex-by-vertex path (colour classes, parallel within a class) give the same
// bits on the serial reference and the TBB path, and on a repeat.
TEST(Warp, SerialEqualsParallelAndRepeats) {
  for (bool by_vertex : {false, true}) {
    SCOPED_TRACE(by_vertex ? "vertex by vertex" : "rbf steps");
    std::vector<Case> runs;
    std::vector<WarpReport> reps;
    for (bool serial : {false, true, false}) {
      Case c = by_vertex ? make_case(1, 0.35, 0.6) : make_case(4, 0.35, 0.5);
      WarpOptions opt;
      if (by_vertex) {  // as in FoldOversTriggerSmallerSteps: folded steps go vertex by vertex
        opt.steps = 1;
        opt.radius = 0.35;
        opt.max_moebius = 0.0;
        opt.max_held_fraction = 0.0;
        opt.max_retries = 0;
      }
      reps.push_back(warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, opt, Exec{serial, 0}));
      runs.push_back(std::move(c));
    }
    if (by_vertex) {
      EXPECT_GT(reps[0].source.vertex_steps + reps[0].target.vertex_steps, 0);
    }
    for (size_t k = 1; k < runs.size(); ++k) {
      EXPECT_EQ(std::memcmp(runs[0].Sa.data(), runs[k].Sa.data(), runs[0].Sa.size() * sizeof(Vec3)), 0) << k;
      EXPECT_EQ(std::memcmp(runs[0].Sb.data(), runs[k].Sb.data(), runs[0].Sb.size() * sizeof(Vec3)), 0) << k;
      EXPECT_EQ(reps[0].source.step_max_displacement, reps[k].source.step_max_displacement);
      EXPECT_EQ(reps[0].source.refused_moves + reps[0].target.refused_moves,
                reps[k].source.refused_moves + reps[k].target.refused_moves);
      EXPECT_EQ(reps[0].max_residual, reps[k].max_residual);
    }
  }
}

// Bad pairs and embeddings are invalid input (exit 2), bad options option errors (exit 64).
TEST(Warp, BadPairsAndOptionsAreRefused) {
  auto message = [](Case c, const WarpOptions& opt) -> std::string {
    try {
      warp_embeddings(c.Sa, c.a.F, c.Sb, c.b.F, c.pairs, opt, Exec{});
    } catch (const InputError& e) {
      return std::string("input: ") + e.what();
    } catch (const OptionError& e) {
      return std::string("option: ") + e.what();
    }
    return "no error";
  };
  const Case c = make_case(5, 0.3, 0.0);
  Case bad = c;
  bad.pairs[2].target = static_cast<int32_t>(c.Sb.size());
  EXPECT_NE(message(bad, {}).find("input: warp: pair 2 (\"f2\"): target vertex 642 out of range [0, 641]"),
            std::string::npos)
      << message(bad, {});
  bad = c;
  bad.pairs[4].source = bad.pairs[1].source;
  EXPECT_NE(message(bad, {}).find("pair 4 (\"f4\"): shares a vertex with pair 1"), std::string::npos);
  bad = c;
  std::swap(bad.a.F[10][0], bad.a.F[10][1]);
  EXPECT_NE(message(bad, {}).find("source sphere is not a valid spherical embedding: 1 flipped"), std::string::npos)
      << message(bad, {});
  bad = c;  // turn the target sphere so that pair 0 is antipodal
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(bad.Sb[bad.pairs[0].target], -bad.Sa[bad.pairs[0].source]).toRotationMatrix();
  for (Vec3& p : bad.Sb) p = snap_to_sphere(R * p);
  WarpOptions no_align;
  no_align.align = false;
  EXPECT_NE(message(bad, no_align).find("antipodal"), std::string::npos) << message(bad, no_align);
  WarpOptions o;
  o.steps = 0;
  EXPECT_NE(message(c, o).find("option: warp: steps must be in 1..1000, got 0"), std::string::npos);
  o = {};
  o.radius = -1.0;
  EXPECT_NE(message(c, o).find("option: warp: radius must be > 0"), std::string::npos);
}
