// Surface defects (engine/check/surface_defects.hpp) on hand-built configurations whose answer is known
// exactly: CGAL's rules at shared vertices and edges, coplanar overlap, touching, a vertex pushed through
// a closed mesh, exactly and nearly degenerate faces, folds; the tree never misses a pair (against all
// pairs); serial equals parallel, for every thread count, on a mesh split over many chunks.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "engine/check/surface_defects.hpp"
#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "kernels/tri_tri.hpp"

using namespace mm;

namespace {

using Pairs = std::vector<std::pair<int32_t, int32_t>>;

const Exec kSerial{true, 0}, kParallel{false, 0};

int64_t intersections(const TriMesh& m, Pairs* pairs = nullptr) {
  return count_self_intersections(m.V, m.F, kSerial, pairs);
}

// Every pair of distinct faces by the exact face rule, collinear faces as (f, f): the reference the tree
// must reproduce.
Pairs all_pairs(const TriMesh& m) {
  Pairs out;
  const int32_t n = m.num_faces();
  std::vector<bool> flat(n);
  for (int32_t f = 0; f < n; ++f) {
    flat[f] = collinear(m.V[m.F[f][0]], m.V[m.F[f][1]], m.V[m.F[f][2]]);
    if (flat[f]) out.emplace_back(f, f);
  }
  for (int32_t f = 0; f < n; ++f)
    for (int32_t g = f + 1; g < n; ++g)
      if (!flat[f] && !flat[g] && faces_intersect(m.V.data(), m.F[f], m.F[g])) out.emplace_back(f, g);
  std::sort(out.begin(), out.end());
  return out;
}

// The icosphere with vertex v moved to `to`.
TriMesh moved(int levels, int32_t v, const Vec3& to) {
  TriMesh m = make_icosphere(levels);
  m.V[v] = to;
  return m;
}

TEST(SurfaceDefects, FacesTouchingOnlyAtASharedVertexAreNotCounted) {
  // Two triangles in different planes with the common corner 0 (a bow tie in 3D), and a flat bow tie.
  TriMesh m{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0.5}, {-1, -1, 0.5}}, {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_EQ(intersections(m), 0);
  m.V[3].z() = m.V[4].z() = 0.0;
  EXPECT_EQ(intersections(m), 0);
  // The same corner as two coincident vertices of different indices: CGAL counts the touch.
  m.V.push_back(m.V[0]);
  m.F[1][0] = 5;
  EXPECT_EQ(intersections(m), 1);
}

TEST(SurfaceDefects, FacesSharingAVertexThatOverlapElsewhereAreCounted) {
  // Coplanar, both corners at 0, the second's sector inside the first's: they overlap near 0.
  const TriMesh m{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.2, 0}, {0.2, 1, 0}}, {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_EQ(intersections(m), 1);
  // Not coplanar: the second face pierces the first along a segment from the shared corner.
  const TriMesh p{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 1, -1}, {1, 1, 1}}, {{0, 1, 2}, {0, 3, 4}}};
  EXPECT_EQ(intersections(p), 1);
}

TEST(SurfaceDefects, SharedEdgeCountsOnlyWhenFoldedFlatOntoEachOther) {
  // Faces (0, 1, 2) and (1, 0, 3) share the edge 0-1.
  TriMesh m{{{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.3, 0.6, 0}}, {{0, 1, 2}, {1, 0, 3}}};
  EXPECT_EQ(intersections(m), 1);  // coplanar, 3 on the side of 2: folded flat onto each other
  m.V[3].y() = -0.6;
  EXPECT_EQ(intersections(m), 0);  // coplanar, opposite sides: a flat surface
  m.V[3] = Vec3(0.3, 0.6, 1e-12);
  EXPECT_EQ(intersections(m), 0);  // almost folded flat, but not coplanar: CGAL does not count it
  EXPECT_EQ(count_folded_edges(m.V, m.F, kSerial), 1);
}

TEST(SurfaceDefects, CoplanarOverlapAndTouchAreCountedAndAGapIsNot) {
  TriMesh m{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {3, 0.5, 0}, {0.5, 3, 0}}, {{0, 1, 2}, {3, 4, 5}}};
  EXPECT_EQ(intersections(m), 1);  // overlap
  m.V[3] = Vec3(1, 1, 0), m.V[4] = Vec3(3, 1, 0), m.V[5] = Vec3(1, 3, 0);
  EXPECT_EQ(intersections(m), 1);  // a corner exactly on the hypotenuse x + y = 2
  m.V[3].x() = std::nextafter(1.0, 2.0);
  EXPECT_EQ(intersections(m), 0);  // one ulp beyond it
  // One inside the other, no edges crossing.
  const TriMesh in{{{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}}, {{0, 1, 2}, {3, 4, 5}}};
  EXPECT_EQ(intersections(in), 1);
}

TEST(SurfaceDefects, TouchingAcrossPlanesIsDecidedExactly) {
  // A vertical triangle whose lowest corner is on the inside of a horizontal one at z = 1.
  TriMesh m{{{0, 0, 1}, {2, 0, 1}, {0, 2, 1}, {0.5, 0.5, 1}, {0.5, 0.5, 2}, {1, 0.5, 2}}, {{0, 1, 2}, {3, 4, 5}}};
  EXPECT_EQ(intersections(m), 1);
  m.V[3].z() = std::nextafter(1.0, 2.0);  // one ulp above: a gap
  EXPECT_EQ(intersections(m), 0);
  m.V[3].z() = std::nextafter(1.0, 0.0);  // one ulp below: a crossing
  EXPECT_EQ(intersections(m), 1);
}

TEST(SurfaceDefects, VertexPushedThroughTheOppositeSideOfASphereIntersectsOnlyItsStar) {
  const TriMesh clean = make_icosphere(3);
  EXPECT_EQ(intersections(clean), 0);
  const TriMesh m = moved(3, 0, -1.3 * clean.V[0]);  // through the centre and out the far side
  Pairs pairs;
  const int64_t n = intersections(m, &pairs);
  EXPECT_GT(n, 0);
  EXPECT_EQ(pairs, all_pairs(m));
  for (const auto& [f, g] : pairs) {
    const bool star_f = std::count(m.F[f].begin(), m.F[f].end(), 0) > 0;
    const bool star_g = std::count(m.F[g].begin(), m.F[g].end(), 0) > 0;
    EXPECT_TRUE(star_f || star_g) << f << " " << g;
  }
}

TEST(SurfaceDefects, CollinearFaceCountsOnceAsItselfAndASliverIsTested) {
  // A strip of two faces; the second's corner 3 on the line through 1 and 2 exactly, then nearly.
  TriMesh m{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, -1, 0}}, {{0, 1, 2}, {1, 3, 2}}};
  Pairs pairs;
  EXPECT_EQ(intersections(m, &pairs), 1);
  EXPECT_EQ(pairs, (Pairs{{1, 1}}));
  EXPECT_EQ(count_folded_edges(m.V, m.F, kSerial), 0);  // no normal: not a fold
  m.V[3].x() = std::nextafter(2.0, 3.0);  // a sliver beyond the edge 1-2: a flat, unfolded strip
  EXPECT_EQ(intersections(m, &pairs), 0);
  m.V[3].x() = std::nextafter(2.0, 1.0);  // a sliver folded back over the first face: coplanar overlap
  EXPECT_EQ(intersections(m, &pairs), 1);
  EXPECT_EQ(pairs, (Pairs{{0, 1}}));
  // Repeated indices are collinear too.
  const TriMesh r{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 0, 1}}};
  EXPECT_EQ(intersections(r, &pairs), 1);
  EXPECT_EQ(pairs, (Pairs{{1, 1}}));
}

TEST(SurfaceDefects, FoldedEdgesOnAHandMadeFold) {
  // Faces (0, 1, 2) and (1, 3, 2); corner 3 turned about the edge 1-2 by theta from the flat strip, so the
  // normals' dot product is cos(theta).
  auto folds = [](double theta, double threshold) {
    const double c = std::cos(theta), s = std::sin(theta);
    const TriMesh m{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5 + 0.5 * c, 0.5 + 0.5 * c, std::sqrt(0.5) * s}},
                    {{0, 1, 2}, {1, 3, 2}}};
    return count_folded_edges(m.V, m.F, kSerial, threshold);
  };
  EXPECT_EQ(folds(0.0, -0.9), 0);  // flat
  EXPECT_EQ(folds(2.9, -0.9), 1);  // dot -0.971
  EXPECT_EQ(folds(2.6, -0.9), 0);  // dot -0.857
  EXPECT_EQ(folds(2.6, -0.8), 1);
  // A closed pillow (one triangle, both sides): all three edges fold completely; a tetrahedron: none.
  const TriMesh pillow{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}}};
  EXPECT_EQ(count_folded_edges(pillow.V, pillow.F, kSerial), 3);
  const TriMesh tet{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}};
  EXPECT_EQ(count_folded_edges(tet.V, tet.F, kSerial), 0);
  // An edge of three faces is not interior, however folded.
  const TriMesh fan{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0.1}, {0, 0, -0.1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
  EXPECT_EQ(count_folded_edges(fan.V, fan.F, kSerial), 0);
}

TEST(SurfaceDefects, BadIndicesAndNonFiniteVerticesAreErrors) {
  TriMesh m{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}}};
  EXPECT_THROW(count_self_intersections(m.V, m.F, kSerial), Error);
  EXPECT_THROW(count_folded_edges(m.V, m.F, kParallel), Error);
  m.F[0][2] = 2;
  m.V[2].x() = NAN;
  EXPECT_THROW(count_self_intersections(m.V, m.F, kParallel), Error);
}

// A level-L icosphere with every vertex moved by a random vector of up to `amount` edge lengths per
// coordinate: many intersections everywhere.
TriMesh crumpled(int levels, double amount, uint64_t seed) {
  TriMesh m = make_icosphere(levels);
  const double edge = (m.V[m.F[0][0]] - m.V[m.F[0][1]]).norm();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amount * edge, amount * edge);
  for (Vec3& p : m.V) p += Vec3(u(rng), u(rng), u(rng));
  return m;
}

TEST(SurfaceDefects, TreeFindsExactlyThePairsOfTheAllPairsScan) {
  for (uint64_t seed : {1, 2, 3}) {
    const TriMesh m = crumpled(3, 0.6, seed);
    Pairs pairs;
    intersections(m, &pairs);
    EXPECT_GT(pairs.size(), 10u);
    EXPECT_EQ(pairs, all_pairs(m)) << "seed " << seed;
  }
}

TEST(SurfaceDefects, SerialEqualsParallelForEveryThreadCount) {
  const TriMesh m = crumpled(6, 0.6, 7);  // 81,920 faces: tens of tasks
  Pairs ref;
  const int64_t n = count_self_intersections(m.V, m.F, kSerial, &ref);
  const int64_t folds = count_folded_edges(m.V, m.F, kSerial);
  ASSERT_GT(n, 1000);
  ASSERT_GT(folds, 100);
  EXPECT_EQ(static_cast<int64_t>(ref.size()), n);
  EXPECT_TRUE(std::is_sorted(ref.begin(), ref.end()));
  for (int threads : {1, 2, 3, 8}) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    Pairs p;
    EXPECT_EQ(count_self_intersections(m.V, m.F, kParallel, &p), n) << threads;
    EXPECT_EQ(p, ref) << threads;
    EXPECT_EQ(count_folded_edges(m.V, m.F, kParallel), folds) << threads;
    const SurfaceDefects d = surface_defects(m.V, m.F, kParallel);
    EXPECT_EQ(d.folded_edges, folds);
    EXPECT_EQ(d.self_intersecting_pairs, n);
  }
}

}  // namespace
