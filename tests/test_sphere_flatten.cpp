// Paper 3.3.1-3.3.2: curvature of eq. (1), the flattening loop (serial and parallel), the projection test.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/sphere/flatten.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "kernels/flatten.hpp"

using namespace mm;

namespace {

TriMesh icosphere(int levels) {
  TriMesh m = make_icosahedron();
  for (Vec3& p : m.V) p.normalize();
  for (int l = 0; l < levels; ++l) {
    m = subdivide_midpoint(m);
    for (Vec3& p : m.V) p.normalize();
  }
  return m;
}

// Smooth radial noise: r = 1 + amp * (sum of a few low-frequency waves).
TriMesh blob(int levels, double amp, int seed) {
  TriMesh m = icosphere(levels);
  for (Vec3& p : m.V) {
    const double w = std::sin(3 * p.x() + seed) * std::cos(2 * p.y() - seed) + std::sin(4 * p.z() + 2 * seed);
    p *= 1.0 + amp * w;
  }
  return m;
}

// A unit icosphere stretched to (sx, sy, sz).
TriMesh ellipsoid(int levels, double sx, double sy, double sz) {
  TriMesh m = icosphere(levels);
  for (Vec3& p : m.V) p = Vec3(sx * p.x(), sy * p.y(), sz * p.z());
  return m;
}

// A long ellipsoid bent along an arc of bend * pi on each side of its middle: bend 0.9 makes a U
// (arms on both sides of the centroid), a smaller bend a banana; neither is star-shaped.
TriMesh u_shape(int levels, double bend = 0.9) {
  TriMesh m = ellipsoid(levels, 3.0, 0.3, 0.3);
  const double R = 3.0 / (bend * std::numbers::pi);
  for (Vec3& p : m.V) {
    const double a = p.x() / R;
    p = Vec3((R + p.y()) * std::sin(a), (R + p.y()) * std::cos(a), p.z());
  }
  return m;
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

}  // namespace

TEST(FlattenCurvature, RegularIcosahedronAngleDefect) {
  const TriMesh m = make_icosahedron();
  const Halfedges he = build_halfedges(m.F, m.num_vertices());
  const VertexRings R = build_vertex_rings(he, m.num_vertices());
  const double chi = flatten_mean_face_area_serial(m.V, m.F);
  const double edge = 2.0;  // |(-1,t,0) - (1,t,0)|
  EXPECT_NEAR(chi, std::sqrt(3.0) / 4.0 * edge * edge, 1e-12);
  // Five equilateral triangles meet at each vertex: defect 2 pi - 5 pi / 3 = pi / 3.
  const double expected = (std::numbers::pi / 3.0) / (chi + 5.0 * chi / 3.0);
  for (int32_t v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(flatten_curvature(m.V, R, chi, v), expected, 1e-12);
}

TEST(FlattenCurvature, CubeCornersAndFlatFaceCentres) {
  // A cube whose faces are split into four triangles around a centre vertex: corners have three right
  // angles (defect pi / 2), face centres are flat (K = 0).
  TriMesh m;
  for (int i = 0; i < 8; ++i) m.V.push_back(Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    const int32_t c = m.num_vertices();
    m.V.push_back((m.V[q[0]] + m.V[q[1]] + m.V[q[2]] + m.V[q[3]]) / 4.0);
    for (int k = 0; k < 4; ++k) m.F.push_back({q[k], q[(k + 1) % 4], c});
  }
  const Halfedges he = build_halfedges(m.F, m.num_vertices());
  const VertexRings R = build_vertex_rings(he, m.num_vertices());
  const double chi = flatten_mean_face_area_serial(m.V, m.F);
  EXPECT_NEAR(chi, 1.0, 1e-12);  // 24 triangles of area 1 (cube of side 2)
  for (int32_t v = 0; v < 8; ++v) {
    // A corner touches two triangles on each of its three cube faces, with an angle of pi / 4 in each:
    // defect 2 pi - 6 pi / 4 = pi / 2, incident area 6.
    const double defect = 2.0 * std::numbers::pi - 6.0 * std::numbers::pi / 4.0;
    EXPECT_NEAR(flatten_curvature(m.V, R, chi, v), defect / (chi + 6.0 / 3.0), 1e-12);
  }
  for (int32_t v = 8; v < 14; ++v) EXPECT_NEAR(flatten_curvature(m.V, R, chi, v), 0.0, 1e-12);
}

TEST(FlattenCurvature, SerialAndParallelRefreshAgreeBitwise) {
  const TriMesh m = blob(4, 0.2, 1);
  const Halfedges he = build_halfedges(m.F, m.num_vertices());
  const VertexRings R = build_vertex_rings(he, m.num_vertices());
  const double chi = flatten_mean_face_area_serial(m.V, m.F);
  EXPECT_EQ(chi, flatten_mean_face_area_parallel(m.V, m.F));
  EXPECT_EQ(flatten_centroid_serial(m.V, m.F), flatten_centroid_parallel(m.V, m.F));
  FlattenWork a, b;
  flatten_refresh_serial(m.V, R, chi, a);
  flatten_refresh_parallel(m.V, R, chi, b);
  EXPECT_EQ(a.K, b.K);
}

TEST(FlattenProjection, AcceptsConvexRejectsU) {
  for (bool serial : {true, false}) {
    FlattenOptions o;
    o.max_iterations = 1;  // a single move at most: the answer is the projection test's
    std::vector<Vec3> S;
    FlattenReport rep;
    EXPECT_TRUE(flatten_to_sphere(ellipsoid(3, 1.0, 0.6, 0.4), o, Exec{serial, 0}, S, rep)) << rep.failure;
    EXPECT_EQ(rep.iterations, 0);
    EXPECT_TRUE(validate_sphere_embedding(S, ellipsoid(3, 1.0, 0.6, 0.4).F, Exec{}).ok());

    EXPECT_FALSE(flatten_to_sphere(u_shape(3), o, Exec{serial, 0}, S, rep));
    EXPECT_NE(rep.failure.find("not front-facing"), std::string::npos) << rep.failure;
  }
}

TEST(FlattenProjection, StarTestCountsBackFaces) {
  TriMesh m = icosphere(2);
  EXPECT_EQ(flatten_star_test_serial(m.V, m.F).back, 0);
  std::swap(m.F[7][0], m.F[7][1]);  // one face turned inside out
  const FlattenStar s = flatten_star_test_serial(m.V, m.F), p = flatten_star_test_parallel(m.V, m.F);
  EXPECT_EQ(s.back, 1);
  EXPECT_EQ(s.first, 7);
  EXPECT_EQ(p.back, s.back);
  EXPECT_EQ(p.first, s.first);
}

TEST(Flatten, SmoothBlobsReachValidEmbedding) {  // star-shaped or nearly: few moves
  for (int seed = 0; seed < 4; ++seed)
    for (bool serial : {true, false}) {
      const TriMesh m = blob(3, 0.45, seed);
      FlattenOptions o;
        std::vector<Vec3> S;
      FlattenReport rep;
      ASSERT_TRUE(flatten_to_sphere(m, o, Exec{serial, 0}, S, rep)) << "seed " << seed << ": " << rep.failure;
      EXPECT_TRUE(validate_sphere_embedding(S, m.F, Exec{}).ok());
      EXPECT_EQ(S.size(), m.V.size());
    }
}

TEST(Flatten, UShapeNeedsAndPassesPhaseTwo) {
  const TriMesh m = u_shape(3);
  for (bool serial : {true, false}) {
    FlattenOptions o;
    o.inflate = false;
    o.max_iterations = 20 * m.num_vertices();
    std::vector<Vec3> S;
    FlattenReport rep;
    EXPECT_FALSE(flatten_to_sphere(m, o, Exec{serial, 0}, S, rep));
    EXPECT_NE(rep.failure.find("not front-facing"), std::string::npos) << rep.failure;
    o.inflate = true;
    o.max_iterations = 0;
    ASSERT_TRUE(flatten_to_sphere(m, o, Exec{serial, 0}, S, rep)) << rep.failure;
    EXPECT_GT(rep.conformal_steps, 0);
    EXPECT_TRUE(validate_sphere_embedding(S, m.F, Exec{}).ok());
  }
}

TEST(Flatten, RejectsInsideOutMesh) {
  TriMesh m = icosphere(1);
  for (Tri& t : m.F) std::swap(t[1], t[2]);
  std::vector<Vec3> S;
  FlattenReport rep;
  try {
    flatten_to_sphere(m, FlattenOptions{}, Exec{}, S, rep);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("non-positive volume"), std::string::npos) << e.what();
  }
}

// The parallel loops of the flattening split the coarse meshes the sphere stage hands them into several
// tasks (their grains once exceeded the 1000 vertices: every loop ran as one task).
TEST(Flatten, PipelineSizeLoopsSplitIntoSeveralTasks) {
  const size_t coarse = static_cast<size_t>(SphereOptions{}.max_coarse);
  EXPECT_GE(coarse / kFlattenVertexGrain, 4u);
  EXPECT_GE((2 * coarse - 4) / kFlattenFaceGrain, 4u);
}

TEST(Flatten, ParallelIsDeterministicAcrossThreadCounts) {
  // The U shape goes through both phases, the banana only through the paper's. Both are several grains
  // large, so that the thread count changes how the loops are cut.
  for (const TriMesh& m : {u_shape(3, 0.3), u_shape(3)}) {
  ASSERT_GE(static_cast<size_t>(m.num_vertices()), 4 * kFlattenVertexGrain);
  std::vector<Vec3> ref;
  FlattenReport ref_rep;
  for (int threads : {1, 2, 4}) {
    std::vector<Vec3> S;
    FlattenReport rep;
    ASSERT_TRUE(flatten_to_sphere(m, FlattenOptions{}, Exec{false, threads}, S, rep)) << rep.failure;
    if (threads == 1) {
      ref = S;
      ref_rep = rep;
    } else {
      EXPECT_EQ(S, ref) << threads << " threads";
      EXPECT_EQ(rep.iterations, ref_rep.iterations);
    }
  }
  }
}

TEST(Flatten, SerialAndParallelBothValid) {
  const TriMesh m = u_shape(3, 0.3);
  std::vector<Vec3> Ss, Sp;
  FlattenReport rs, rp;
  ASSERT_TRUE(flatten_to_sphere(m, FlattenOptions{}, Exec{true, 0}, Ss, rs)) << rs.failure;
  ASSERT_TRUE(flatten_to_sphere(m, FlattenOptions{}, Exec{}, Sp, rp)) << rp.failure;
  EXPECT_TRUE(validate_sphere_embedding(Ss, m.F, Exec{}).ok());
  EXPECT_TRUE(validate_sphere_embedding(Sp, m.F, Exec{}).ok());
  RecordProperty("max_distance", std::to_string(max_distance(Ss, Sp)));
  EXPECT_EQ(rs.conformal_steps, 0);  // the paper's phase suffices
  EXPECT_GT(rs.iterations, 0);
  std::printf("serial %lld moves, parallel %lld moves, max distance between embeddings %.4f\n",
              static_cast<long long>(rs.iterations), static_cast<long long>(rp.iterations),
              max_distance(Ss, Sp));
}
