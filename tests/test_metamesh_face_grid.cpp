// The face grid of the two-ended simplification (engine/metamesh/face_grid.hpp): a query returns every
// face whose box meets the query box, whether the face came from build() or insert(), across cell sizes
// far below and above the boxes' size, and nothing else but boxes within float rounding of meeting it.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "engine/metamesh/face_grid.hpp"

namespace mm {
namespace {

struct Boxes {
  std::vector<Vec3> lo, hi;
};

Boxes random_boxes(int n, double size, std::mt19937& rng) {
  std::uniform_real_distribution<double> at(-0.5, 0.5), extent(0.0, size);
  Boxes b;
  for (int i = 0; i < n; ++i) {
    const Vec3 lo(at(rng), at(rng), at(rng));
    b.lo.push_back(lo);
    b.hi.push_back(lo + Vec3(extent(rng), extent(rng), extent(rng)));
  }
  return b;
}

bool meets(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, double slack = 0) {
  return (a0.array() <= b1.array() + slack).all() && (b0.array() <= a1.array() + slack).all();
}

TEST(FaceGrid, QueryFindsEveryBuiltAndInsertedBoxItMeetsAndNoOther) {
  std::mt19937 rng(7);
  for (const double cell : {0.01, 0.05, 0.3}) {
    const int n = 3000;
    const Boxes built = random_boxes(n, 0.08, rng), added = random_boxes(500, 0.08, rng);
    std::vector<uint8_t> skip(n, 0);
    for (int f = 0; f < n; f += 7) skip[f] = 1;
    FaceGrid grid;
    grid.build(cell, n, skip, [&](int32_t f, Vec3& lo, Vec3& hi) { lo = built.lo[f], hi = built.hi[f]; });
    for (int i = 0; i < 500; ++i) grid.insert(n + i, added.lo[i], added.hi[i]);
    const Boxes queries = random_boxes(200, 0.1, rng);
    size_t hits = 0;
    for (int q = 0; q < 200; ++q) {
      std::set<int32_t> want, near, got;  // near: within float rounding (the grid's boxes are floats)
      for (int f = 0; f < n + 500; ++f) {
        const bool add = f >= n;
        if (!add && skip[f]) continue;
        const Vec3 &lo = add ? added.lo[f - n] : built.lo[f], &hi = add ? added.hi[f - n] : built.hi[f];
        if (meets(lo, hi, queries.lo[q], queries.hi[q])) want.insert(f);
        if (meets(lo, hi, queries.lo[q], queries.hi[q], 1e-6)) near.insert(f);
      }
      grid.query(queries.lo[q], queries.hi[q], [&](int32_t f) { got.insert(f); });
      for (int32_t f : want) ASSERT_TRUE(got.count(f)) << "cell " << cell << ", query " << q << " missed face " << f;
      for (int32_t f : got) ASSERT_TRUE(near.count(f)) << "cell " << cell << ", query " << q << " returned face " << f;
      hits += want.size();
    }
  }
}

TEST(FaceGrid, ClearEmptiesBothTheBuiltAndTheInsertedEntries) {
  std::mt19937 rng(3);
  const Boxes b = random_boxes(100, 0.1, rng);
  FaceGrid grid;
  grid.build(0.05, 100, std::vector<uint8_t>(100, 0), [&](int32_t f, Vec3& lo, Vec3& hi) { lo = b.lo[f], hi = b.hi[f]; });
  grid.insert(100, b.lo[0], b.hi[0]);
  grid.clear(0.05);
  int found = 0;
  grid.query(Vec3::Constant(-1), Vec3::Constant(1), [&](int32_t) { ++found; });
  EXPECT_EQ(found, 0);
  EXPECT_EQ(grid.built() + grid.inserted(), 0u);
}

}  // namespace
}  // namespace mm
