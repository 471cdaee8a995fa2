// The pseudo-metamesh (Paper 3.5): closed, 2-manifold, genus 0, valid spherical embedding, at most one
// source vertex per face, target positions on the target surface, source positions near the source,
// determinism for any thread count, the depth cap, and the input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "engine/check/analyze.hpp"
#include "engine/check/hausdorff.hpp"
#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "engine/metamesh/metamesh.hpp"
#include "engine/metamesh/refine.hpp"
#include "kernels/locate.hpp"
#include "tests/metamesh_fixtures.hpp"

using namespace mm;

namespace {

// Closed, edge-manifold, consistently oriented, one component, Euler characteristic 2.
void expect_closed_genus0(const std::vector<Tri>& F, int32_t nv) {
  Halfedges he;
  ASSERT_NO_THROW(he = build_halfedges(F, nv));
  for (int32_t t : he.twin) ASSERT_GE(t, 0) << "open edge";
  for (int32_t v = 0; v < nv; ++v) ASSERT_GE(he.out[v], 0) << "unreferenced vertex " << v;
  ASSERT_NO_THROW(build_vertex_rings(he, nv));  // throws on a pinched (non-manifold) vertex
  std::vector<uint8_t> seen(F.size(), 0);
  std::vector<int32_t> stack{0};
  seen[0] = 1;
  size_t reached = 0;
  while (!stack.empty()) {
    const int32_t f = stack.back();
    stack.pop_back();
    ++reached;
    for (int i = 0; i < 3; ++i) {
      const int32_t g = he.twin[3 * f + i] / 3;
      if (!seen[g]) seen[g] = 1, stack.push_back(g);
    }
  }
  EXPECT_EQ(reached, F.size()) << "more than one component";
  EXPECT_EQ(static_cast<int64_t>(nv) - static_cast<int64_t>(F.size()) / 2, 2) << "Euler characteristic";
}

// Distance from p to the plane of triangle (a, b, c) and its smallest barycentric there.
void plane_fit(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& dist, double& bmin) {
  const Vec3 n = (b - a).cross(c - a);
  const double area2 = n.squaredNorm();
  dist = std::abs((p - a).dot(n)) / std::sqrt(area2);
  const double u = (c - b).cross(p - b).dot(n) / area2, v = (a - c).cross(p - c).dot(n) / area2;
  bmin = std::min({u, v, 1.0 - u - v});
}

struct Case {
  fixtures::Input src, tgt;
};

Case make_case(int src_base, int src_levels, int src_shape, int tgt_base, int tgt_levels, int tgt_shape) {
  return {fixtures::make_input(src_base, src_levels, src_shape, 101),
          fixtures::make_input(tgt_base, tgt_levels, tgt_shape, 202)};
}

void check_metamesh(const Case& c, const Metamesh& M) {
  const int32_t nv = static_cast<int32_t>(M.S.size());
  ASSERT_EQ(M.source_pos.size(), M.S.size());
  ASSERT_EQ(M.target_pos.size(), M.S.size());
  EXPECT_EQ(M.report.vertices, nv);
  EXPECT_EQ(M.report.faces, static_cast<int64_t>(M.F.size()));
  EXPECT_EQ(M.report.source_vertices, c.src.mesh.num_vertices());
  EXPECT_EQ(M.report.target_vertices, c.tgt.mesh.num_vertices());
  expect_closed_genus0(M.F, nv);
  const SphereValidity valid = validate_sphere_embedding(M.S, M.F, Exec{});
  EXPECT_TRUE(valid.ok()) << valid.summary();

  // At most one source vertex per face (the locator's own tie rule decides points on edges).
  const SphereLocator meta_locator(M.S, M.F);
  std::vector<Location> where;
  locate(meta_locator, c.src.S, where, Exec{});
  std::vector<int32_t> count(M.F.size(), 0);
  for (const Location& l : where) ++count[l.face];
  EXPECT_LE(*std::max_element(count.begin(), count.end()), 1);
  EXPECT_EQ(M.report.faces_over, 0);

  // The target's own vertices come first, unchanged; every vertex lies on the target face whose spherical
  // triangle holds it (the metamesh at t = 1 is a subdivision of the target surface).
  const int32_t nt = c.tgt.mesh.num_vertices();
  for (int32_t v = 0; v < nt; ++v) {
    ASSERT_EQ(M.S[v], c.tgt.S[v]);
    ASSERT_EQ(M.target_pos[v], c.tgt.mesh.V[v]);
  }
  const double diag_t = bbox_diagonal(c.tgt.mesh.V);
  const SphereLocator tgt_locator(c.tgt.S, c.tgt.mesh.F);
  locate(tgt_locator, M.S, where, Exec{});
  double worst_dist = 0.0, worst_b = 0.0;
  for (int32_t v = 0; v < nv; ++v) {
    const Tri& t = c.tgt.mesh.F[where[v].face];
    double d, b;
    plane_fit(M.target_pos[v], c.tgt.mesh.V[t[0]], c.tgt.mesh.V[t[1]], c.tgt.mesh.V[t[2]], d, b);
    worst_dist = std::max(worst_dist, d);
    worst_b = std::min(worst_b, b);
  }
  EXPECT_LT(worst_dist, 1e-9 * diag_t);
  EXPECT_GT(worst_b, -1e-9);

  // At t = 1: the target surface itself (two-sided Hausdorff), closed, genus 0, no degenerate face.
  const TriMesh meta1{M.target_pos, M.F};
  HausdorffOptions hopt;
  hopt.samples = 20000;
  EXPECT_LT(hausdorff_relative(meta1, c.tgt.mesh, hopt, Exec{}), 1e-6);
  const MeshStats s1 = analyze_mesh(meta1);
  EXPECT_TRUE(s1.closed_manifold);
  EXPECT_EQ(s1.genus, 0);
  EXPECT_EQ(s1.degenerate_faces, 0);
  const double diag_s = bbox_diagonal(c.src.mesh.V);

  // At t = 0 the metamesh approximates the source: each source vertex, carried through the metamesh's
  // sphere onto the metamesh at t = 0, lands close to where it is on the source.
  const TriMesh meta0{M.source_pos, M.F};
  const std::vector<Vec3> back = map_to_surface(c.src.S, meta_locator, meta0, Exec{});
  double worst = 0.0;
  for (size_t i = 0; i < back.size(); ++i) worst = std::max(worst, (back[i] - c.src.mesh.V[i]).norm());
  EXPECT_LT(worst, 0.02 * diag_s);
  const MeshStats s0 = analyze_mesh(meta0);
  EXPECT_EQ(s0.genus, 0);
  EXPECT_EQ(s0.degenerate_faces, 0);
  EXPECT_LT(hausdorff_relative(meta0, c.src.mesh, hopt, Exec{}), 0.02);
  // Every metamesh vertex lies on the source surface (eq. 6 interpolates inside a source face).
  locate(SphereLocator(c.src.S, c.src.mesh.F), M.S, where, Exec{});
  double off = 0.0;
  for (int32_t v = 0; v < nv; ++v) {
    const Tri& t = c.src.mesh.F[where[v].face];
    double d, b;
    plane_fit(M.source_pos[v], c.src.mesh.V[t[0]], c.src.mesh.V[t[1]], c.src.mesh.V[t[2]], d, b);
    off = std::max(off, d);
  }
  EXPECT_LT(off, 1e-9 * diag_s);
  std::printf("metamesh: N_S %d + N_T %d = %d, N_V %d, N_F %zu, depth %d, worst source error %.3g diag, "
              "Hausdorff t=0 vs source %.3g, t=1 vs target %.3g\n",
              c.src.mesh.num_vertices(), nt, c.src.mesh.num_vertices() + nt, nv, M.F.size(), M.report.depth,
              worst / diag_s, hausdorff_relative(meta0, c.src.mesh, hopt, Exec{}), hausdorff_relative(meta1, c.tgt.mesh, hopt, Exec{}));
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(Metamesh, FineSourceCoarseTarget) {
  const Case c = make_case(0, 4, 2, 1, 3, 1);  // bumpy icosphere (2562 v) onto an octahedral ellipsoid (258 v)
  const Metamesh M = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, MetameshOptions{}, Exec{});
  check_metamesh(c, M);
  EXPECT_GT(M.report.depth, 1);
  EXPECT_GT(M.report.green_splits, 0);
}

TEST(Metamesh, CoarseSourceFineTarget) {
  const Case c = make_case(1, 3, 1, 0, 4, 2);
  check_metamesh(c, build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, MetameshOptions{}, Exec{}));
}

TEST(Metamesh, SimilarSizes) {
  const Case c = make_case(0, 4, 0, 1, 5, 2);  // 2562 v vs 4098 v
  check_metamesh(c, build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, MetameshOptions{}, Exec{}));
}

TEST(Metamesh, DeterministicForAnyThreadCount) {
  const Case c = make_case(0, 5, 2, 1, 5, 1);
  const MetameshOptions opt;
  const Metamesh a = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, opt, Exec{true, 0});
  const Metamesh b = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, opt, Exec{false, 2});
  EXPECT_TRUE(same_bits(a.F, b.F));
  EXPECT_TRUE(same_bits(a.S, b.S));
  EXPECT_TRUE(same_bits(a.source_pos, b.source_pos));
  EXPECT_TRUE(same_bits(a.target_pos, b.target_pos));
  const Metamesh one = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, opt, Exec{false, 1});
  EXPECT_TRUE(same_bits(one.F, b.F));
  EXPECT_TRUE(same_bits(one.source_pos, b.source_pos));
}

// The error-driven levels (beyond the paper): a coarse target over a bumpy fine source, where the paper's
// pseudo-metamesh bridges the bumps; with the tolerance every face passes the probe test and the sampled
// Hausdorff distance drops.
TEST(Metamesh, SourceToleranceBoundsTheFaceErrors) {
  const Case c = make_case(0, 4, 2, 1, 3, 1);
  MetameshOptions paper, refined;
  paper.source_tolerance = 0.0;
  refined.source_tolerance = 0.001;
  refined.error_rounds = 20;
  const Metamesh a = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, paper, Exec{});
  const Metamesh b = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, refined, Exec{});
  check_metamesh(c, b);
  EXPECT_EQ(a.report.error_rounds, 0);
  EXPECT_GT(b.report.error_rounds, 0);
  EXPECT_EQ(b.report.faces_over_tolerance, 0);
  EXPECT_LE(b.report.max_face_error, 0.001);
  HausdorffOptions h;
  h.samples = 20000;
  const double ha = hausdorff_relative(c.src.mesh, TriMesh{a.source_pos, a.F}, h, Exec{});
  const double hb = hausdorff_relative(c.src.mesh, TriMesh{b.source_pos, b.F}, h, Exec{});
  std::printf("paper metamesh %.4g, with the tolerance %.4g (N_V %zu -> %zu)\n", ha, hb, a.S.size(), b.S.size());
  EXPECT_LT(hb, 0.5 * ha);
  EXPECT_LT(hb, 0.002);
}

TEST(Metamesh, DepthCapLeavesAValidMesh) {
  const Case c = make_case(0, 5, 0, 1, 2, 0);  // 10242 source vertices in 128 target faces
  MetameshOptions opt;
  opt.max_depth = 2;
  const Metamesh M = build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, c.tgt.S, opt, Exec{});
  EXPECT_EQ(M.report.depth, 2);
  EXPECT_GT(M.report.faces_over, 0);
  expect_closed_genus0(M.F, static_cast<int32_t>(M.S.size()));
  EXPECT_TRUE(validate_sphere_embedding(M.S, M.F, Exec{}).ok());
}

TEST(Metamesh, CoincidentPointsTerminate) {
  // refine_to_separate on arbitrary points: two identical points and a pair 1e-15 apart can never be
  // separated (the identical pair at least); refinement must stop (refused splits or the depth cap) with a valid mesh.
  const fixtures::Input tgt = fixtures::make_input(0, 2, 0, 5);
  std::vector<Vec3> P = fixtures::random_directions(300, 77);
  P.push_back(P[10]);
  P.push_back(snap_to_sphere(P[20] + Vec3(1e-15, 0, 0)));
  std::vector<Vec3> S = tgt.S, T = tgt.mesh.V;
  std::vector<Tri> F = tgt.mesh.F;
  std::vector<int32_t> twin = build_halfedges(F, static_cast<int32_t>(S.size())).twin;
  std::vector<Location> where;
  locate(SphereLocator(S, F), P, where, Exec{});
  std::vector<int32_t> loc;
  for (const Location& l : where) loc.push_back(l.face);
  const RefineStats st = refine_to_separate(S, T, F, twin, P, loc, 60, Exec{});
  EXPECT_GE(st.faces_over, 1);  // the identical pair
  std::printf("coincident: levels %d, refused %lld, faces over %lld\n", st.levels,
              static_cast<long long>(st.refused_splits), static_cast<long long>(st.faces_over));
  EXPECT_TRUE(st.refused_splits > 0 || st.levels == 60);
  expect_closed_genus0(F, static_cast<int32_t>(S.size()));
  EXPECT_TRUE(validate_sphere_embedding(S, F, Exec{}).ok()) << validate_sphere_embedding(S, F, Exec{}).summary();
  const std::vector<int32_t> twin_again = build_halfedges(F, static_cast<int32_t>(S.size())).twin;
  EXPECT_EQ(twin, twin_again);
  auto contains = [&](int32_t f, const Vec3& q) {
    const Tri& t = F[f];
    return orient_sphere(q, S[t[0]], S[t[1]]) >= 0 && orient_sphere(q, S[t[1]], S[t[2]]) >= 0 &&
           orient_sphere(q, S[t[2]], S[t[0]]) >= 0;
  };
  for (size_t i = 0; i < P.size(); ++i) EXPECT_TRUE(contains(loc[i], P[i])) << "point " << i;
  // The refined mesh has faces far below float resolution near the pair: Embree's hits there are
  // arbitrary, the exact walk must still find the lowest containing face.
  std::vector<Vec3> Q = P;
  Q.insert(Q.end(), S.begin(), S.end());
  locate(SphereLocator(S, F), Q, where, Exec{});
  for (size_t i = 0; i < Q.size(); ++i) {
    int32_t lowest = 0;
    while (!contains(lowest, Q[i])) ++lowest;
    ASSERT_EQ(where[i].face, lowest) << "query " << i;
  }
}

TEST(Metamesh, RejectsBadInputs) {
  const Case c = make_case(0, 2, 0, 1, 2, 0);
  std::vector<Vec3> short_S(c.src.S.begin(), c.src.S.end() - 1);
  try {
    build_metamesh(c.src.mesh, short_S, c.tgt.mesh, c.tgt.S, MetameshOptions{}, Exec{});
    FAIL() << "size mismatch accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("source"), std::string::npos) << e.what();
  }
  std::vector<Vec3> bad = c.tgt.S;
  bad[0] = -bad[0];
  try {
    build_metamesh(c.src.mesh, c.src.S, c.tgt.mesh, bad, MetameshOptions{}, Exec{});
    FAIL() << "invalid target embedding accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("invalid spherical embedding"), std::string::npos) << e.what();
  }
}

TEST(Metamesh, SharedModelSphereObj) {
  // Extended tier: the UV sphere of the shared corpus (real file connectivity, slivers at the poles),
  // radially projected about its bounding-box centre, as target and as source against a bumpy icosphere.
  const std::string path = std::string(MM_SHARED_MODELS) + "/sphere.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "no " << path;
  fixtures::Input uv;
  uv.mesh = read_mesh(path);
  Vec3 lo = uv.mesh.V[0], hi = uv.mesh.V[0];
  for (const Vec3& p : uv.mesh.V) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const Vec3& p : uv.mesh.V) uv.S.push_back(snap_to_sphere(p - 0.5 * (lo + hi)));
  if (!validate_sphere_embedding(uv.S, uv.mesh.F, Exec{}).ok()) GTEST_SKIP() << "sphere.obj is not star-shaped here";
  const fixtures::Input blob = fixtures::make_input(0, 4, 2, 55);
  check_metamesh({blob, uv}, build_metamesh(blob.mesh, blob.S, uv.mesh, uv.S, MetameshOptions{}, Exec{}));
  check_metamesh({uv, blob}, build_metamesh(uv.mesh, uv.S, blob.mesh, blob.S, MetameshOptions{}, Exec{}));
}
