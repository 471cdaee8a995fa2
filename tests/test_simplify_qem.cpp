// Paper 3.2 QEM simplification: topology kept at every target, the collapse record replays back to the
// exact input face set, the ring convention of CollapseRecord, the T_err stopping rule, determinism,
// the serial path against the parallel one, simplify_further down to a tetrahedron, and compact.
#include <gtest/gtest.h>

#include <iostream>

#include "engine/check/hausdorff.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"
#include "tests/simplify_util.hpp"

using namespace mm;

namespace {

TriMesh normalized_blob(int levels) {
  TriMesh m = test::make_blob(levels);
  apply_pose(pca_pose(m.V, m.F), m.V);
  return m;
}

void expect_valid(const SimplifyResult& s, int32_t vertices) {
  const test::Topology t = test::topology(s.V, s.F);
  EXPECT_TRUE(t.closed_manifold);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.vertices, vertices);
  EXPECT_EQ(s.vertices, vertices);
  EXPECT_EQ(static_cast<int64_t>(s.F.size()), 2 * vertices - 4);
  EXPECT_GT(t.min_quality, 1e-3);
}

// Faces around r in F, as the CCW ring starting at k, or empty if r's faces do not form one fan.
std::vector<int32_t> ring_of(const std::vector<Tri>& F, int32_t r, int32_t k) {
  std::vector<std::pair<int32_t, int32_t>> fan;  // (a, b) for face (r, a, b)
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i)
      if (t[i] == r) fan.push_back({t[(i + 1) % 3], t[(i + 2) % 3]});
  std::vector<int32_t> ring{k};
  while (ring.size() < fan.size()) {
    auto it = std::find_if(fan.begin(), fan.end(), [&](auto& e) { return e.first == ring.back(); });
    if (it == fan.end()) return {};
    ring.push_back(it->second);
  }
  auto last = std::find_if(fan.begin(), fan.end(), [&](auto& e) { return e.first == ring.back(); });
  if (last == fan.end() || last->second != k) return {};
  return ring;
}

// s's record replays back to m's faces and positions; before each of `samples` collapses spread over
// it (the state replay_splits(s, i)), r's fan is the recorded ring.
void expect_replays_back(const TriMesh& m, const SimplifyResult& s, size_t samples) {
  const CollapseRecord& rec = s.record;
  ASSERT_EQ(rec.ring_offset.size(), rec.size() + 1);
  EXPECT_EQ(test::canonical(replay_splits(s)), test::canonical(m.F));
  for (size_t i = 0; i < rec.size(); i += std::max<size_t>(1, rec.size() / samples)) {
    const std::vector<Tri> F = replay_splits(s, i);
    EXPECT_EQ(F.size(), s.F.size() + 2 * (rec.size() - i));
    const std::vector<int32_t> want(rec.ring.begin() + rec.ring_offset[i], rec.ring.begin() + rec.ring_offset[i + 1]);
    EXPECT_EQ(ring_of(F, rec.removed[i], rec.kept[i]), want) << "collapse " << i;
  }
  std::vector<Vec3> V = s.V;
  for (size_t i = rec.size(); i-- > 0;) {
    EXPECT_EQ(V[rec.kept[i]], rec.kept_after[i]);
    V[rec.kept[i]] = rec.kept_before[i];
    V[rec.removed[i]] = rec.removed_pos[i];
  }
  EXPECT_EQ(V, m.V);
}

SimplifyOptions to_count(int32_t n) {
  SimplifyOptions o;
  o.target_vertices = n;
  o.use_error_rule = false;
  return o;
}

SimplifyOptions chunked(SimplifyOptions o) {
  o.chunked = true;
  return o;
}

}  // namespace

TEST(Simplify, TopologyKeptAtTargets) {
  const TriMesh m = normalized_blob(5);
  for (int32_t n : {2000, 500}) {
    const SimplifyResult s = simplify(m, to_count(n));
    EXPECT_EQ(s.stop, StopReason::TargetReached);
    expect_valid(s, n);
    EXPECT_EQ(static_cast<int32_t>(s.record.size()), m.num_vertices() - n);
  }
}

TEST(Simplify, ReplayRestoresInputFacesAndRingsMatch) {
  const TriMesh m = normalized_blob(4);
  expect_replays_back(m, simplify(m, to_count(300)), 23);
}

TEST(Simplify, ErrorRuleStopsAtABlockBoundary) {
  const TriMesh m = normalized_blob(5);
  SimplifyOptions o;  // window 100; T_err lower than the paper's: the smooth blob stays below 0.0025
  o.max_error = 1e-6;
  const SimplifyResult s = simplify(m, o);
  EXPECT_EQ(s.stop, StopReason::ErrorThreshold);
  EXPECT_GT(s.last_mse, o.max_error);
  EXPECT_EQ(s.record.size() % o.window, 0u);
  EXPECT_GT(s.vertices, 4);
  expect_valid(s, s.vertices);
  // The result is M', the version a plain count target reaches.
  const SimplifyResult t = simplify(m, to_count(s.vertices));
  EXPECT_EQ(test::canonical(t.F), test::canonical(s.F));
  EXPECT_EQ(t.V, s.V);
  EXPECT_EQ(t.record.ring, s.record.ring);
  EXPECT_EQ(test::canonical(replay_splits(s)), test::canonical(m.F));
  // A looser threshold goes further; a count target above the rule's stop wins.
  o.max_error = 1e-5;
  EXPECT_LT(simplify(m, o).vertices, s.vertices);
  o.target_vertices = s.vertices + 350;
  const SimplifyResult u = simplify(m, o);
  EXPECT_EQ(u.stop, StopReason::TargetReached);
  EXPECT_EQ(u.vertices, s.vertices + 350);
  std::printf("blob %d V: error rule stops at %d vertices (block MSE %.3g)\n", m.num_vertices(), s.vertices,
              s.last_mse);
}

TEST(Simplify, Deterministic) {
  const TriMesh m = normalized_blob(4);
  const SimplifyResult a = simplify(m, to_count(400)), b = simplify(m, to_count(400));
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.record.removed, b.record.removed);
  EXPECT_EQ(a.record.ring, b.record.ring);
}

// The parallel path computes the edges' costs side by side; the collapses, their order and every bit of
// the result must be the serial path's, through the batch passes, the queue and the error rule.
TEST(Simplify, SerialAndParallelGiveTheSameResultBitwise) {
  const TriMesh m = normalized_blob(5);
  SimplifyOptions rule;  // T_err 0.0025, window 100
  for (const SimplifyOptions& o : {to_count(6000), to_count(300), rule}) {
    const SimplifyResult a = simplify(m, o, Exec{true, 0}), b = simplify(m, o, Exec{false, 2});
    EXPECT_EQ(a.stop, b.stop);
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.F, b.F);
    EXPECT_EQ(a.V, b.V);
    EXPECT_EQ(a.record.removed, b.record.removed);
    EXPECT_EQ(a.record.kept_after, b.record.kept_after);
    EXPECT_EQ(a.record.ring, b.record.ring);
    EXPECT_EQ(a.last_mse, b.last_mse);
  }
}

// A mesh of 65536 vertices or more runs its first batch passes in chunks side by side (simplify.cpp):
// the chunks' collapses, their merge and the border sequence after them must be the same on the serial
// path and on the parallel one whatever its thread count, with a count target inside a pass (the
// chunks' caps) and with the error rule failing inside one.
TEST(Simplify, ChunkedPassesGiveTheSameResultBitwiseOnEveryPath) {
  const TriMesh m = normalized_blob(7);
  ASSERT_GE(m.num_vertices(), 65536);
  SimplifyOptions rule;
  rule.max_error = 3e-9;  // fails in the second pass, among the chunks
  for (const SimplifyOptions& o : {chunked(to_count(20000)), chunked(to_count(100000)), chunked(rule)}) {
    const SimplifyResult a = simplify(m, o, Exec{true, 0});
    for (int threads : {1, 2}) {
      const SimplifyResult b = simplify(m, o, Exec{false, threads});
      EXPECT_EQ(a.stop, b.stop) << threads;
      EXPECT_EQ(a.vertices, b.vertices) << threads;
      EXPECT_EQ(a.F, b.F) << threads;
      EXPECT_EQ(a.V, b.V) << threads;
      EXPECT_EQ(a.record.removed, b.record.removed) << threads;
      EXPECT_EQ(a.record.kept_after, b.record.kept_after) << threads;
      EXPECT_EQ(a.record.ring, b.record.ring) << threads;
      EXPECT_EQ(a.last_mse, b.last_mse) << threads;
    }
  }
}

// SimplifyOptions::chunked is an option: without it a large mesh takes the plain passes (so the tests
// above exercise the chunks: their result differs), and a paper-size mesh takes them either way.
TEST(Simplify, ChunkedPassesAreTakenOnlyWhenAskedAndOnLargeMeshes) {
  const TriMesh large = normalized_blob(7), small = normalized_blob(5);
  EXPECT_NE(simplify(large, to_count(20000)).V, simplify(large, chunked(to_count(20000))).V);
  const SimplifyResult a = simplify(small, to_count(2000)), b = simplify(small, chunked(to_count(2000)));
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
}

// The chunks' records, merged in chunk order, are one valid collapse sequence: it replays back to the
// input's faces and positions, and before each sampled collapse r's fan is the recorded ring. Pinned
// vertices stay, unmoved, in the chunks as in the queue.
TEST(Simplify, ChunkedPassesKeepTopologyAndPinsAndReplayBackToTheInput) {
  const TriMesh m = normalized_blob(7);
  SimplifyOptions o = chunked(to_count(20000));
  o.pinned = {0, 7, 50000, 120000, m.num_vertices() - 1};
  const SimplifyResult s = simplify(m, o);
  EXPECT_EQ(s.stop, StopReason::TargetReached);
  expect_valid(s, 20000);
  for (int32_t v : o.pinned) {
    EXPECT_TRUE(s.alive[v]) << v;
    EXPECT_EQ(s.V[v], m.V[v]) << v;
  }
  ASSERT_EQ(static_cast<int32_t>(s.record.size()), m.num_vertices() - 20000);
  expect_replays_back(m, s, 3);
}

// The error rule failing in a chunk's block: the run stops there, with every later chunk's collapses of
// that pass undone, and the result is still a valid mesh that replays back to the input.
TEST(Simplify, ErrorRuleFailingInAChunkStopsWithAValidMesh) {
  const TriMesh m = normalized_blob(7);
  SimplifyOptions o = chunked({});
  o.max_error = 1e-9;  // fails in the first pass
  const SimplifyResult s = simplify(m, o);
  EXPECT_EQ(s.stop, StopReason::ErrorThreshold);
  EXPECT_GT(s.last_mse, o.max_error);
  EXPECT_GT(s.vertices, m.num_vertices() / 2);  // inside the first pass, which takes about half
  EXPECT_LT(s.vertices, m.num_vertices());
  expect_valid(s, s.vertices);
  EXPECT_EQ(test::canonical(replay_splits(s)), test::canonical(m.F));
}

// SimplifyOptions::record = false (the reduction of a dense morph input): the same mesh, through the
// plain and the chunked passes and the queue, with no record; the error rule, which undoes blocks from
// the record, refuses it.
TEST(Simplify, WithoutRecordGivesTheSameMeshAndNoRecord) {
  for (int levels : {5, 7}) {
    const TriMesh m = normalized_blob(levels);
    SimplifyOptions o = chunked(to_count(3000));
    const SimplifyResult a = simplify(m, o);
    o.record = false;
    const SimplifyResult b = simplify(m, o);
    EXPECT_EQ(a.F, b.F) << levels;
    EXPECT_EQ(a.V, b.V) << levels;
    EXPECT_EQ(a.alive, b.alive) << levels;
    EXPECT_EQ(b.record.size(), 0u);
    EXPECT_TRUE(b.record.ring.empty());
  }
  SimplifyOptions rule;
  rule.record = false;
  EXPECT_THROW(simplify(normalized_blob(3), rule), InternalError);
}

// SimplifyOptions::pinned (the feature points of a reduced morph input): no collapse removes or moves
// them, through the batch passes and the queue.
TEST(Simplify, PinnedVerticesAreNeitherRemovedNorMoved) {
  const TriMesh m = normalized_blob(5);
  SimplifyOptions o = to_count(300);
  o.pinned = {0, 7, 1000, m.num_vertices() - 1};
  const SimplifyResult s = simplify(m, o);
  expect_valid(s, 300);
  for (int32_t v : o.pinned) {
    EXPECT_TRUE(s.alive[v]) << v;
    EXPECT_EQ(s.V[v], m.V[v]) << v;
  }
  const SimplifyResult free = simplify(m, to_count(300));
  EXPECT_FALSE(free.alive[0] && free.alive[7] && free.alive[1000] && free.alive[m.num_vertices() - 1])
      << "the blob keeps these vertices unpinned too: the test shows nothing";
}

TEST(Simplify, FurtherReachesTetrahedron) {
  const TriMesh m = normalized_blob(4);
  SimplifyResult s = simplify(m, to_count(600));
  simplify_further(s, to_count(4));
  EXPECT_EQ(s.stop, StopReason::TargetReached);
  expect_valid(s, 4);
  EXPECT_EQ(test::canonical(replay_splits(s)), test::canonical(m.F));
  std::vector<int32_t> to_input;
  const TriMesh c = compact(s, to_input);
  ASSERT_EQ(c.num_vertices(), 4);
  for (int32_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(s.alive[to_input[i]]);
    EXPECT_EQ(c.V[i], s.V[to_input[i]]);
  }
}

TEST(Simplify, FurtherFallbackOnCollapsedGeometry) {
  // All positions equal: every face normal is zero, so every collapse fails the geometric checks and only
  // the topology-only fallback of simplify_further gets through.
  TriMesh m = test::make_blob(3);
  for (Vec3& p : m.V) p = Vec3(0.5, 0.5, 0.5);
  SimplifyResult s = simplify(m, to_count(4));
  EXPECT_EQ(s.stop, StopReason::NoValidCollapse);
  EXPECT_EQ(s.vertices, m.num_vertices());
  simplify_further(s, to_count(4));
  EXPECT_EQ(s.stop, StopReason::TargetReached);
  EXPECT_EQ(s.vertices, 4);
  EXPECT_EQ(s.F.size(), 4u);
  EXPECT_EQ(test::canonical(replay_splits(s)), test::canonical(m.F));
}

TEST(Simplify, ReplayRejectsMismatchedRecord) {
  const TriMesh m = normalized_blob(2);
  SimplifyResult s = simplify(m, to_count(50));
  s.F = m.F;
  EXPECT_THROW(replay_splits(s), InternalError);
  EXPECT_THROW(replay_splits(s, s.record.size() + 1), InternalError);
}

TEST(Simplify, TopologyCheckerCatchesDefects) {
  // Two tetrahedra sharing vertex 0: every edge has two faces, but vertex 0 has two fans.
  const std::vector<Vec3> V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  std::vector<Tri> F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}};
  EXPECT_FALSE(test::topology(V, F).closed_manifold);
  F.resize(4);
  EXPECT_TRUE(test::topology(V, F).closed_manifold);
  EXPECT_EQ(test::topology(V, F).euler, 2);
  F.pop_back();
  EXPECT_FALSE(test::topology(V, F).closed_manifold);
}

// Regression (1M-face plate and hand: vertex splits found no room on the sphere): plain QEM collapses a
// flat side for free into a fan of needles; the length term decimates it evenly.
TEST(Simplify, LengthTermKeepsFlatSidesFromNeedleFans) {
  TriMesh m = make_shape("plate", 12);
  apply_pose(pca_pose(m.V, m.F), m.V);
  auto needles = [&](double w) {
    SimplifyOptions opt;
    opt.target_vertices = 300;
    opt.use_error_rule = false;
    opt.length_weight = w;
    const SimplifyResult s = simplify(m, opt);
    expect_valid(s, 300);
    int64_t n = 0;  // faces with quality (4 sqrt 3 area / sum of squared edges) below 0.1
    for (const Tri& f : s.F) n += test::topology(s.V, {f}).min_quality < 0.1;
    return n;
  };
  const int64_t plain = needles(0.0), even = needles(0.01);
  std::cout << "plate: needle faces, plain QEM " << plain << ", length term " << even << "\n";
  EXPECT_LT(2 * even, plain);
}

// Regression: the kept vertex's merged quadric was stored only after its edges were re-costed, so they
// were queued with the kept vertex's old quadric (r's planes missing) and cheap-looking collapses of
// curved regions went first. On Spot (shipped, CC0) reduced to 2500 vertices that gave a two-sided
// Hausdorff distance of 0.17% of the bbox diagonal; with the costs right it is 0.05%.
TEST(Simplify, StaleQuadricCostsRegressionOnSpot) {
  TriMesh m = prepare_input(read_mesh(std::string(MM_TEST_DATA) + "/models/spot.obj"), "spot.obj").mesh;
  apply_pose(pca_pose(m.V, m.F), m.V);
  SimplifyOptions opt;
  opt.target_vertices = 2500;
  opt.use_error_rule = false;
  const SimplifyResult s = simplify(m, opt);
  std::vector<int32_t> to_input;
  const TriMesh c = compact(s, to_input);
  ASSERT_EQ(c.num_vertices(), 2500);
  EXPECT_LT(hausdorff_relative(m, c, HausdorffOptions{}, Exec{}), 0.001);
}
