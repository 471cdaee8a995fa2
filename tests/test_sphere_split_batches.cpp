// Paper 3.3.3 on several cores (kernels/split_batch.hpp, engine/sphere/split_to_full.hpp): batches of
// commuting vertex splits give what the one-by-one replay gives, bitwise, faces and positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "engine/check/prepare_input.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/split_batch.hpp"

using namespace mm;

namespace {

TriMesh normalized(TriMesh m) {
  apply_pose(pca_pose(m.V, m.F), m.V);
  return m;
}

SplitMesh one_by_one(const SimplifyResult& s, int32_t nv, size_t faces) {
  SplitMesh m = make_split_mesh(s.F, nv, faces);
  const CollapseRecord& rec = s.record;
  for (size_t i = rec.size(); i-- > 0;)
    split_vertex(m, rec.removed[i], rec.kept[i], &rec.ring[rec.ring_offset[i] + 1],
                 rec.ring_offset[i + 1] - rec.ring_offset[i] - 1);
  return m;
}

// Serial against 2 and 3 threads on the tetrahedron path (the flattening's serial and parallel move
// orders differ by design, kernels/flatten.hpp; this path has none), which replays every split.
void expect_batches_equal_one_by_one(const TriMesh& m, const std::string& name) {
  SCOPED_TRACE(name);
  SphereOptions opt;
  opt.force_tetrahedron = true;
  const SphereResult serial = sphere_map(m, opt, Exec{true, 0});
  ASSERT_TRUE(serial.report.validity.ok());
  // The placements off the grid (one by one, with their 2-ring) must occur, or the test shows nothing.
  EXPECT_GT(serial.report.kernel_splits + serial.report.bisector_splits + serial.report.repaired_splits, 0);
  for (int threads : {1, 2, 3}) {
    const SphereResult par = sphere_map(m, opt, Exec{false, threads});
    EXPECT_TRUE(par.S == serial.S) << threads << " threads";
    EXPECT_EQ(par.report.splits, serial.report.splits);
    EXPECT_EQ(par.report.kernel_splits, serial.report.kernel_splits);
    EXPECT_EQ(par.report.bisector_splits, serial.report.bisector_splits);
    EXPECT_EQ(par.report.repaired_splits, serial.report.repaired_splits);
    EXPECT_EQ(par.report.relax_moves, serial.report.relax_moves);
  }
}

std::vector<int32_t> sorted_foot(const SplitBatch& b, size_t x) {
  std::vector<int32_t> f(b.foot.begin() + b.offset[x], b.foot.begin() + b.offset[x + 1]);
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  return f;
}

}  // namespace

// Each batch applied in reverse order, batch after batch, writes every face to the slot of its step:
// the faces and twins equal the one-by-one replay's, array for array. Every batch starts with the first
// step not done and keeps replay order, and its steps' footprints (k, r, k's ring now and the record
// ring) are pairwise disjoint. The parallel scan gives the serial scan's batch, footprints included.
TEST(SplitBatches, SerialAndParallelScansGiveOneBatchWhichInAnyOrderGivesTheOneByOneFaces) {
  const TriMesh m = make_irregular(make_icosphere(4), 3);
  SimplifyOptions o;
  o.use_error_rule = false;
  o.target_vertices = 4;
  const SimplifyResult s = simplify(m, o);
  ASSERT_EQ(s.vertices, 4);
  const SplitMesh ref = one_by_one(s, m.num_vertices(), m.F.size());
  const CollapseRecord& rec = s.record;
  SplitMesh dm = make_split_mesh(s.F, m.num_vertices(), m.F.size());
  dm.F.resize(m.F.size());
  dm.twin.resize(3 * m.F.size());
  std::vector<uint8_t> done(rec.size(), 0);
  SplitBatchMarks marks, serial_marks;
  marks.stamp.assign(m.num_vertices(), 0);
  serial_marks.stamp.assign(m.num_vertices(), 0);
  SplitBatch batch, serial;
  std::vector<int32_t> owner(m.num_vertices(), -1);
  size_t first = 0, batches = 0, largest = 0;
  while (first < rec.size()) {
    next_split_batch(dm, rec, done, first, rec.size(), 256, marks, batch, Exec{false, 2});
    next_split_batch(dm, rec, done, first, rec.size(), 256, serial_marks, serial, Exec{true, 0});
    ASSERT_EQ(batch.steps, serial.steps) << "batch " << batches << ": the footprints gathered side by side";
    ASSERT_EQ(batch.offset, serial.offset);
    ASSERT_EQ(batch.foot, serial.foot);
    const std::vector<int32_t>& steps = batch.steps;
    ASSERT_FALSE(steps.empty());
    EXPECT_EQ(static_cast<size_t>(steps[0]), first);
    EXPECT_TRUE(std::is_sorted(steps.begin(), steps.end()));
    for (size_t a = 0; a < steps.size(); ++a) {
      const size_t i = replay_record_index(rec, steps[a]);
      std::vector<int32_t> fp = {rec.kept[i], rec.removed[i]};
      fp.insert(fp.end(), &rec.ring[rec.ring_offset[i] + 1], &rec.ring[rec.ring_offset[i + 1]]);
      const int32_t h0 = dm.out[rec.kept[i]];
      ASSERT_GE(h0, 0);
      for (int32_t h = h0;;) {
        fp.push_back(dm.to(h));
        if ((h = dm.ccw(h)) == h0) break;
      }
      std::sort(fp.begin(), fp.end());
      fp.erase(std::unique(fp.begin(), fp.end()), fp.end());
      for (int32_t v : fp) {
        EXPECT_NE(owner[v], static_cast<int32_t>(batches)) << "vertex " << v << " in two footprints";
        owner[v] = static_cast<int32_t>(batches);
      }
      EXPECT_EQ(fp, sorted_foot(batch, a));
    }
    for (size_t x = steps.size(); x-- > 0;) {
      const size_t q = steps[x], i = replay_record_index(rec, q);
      split_vertex(dm, rec.removed[i], rec.kept[i], &rec.ring[rec.ring_offset[i] + 1],
                   rec.ring_offset[i + 1] - rec.ring_offset[i] - 1, static_cast<int32_t>(s.F.size() + 2 * q));
      done[q] = 1;
    }
    while (first < rec.size() && done[first]) ++first;
    ++batches;
    largest = std::max(largest, steps.size());
  }
  EXPECT_EQ(dm.F, ref.F);
  EXPECT_EQ(dm.twin, ref.twin);
  EXPECT_GT(largest, 32u);  // batches, not one step at a time
  EXPECT_LT(batches, rec.size() / 8);
}

TEST(SplitBatches, ParallelReplayGivesTheSerialPositionsBitwiseOnGeneratedShapes) {
  expect_batches_equal_one_by_one(normalized(make_hand(48)), "hand 48");
  expect_batches_equal_one_by_one(normalized(make_irregular(make_u_capsule(12), 5)), "irregular u capsule 12");
}

TEST(SplitBatchesShared, ParallelReplayGivesTheSerialPositionsBitwiseOnTheLargestModels) {
  const std::filesystem::path dir = MM_SHARED_MODELS;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no shared models";
  for (const char* name : {"armadillo.obj", "horse.ply"}) {
    const MorphInput in = prepare_input(read_mesh((dir / name).string()), name);
    expect_batches_equal_one_by_one(normalized(in.mesh), name);
  }
}
