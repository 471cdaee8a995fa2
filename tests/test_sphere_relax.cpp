// Sphere relaxation: serial reference and TBB path bitwise equal (a small level's many sweeps too, and
// beside busy threads), proper colouring, validity kept, deterministic whole stage.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "engine/gen/shapes.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/relax.hpp"
#include "kernels/split_mesh.hpp"

using namespace mm;

namespace {

TriMesh normalized(TriMesh m) {
  apply_pose(pca_pose(m.V, m.F), m.V);
  return m;
}

RelaxGraph graph_of(const TriMesh& m) {
  RelaxGraph g;
  std::vector<int32_t> row_of(m.num_vertices());
  relax_graph(make_split_mesh(m.F, m.num_vertices(), m.F.size()), g, row_of);
  return g;
}

SphereResult unrelaxed(const TriMesh& m) {
  SphereOptions opt;
  opt.relax = false;
  opt.force_tetrahedron = true;
  return sphere_map(m, opt, Exec{});
}

// A small level (under 200 vertices) relaxed for 300 sweeps toward the Area target, and its serial result.
struct SmallLevel {
  const TriMesh m = normalized(make_irregular(make_icosphere(2), 4));
  const SphereResult base = unrelaxed(m);
  const RelaxGraph g = graph_of(m);
  RelaxParams p{.sweeps = 300, .target = RelaxTarget::Area, .V3 = &m.V};
  std::vector<Vec3> serial = base.S;
  const int64_t moves = relax_sphere(serial, g, p, Exec{true, 0});
};

}  // namespace

TEST(Relax, ColouringIsProper) {
  const TriMesh m = make_irregular(make_icosphere(3), 2);
  const RelaxGraph g = graph_of(m);
  std::vector<int32_t> cls(m.num_vertices(), -1);
  for (size_t c = 0; c + 1 < g.class_offset.size(); ++c)
    for (int32_t o = g.class_offset[c]; o < g.class_offset[c + 1]; ++o) cls[g.verts[g.order[o]]] = int32_t(c);
  for (size_t i = 0; i < g.verts.size(); ++i) {
    ASSERT_GE(cls[g.verts[i]], 0);
    for (int32_t e = g.offset[i]; e < g.offset[i + 1]; ++e) ASSERT_NE(cls[g.verts[i]], cls[g.nbr[e]]);
  }
}

// The rings are gathered side by side on the parallel path (chunks of 4096 rows: icosphere 6 has 40962
// vertices): the same rows, rings and classes as the serial gathering, on one, two and all threads.
TEST(Relax, GraphGatheredSideBySideIsTheSerialGraph) {
  const TriMesh m = make_irregular(make_icosphere(6), 2);
  const SplitMesh sm = make_split_mesh(m.F, m.num_vertices(), m.F.size());
  std::vector<int32_t> row_of(m.num_vertices());
  RelaxGraph a;
  relax_graph(sm, a, row_of, Exec{true, 0});
  for (int threads : {1, 2, 0}) {
    RelaxGraph b;
    relax_graph(sm, b, row_of, Exec{false, threads});
    EXPECT_EQ(a.verts, b.verts) << threads;
    EXPECT_EQ(a.offset, b.offset) << threads;
    EXPECT_EQ(a.nbr, b.nbr) << threads;
    EXPECT_EQ(a.order, b.order) << threads;
    EXPECT_EQ(a.class_offset, b.class_offset) << threads;
  }
}

TEST(Relax, SerialAndParallelBitwiseEqualAndValid) {
  const TriMesh m = normalized(make_u_capsule(12));
  const SphereResult base = unrelaxed(m);
  const RelaxGraph g = graph_of(m);
  for (RelaxTarget target : {RelaxTarget::Uniform, RelaxTarget::Area}) {
    RelaxParams p;
    p.sweeps = 5;
    p.target = target;
    p.V3 = &m.V;
    std::vector<Vec3> a = base.S, b = base.S;
    const int64_t ma = relax_sphere(a, g, p, Exec{true, 0});
    const int64_t mb = relax_sphere(b, g, p, Exec{false, 0});
    EXPECT_EQ(ma, mb);
    EXPECT_GT(ma, 0);
    for (size_t v = 0; v < a.size(); ++v) ASSERT_EQ(a[v], b[v]) << v;
    EXPECT_TRUE(validate_sphere_embedding(a, m.F, Exec{}).ok());
  }
}

// A small level relaxed for many sweeps, as the replay's first levels are (budget / vertices sweeps):
// the parallel path's classes of about 25 rows are cut into chunks that the threads share, class after
// class, and the result is the serial one bitwise on 1, 2 and 3 threads.
TEST(Relax, SmallLevelWithManySweepsIsBitwiseTheSerialOneOnOneTwoAndThreeThreads) {
  const SmallLevel l;
  ASSERT_LT(l.g.verts.size(), 200u);
  EXPECT_GT(l.moves, 1000);
  EXPECT_TRUE(validate_sphere_embedding(l.serial, l.m.F, Exec{}).ok());
  for (int threads : {1, 2, 3}) {
    std::vector<Vec3> S = l.base.S;
    EXPECT_EQ(relax_sphere(S, l.g, l.p, Exec{false, threads}), l.moves) << threads << " threads";
    EXPECT_EQ(S, l.serial) << threads << " threads";
  }
}

// Threads that lose their core to other work in the middle of an item (two busy loops beside three
// lanes on this machine's cores): a lane that waits too long goes on alone, and the result is still the
// serial one bitwise.
TEST(Relax, LanesThatLoseTheirCoreToBusyNeighboursStillGiveTheSerialResult) {
  const SmallLevel l;
  std::atomic<bool> stop{false};
  std::vector<std::thread> busy;
  for (int i = 0; i < 2; ++i)
    busy.emplace_back([&] {
      while (!stop.load(std::memory_order_relaxed)) {
      }
    });
  std::vector<std::vector<Vec3>> runs(4, l.base.S);
  std::vector<int64_t> counts;
  for (std::vector<Vec3>& S : runs) counts.push_back(relax_sphere(S, l.g, l.p, Exec{false, 3}));
  stop = true;
  for (std::thread& t : busy) t.join();
  for (size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(counts[i], l.moves) << "run " << i;
    EXPECT_EQ(runs[i], l.serial) << "run " << i;
  }
}

// The relaxation kernel applies the thread count itself: its colour-class loop bodies run in an arena of
// exactly that many slots, and the moves do not depend on it.
TEST(Relax, KernelRunsUnderTheRequestedThreadCount) {
  const TriMesh m = normalized(make_u_capsule(12));
  const SphereResult base = unrelaxed(m);
  const RelaxGraph g = graph_of(m);
  RelaxParams p;
  p.target = RelaxTarget::Area;
  p.V3 = &m.V;
  std::vector<Vec3> ref;
  for (int threads : {1, 2, 3}) {
    std::atomic<int> lo{1 << 30}, hi{0};
    for_each_color_class(g, Exec{false, threads}, [&](int32_t, int32_t) {
      const int c = tbb::this_task_arena::max_concurrency();
      lo = std::min(lo.load(), c);
      hi = std::max(hi.load(), c);
    });
    EXPECT_EQ(lo.load(), threads);
    EXPECT_EQ(hi.load(), threads);
    std::vector<Vec3> S = base.S;
    relax_sphere(S, g, p, Exec{false, threads});
    if (ref.empty()) ref = S;
    EXPECT_EQ(S, ref) << threads << " threads";
  }
}

// The whole sphere stage: on the parallel path bitwise the same for any thread count; serial and parallel
// bitwise the same where no kernel batches differently (the tetrahedron path: no flattening), and both
// valid where the flattening runs (its serial and parallel move orders differ, kernels/flatten.hpp: on
// this tube the serial flattening even fails and falls back to the tetrahedron).
TEST(Relax, WholeStageDeterministicAcrossThreadCountsAndPaths) {
  const TriMesh m = normalized(make_spiral_tube(10, 2.0));
  for (bool tetrahedron : {false, true}) {
    SCOPED_TRACE(tetrahedron ? "tetrahedron path" : "paper path");
    SphereOptions opt;
    opt.relax_target = RelaxTarget::Area;
    opt.force_tetrahedron = tetrahedron;
    const SphereResult serial = sphere_map(m, opt, Exec{true, 0});
    const SphereResult two = sphere_map(m, opt, Exec{false, 2});
    const SphereResult one = sphere_map(m, opt, Exec{false, 1});
    EXPECT_EQ(two.report.path, tetrahedron ? "tetrahedron fallback" : "paper");
    EXPECT_TRUE(serial.report.validity.ok());
    EXPECT_TRUE(two.report.validity.ok());
    EXPECT_EQ(one.S, two.S);
    if (tetrahedron) {
      EXPECT_EQ(serial.S, two.S);
    }
  }
}
