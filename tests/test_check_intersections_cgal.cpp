// The self-intersection count (engine/check/surface_defects.hpp) against an independent oracle, CGAL's
// Polygon_mesh_processing::self_intersections (Debian libcgal-dev, exact predicates kernel): the same
// pairs, one by one, on meshes full of intersections, exact degeneracies and nearly coplanar folds, and on
// the shared models (skipped when MM_SHARED_MODELS is missing); and the signs of orient3d, orient_sphere
// and orient2d on nearly degenerate inputs against CGAL's exact orientation. CGAL is used by this test
// only, never by the engine.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "engine/check/surface_defects.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "kernels/predicates.hpp"

using namespace mm;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Pairs = std::vector<std::pair<int32_t, int32_t>>;

// CGAL's pairs as sorted (min, max) face indices (faces are numbered in insertion order).
Pairs cgal_pairs(const TriMesh& m) {
  CgalMesh cm;
  for (const Vec3& p : m.V) cm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
  for (const Tri& t : m.F) {
    const auto f = cm.add_face(CgalMesh::Vertex_index(t[0]), CgalMesh::Vertex_index(t[1]),
                               CgalMesh::Vertex_index(t[2]));
    EXPECT_NE(f, CgalMesh::null_face());
  }
  std::vector<std::pair<CgalMesh::Face_index, CgalMesh::Face_index>> found;
  CGAL::Polygon_mesh_processing::self_intersections(cm, std::back_inserter(found));
  Pairs out;
  for (const auto& [f, g] : found) {
    const auto a = static_cast<int32_t>(f.idx()), b = static_cast<int32_t>(g.idx());
    out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same_as_cgal(const TriMesh& m, const std::string& what, int64_t at_least) {
  Pairs ours;
  const int64_t n = count_self_intersections(m.V, m.F, Exec{}, &ours);
  const Pairs theirs = cgal_pairs(m);
  EXPECT_EQ(n, static_cast<int64_t>(theirs.size())) << what;
  EXPECT_EQ(ours, theirs) << what;
  EXPECT_GE(n, at_least) << what;
  std::cout << what << ": " << n << " self-intersecting pairs (CGAL " << theirs.size() << ")\n";
}

// The icosphere with every vertex moved by a random vector of up to `amount` edge lengths per coordinate,
// and, when grid > 0, rounded to multiples of 1/grid: coincident vertices, coplanar and collinear faces.
TriMesh crumpled(int levels, double amount, uint64_t seed, double grid = 0.0) {
  TriMesh m = make_icosphere(levels);
  const double edge = (m.V[m.F[0][0]] - m.V[m.F[0][1]]).norm();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amount * edge, amount * edge);
  for (Vec3& p : m.V) {
    p += Vec3(u(rng), u(rng), u(rng));
    if (grid > 0)
      for (int k = 0; k < 3; ++k) p[k] = std::round(p[k] * grid) / grid;
  }
  return m;
}

TEST(SelfIntersectionsEqualCgal, OnCrumpledSpheres) {
  expect_same_as_cgal(crumpled(4, 0.6, 1), "icosphere 4, noise 0.6 edge", 100);
  expect_same_as_cgal(crumpled(5, 0.7, 2), "icosphere 5, noise 0.7 edge", 300);
  TriMesh pushed = make_icosphere(2);  // a vertex pushed through the far side
  pushed.V[0] *= -1.4;
  expect_same_as_cgal(pushed, "icosphere 2, a vertex through the far side", 5);
  const TriMesh pillow{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}}};  // folded flat, closed
  expect_same_as_cgal(pillow, "flat pillow", 1);
}

TEST(SelfIntersectionsEqualCgal, OnMeshesSnappedToAGrid) {
  // Rounded to a coarse grid: many exactly coplanar, touching, coincident and collinear configurations.
  expect_same_as_cgal(crumpled(4, 0.3, 3, 16.0), "icosphere 4 on a 1/16 grid", 100);
  expect_same_as_cgal(crumpled(3, 0.0, 4, 8.0), "icosphere 3 on a 1/8 grid", 10);
  TriMesh plate = make_thin_plate(6);  // flat sides: coplanar neighbours everywhere
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> step(-1, 1);
  for (Vec3& p : plate.V) p = Vec3(std::round(p[0] * 32) + step(rng), std::round(p[1] * 32) + step(rng),
                                   std::round(p[2] * 200));
  expect_same_as_cgal(plate, "thin plate on an integer grid", 10);
}

// Every face split in three at a point given by barycentric coordinates (computed in double, as a
// metamesh places its vertices on the source surface): nearly coplanar neighbours everywhere. With
// `spill` > 0, a fraction of the points lies outside its face (a barycentric coordinate of -spill), so
// its three faces fold over the neighbours, nearly flat.
TriMesh split_in_three(const TriMesh& m, double spill, uint64_t seed) {
  TriMesh out{m.V, {}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  for (const Tri& t : m.F) {
    double b[3] = {u(rng), u(rng), u(rng)};
    if (spill > 0 && rng() % 4 == 0) b[rng() % 3] = -spill * (b[0] + b[1] + b[2]);
    const double sum = b[0] + b[1] + b[2];
    const auto c = static_cast<int32_t>(out.V.size());
    out.V.push_back((b[0] * m.V[t[0]] + b[1] * m.V[t[1]] + b[2] * m.V[t[2]]) / sum);
    out.F.push_back({t[0], t[1], c});
    out.F.push_back({t[1], t[2], c});
    out.F.push_back({t[2], t[0], c});
  }
  return out;
}

TEST(SelfIntersectionsEqualCgal, OnNearlyCoplanarRefinements) {
  const TriMesh sphere = make_icosphere(3);
  expect_same_as_cgal(split_in_three(sphere, 0.0, 6), "icosphere 3 split in three", 0);
  expect_same_as_cgal(split_in_three(sphere, 0.05, 7), "icosphere 3 split in three, folded", 50);
  expect_same_as_cgal(split_in_three(make_thin_plate(6), 0.05, 8), "thin plate split in three, folded", 50);
}

TEST(PredicatesEqualCgal, OnNearlyDegenerateInputs) {
  // Fourth points on the plane of the first three up to rounding, on it exactly, and coincident.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int64_t zeros = 0;
  for (int i = 0; i < 200000; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const double s = u(rng), t = u(rng);
    Vec3 d = a + s * (b - a) + t * (c - a);
    if (i % 3 == 1) d = i % 2 ? a : 0.5 * (b + c);
    if (i % 7 == 0) d[i % 3] = std::nextafter(d[i % 3], 2.0);
    const auto P = [](const Vec3& p) { return Kernel::Point_3(p[0], p[1], p[2]); };
    const int theirs = -static_cast<int>(CGAL::orientation(P(a), P(b), P(c), P(d)));  // opposite convention
    ASSERT_EQ(orient3d(a, b, c, d), theirs) << i;
    ASSERT_EQ(orient3d_exact(a, b, c, d), theirs) << i;
    zeros += theirs == 0;
    // orient_sphere(a, b, d) = det[a b d]: CGAL's orientation of (origin, a, b, d).
    const int sphere = static_cast<int>(CGAL::orientation(Kernel::Point_3(0, 0, 0), P(a), P(b), P(d)));
    ASSERT_EQ(orient_sphere(a, b, d), sphere) << i;
    ASSERT_EQ(orient_sphere_exact(a, b, d), sphere) << i;
    // The same in the plane, on the first two coordinates.
    const auto Q = [](const Vec3& p) { return Kernel::Point_2(p[0], p[1]); };
    const int theirs2 = static_cast<int>(CGAL::orientation(Q(a), Q(b), Q(d)));
    ASSERT_EQ(orient2d(a[0], a[1], b[0], b[1], d[0], d[1]), theirs2) << i;
    ASSERT_EQ(orient2d_exact(a[0], a[1], b[0], b[1], d[0], d[1]), theirs2) << i;
  }
  EXPECT_GT(zeros, 1000);  // exact zeros were among them
  // Points on a line in the plane, exactly and up to rounding.
  for (int i = 0; i < 100000; ++i) {
    const double ax = u(rng), ay = u(rng), bx = u(rng), by = u(rng), s = 4 * u(rng);
    double cx = ax + s * (bx - ax), cy = ay + s * (by - ay);
    if (i % 2) cx = ax, cy = ay;
    const int theirs = static_cast<int>(
        CGAL::orientation(Kernel::Point_2(ax, ay), Kernel::Point_2(bx, by), Kernel::Point_2(cx, cy)));
    ASSERT_EQ(orient2d(ax, ay, bx, by, cx, cy), theirs) << i;
  }
}

TEST(SelfIntersectionsEqualCgal, OnTheSharedModels) {
  const std::filesystem::path dir(MM_SHARED_MODELS);
  if (!std::filesystem::exists(dir / "cow.off")) GTEST_SKIP() << "no shared models at " << dir;
  for (const char* name : {"cow.off", "horse.ply", "spot.obj", "bunny.off", "homer.obj", "armadillo.obj",
                           "decimated-knight.off", "decimated-max.obj", "sphere.obj"}) {
    const TriMesh m = read_mesh((dir / name).string());
    const int64_t at_least = std::string(name) == "cow.off" ? 118 : (std::string(name) == "horse.ply" ? 4 : 0);
    expect_same_as_cgal(m, name, at_least);
  }
}

}  // namespace
