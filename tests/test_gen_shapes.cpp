// Generated test shapes (engine/gen/shapes.hpp): every shape at two resolutions is closed, consistently
// oriented, one component, Euler characteristic 2, vertex-manifold, free of near-zero-area faces, has
// positive volume, is deterministic, and (for the hard shapes) is not star-shaped about its centroid.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/gen/flip.hpp"
#include "engine/gen/polygonize.hpp"
#include "engine/gen/refine.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/gen/topology.hpp"
#include "kernels/predicates.hpp"

namespace mm {
namespace {

Vec3 corner(const TriMesh& m, int32_t f, int i) { return m.V[m.F[f][i]]; }

double face_area(const TriMesh& m, int32_t f) {
  return 0.5 * (corner(m, f, 1) - corner(m, f, 0)).cross(corner(m, f, 2) - corner(m, f, 0)).norm();
}

// Independent checks (halfedge twins, BFS over twins), not the generator's own require_closed_genus0.
void expect_valid(const TriMesh& m, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_GT(m.num_faces(), 0);
  Halfedges he;
  ASSERT_NO_THROW(he = build_halfedges(m.F, m.num_vertices()));
  for (int32_t h = 0; h < he.num_halfedges(); ++h) {
    const int32_t g = he.twin[h];
    ASSERT_GE(g, 0) << "boundary halfedge " << h;
    ASSERT_EQ(he.twin[g], h);
    ASSERT_EQ(he.from(g), he.to(h));
    ASSERT_EQ(he.to(g), he.from(h));
  }
  const int64_t chi = int64_t(m.num_vertices()) - he.num_halfedges() / 2 + m.num_faces();
  EXPECT_EQ(chi, 2) << "Euler characteristic";
  std::vector<char> seen(m.F.size(), 0);
  std::vector<int32_t> stack{0};
  seen[0] = 1;
  int32_t reached = 1;
  while (!stack.empty()) {
    const int32_t f = stack.back();
    stack.pop_back();
    for (int i = 0; i < 3; ++i) {
      const int32_t g = he.twin[3 * f + i] / 3;
      if (!seen[g]) {
        seen[g] = 1;
        ++reached;
        stack.push_back(g);
      }
    }
  }
  EXPECT_EQ(reached, m.num_faces()) << "more than one component";
  for (int32_t v = 0; v < m.num_vertices(); ++v) ASSERT_GE(he.out[v], 0) << "unreferenced vertex " << v;
  EXPECT_EQ(build_vertex_rings(he, m.num_vertices()).nbr.size(), he.twin.size()) << "non-manifold vertex";
  const double d = bbox_diagonal(m.V);
  int32_t degenerate = 0;
  for (int32_t f = 0; f < m.num_faces(); ++f) degenerate += !(face_area(m, f) > 1e-12 * d * d);
  EXPECT_EQ(degenerate, 0);
  EXPECT_GT(signed_volume(m), 0.0);
}

// Faces that do not see the area centroid from their inner side: 0 iff star-shaped about it.
int64_t faces_not_facing_centroid(const TriMesh& m) {
  Vec3 c = Vec3::Zero();
  double total = 0.0;
  for (int32_t f = 0; f < m.num_faces(); ++f) {
    const double a = face_area(m, f);
    c += a * (corner(m, f, 0) + corner(m, f, 1) + corner(m, f, 2)) / 3.0;
    total += a;
  }
  c /= total;
  int64_t n = 0;
  for (int32_t f = 0; f < m.num_faces(); ++f) n += orient3d(corner(m, f, 0), corner(m, f, 1), corner(m, f, 2), c) <= 0;
  return n;
}

struct Case {
  std::string name;
  std::function<TriMesh()> make;
  bool star_shaped;
};

std::vector<Case> cases() {
  return {
      {"icosphere(2)", [] { return make_icosphere(2); }, true},
      {"icosphere(4)", [] { return make_icosphere(4); }, true},
      {"u_capsule(8)", [] { return make_u_capsule(8); }, false},
      {"u_capsule(32)", [] { return make_u_capsule(32); }, false},
      {"spiral_tube(8, 4)", [] { return make_spiral_tube(8, 4.0); }, false},
      {"spiral_tube(16, 2.5)", [] { return make_spiral_tube(16, 2.5); }, false},
      {"hand(48)", [] { return make_hand(48); }, false},
      {"hand(80)", [] { return make_hand(80); }, false},
      {"octopus(64)", [] { return make_octopus(64); }, false},
      {"octopus(96)", [] { return make_octopus(96); }, false},
      {"spiky_blob(48, 24)", [] { return make_spiky_blob(48, 24); }, false},
      {"spiky_blob(72, 60)", [] { return make_spiky_blob(72, 60); }, false},
      {"thin_plate(4)", [] { return make_thin_plate(4); }, true},
      {"thin_plate(40)", [] { return make_thin_plate(40); }, true},
  };
}

// Each case built once per process (the shapes at these sizes take seconds on this machine).
const std::vector<TriMesh>& built() {
  static const std::vector<TriMesh> meshes = [] {
    std::vector<TriMesh> out;
    for (const Case& c : cases()) out.push_back(c.make());
    return out;
  }();
  return meshes;
}

TEST(GenShapes, ClosedGenusZeroOutwardAndNonDegenerate) {
  const std::vector<Case> all = cases();
  for (size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    const TriMesh& m = built()[i];
    std::cout << c.name << ": " << m.num_vertices() << " vertices, " << m.num_faces() << " faces\n";
    expect_valid(m, c.name);
  }
}

TEST(GenShapes, HardShapesAreNotStarShaped) {
  const std::vector<Case> all = cases();
  for (size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    const int64_t n = faces_not_facing_centroid(built()[i]);
    if (c.star_shaped)
      EXPECT_EQ(n, 0) << c.name;  // the measure itself: convex shapes see their centroid everywhere
    else
      EXPECT_GT(n, 0) << c.name;
  }
}

TEST(GenShapes, Deterministic) {
  const std::vector<Case> all = cases();
  for (size_t i = 0; i < all.size(); ++i) {
    const Case& c = all[i];
    const TriMesh &a = built()[i], b = c.make();
    ASSERT_EQ(a.F, b.F) << c.name;
    ASSERT_EQ(a.V.size(), b.V.size()) << c.name;
    for (size_t v = 0; v < a.V.size(); ++v) ASSERT_EQ(a.V[v], b.V[v]) << c.name << " vertex " << v;
  }
}

TEST(GenShapes, ResolutionControlsSize) {
  EXPECT_EQ(make_icosphere(3).num_faces(), 20 * 64);
  EXPECT_LT(make_u_capsule(8).num_faces(), 1000);  // a few hundred faces for quick tests
  EXPECT_LT(make_thin_plate(4).num_faces(), 1000);
  EXPECT_GT(make_u_capsule(16).num_faces(), 3 * make_u_capsule(8).num_faces());
  EXPECT_GT(make_hand(64).num_faces(), make_hand(48).num_faces());
  EXPECT_GT(make_spiral_tube(8, 4.0).num_faces(), make_spiral_tube(8, 2.0).num_faces());
}

TEST(GenShapes, PolygonizedSphereLiesOnTheSurface) {
  const Implicit sphere{[](const Vec3& p) { return p.norm() - 1.0; }, Vec3::Constant(-1), Vec3::Constant(1), 1.0};
  const int res = 24;
  const TriMesh m = polygonize(sphere, res);
  expect_valid(m, "polygonized sphere");
  for (const Vec3& p : m.V) ASSERT_LT(std::abs(p.norm() - 1.0), 2.0 / res);
}

TEST(GenShapes, RefinementImprovesQualityAndMovesOntoTheSurface) {
  const Implicit sphere{[](const Vec3& p) { return p.norm() - 1.0; }, Vec3::Constant(-1), Vec3::Constant(1), 1.0};
  const TriMesh raw = polygonize(sphere, 24);
  TriMesh refined = raw;
  refine_on_surface(refined, sphere, 3);
  expect_valid(refined, "refined sphere");
  auto poor = [](const TriMesh& m) {
    int n = 0;
    for (const Tri& t : m.F) n += tri_quality(m.V[t[0]], m.V[t[1]], m.V[t[2]]) < 0.2;
    return n;
  };
  auto off_surface = [](const TriMesh& m) {  // mean distance to the sphere
    double e = 0.0;
    for (const Vec3& p : m.V) e += std::abs(p.norm() - 1.0);
    return e / m.num_vertices();
  };
  std::cout << "poor faces " << poor(raw) << " -> " << poor(refined) << ", mean off-surface " << off_surface(raw)
            << " -> " << off_surface(refined) << "\n";
  EXPECT_LT(poor(refined), poor(raw) / 2);
  EXPECT_LT(off_surface(refined), 0.5 * off_surface(raw));
}

TEST(GenShapes, SubdivisionKeepsClosednessAndQuadruplesFaces) {
  for (const TriMesh& m : {make_u_capsule(8), make_thin_plate(4), make_hand(48)}) {
    const TriMesh s = subdivide_midpoint(m);
    EXPECT_EQ(s.num_faces(), 4 * m.num_faces());
    EXPECT_EQ(s.num_vertices(), m.num_vertices() + 3 * m.num_faces() / 2);
    expect_valid(s, "subdivided");
    EXPECT_NEAR(signed_volume(s), signed_volume(m), 1e-12 * std::abs(signed_volume(m)) * 100);
  }
}

TEST(GenShapes, IrregularKeepsValidityAndBreaksRegularValence) {
  const TriMesh sphere = make_icosphere(3);  // valences 5 and 6 only
  const TriMesh a = make_irregular(sphere, 7), b = make_irregular(sphere, 7), c = make_irregular(sphere, 8);
  expect_valid(a, "irregular icosphere");
  EXPECT_EQ(a.F, b.F);
  EXPECT_NE(a.F, c.F);
  std::vector<int> degree(a.V.size(), 0);
  for (const Tri& t : a.F)
    for (int32_t v : t) ++degree[v];
  int odd = 0, moved = 0;
  for (size_t v = 0; v < a.V.size(); ++v) {
    odd += degree[v] < 5 || degree[v] > 6;
    moved += a.V[v] != sphere.V[v];
    EXPECT_LT(std::abs(a.V[v].norm() - 1.0), 0.01) << "jitter is not tangential at vertex " << v;
  }
  EXPECT_GT(odd, int(a.V.size()) / 10);
  EXPECT_GT(moved, int(a.V.size()) / 2);
  expect_valid(make_irregular(make_hand(48), 3), "irregular hand");
  expect_valid(make_irregular(make_spiral_tube(8, 2.0), 3), "irregular spiral");
}

TEST(GenShapes, ErrorsNameTheProblem) {
  try {
    make_shape("cube", 0);
    FAIL() << "no error for an unknown shape";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown shape 'cube'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("octopus"), std::string::npos) << e.what();
  }
  try {
    make_hand(10);
    FAIL() << "no error for a too low resolution";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("resolution 10 is below 48"), std::string::npos) << e.what();
  }
  TriMesh open = make_icosphere(1);
  open.F.pop_back();
  EXPECT_THROW(make_irregular(open, 1), InputError);
  EXPECT_THROW(require_closed_genus0(open, "open"), Error);
  TriMesh two = make_icosphere(1), other = make_icosphere(1);
  for (Tri& t : other.F)
    for (int32_t& v : t) v += two.num_vertices();
  for (Vec3& p : other.V) two.V.push_back(p + Vec3(3, 0, 0));
  two.F.insert(two.F.end(), other.F.begin(), other.F.end());
  EXPECT_THROW(require_closed_genus0(two, "two"), Error);
  TriMesh inward = make_icosphere(1);
  for (Tri& t : inward.F) std::swap(t[1], t[2]);
  EXPECT_THROW(require_closed_genus0(inward, "inward"), Error);
  EXPECT_NO_THROW(require_closed_genus0(make_icosphere(1), "icosphere"));
}

TEST(GenShapes, MakeShapeCoversEveryName) {
  for (const std::string& name : shape_names()) {
    if (name == "hand" || name == "octopus" || name == "spikes") continue;  // defaults are large; covered above
    expect_valid(make_shape(name, 0), name);
  }
  expect_valid(make_shape("hand", 48), "hand by name");
}

}  // namespace
}  // namespace mm
