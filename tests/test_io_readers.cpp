// Every reader on tiny files: OBJ index forms, relative indices, polygons and CRLF; OFF variants; PLY
// ascii and both binary byte orders with arbitrary property orders/types, skipped elements and tristrips;
// ascii and binary STL with welding and content-based detection.
#include <cmath>
#include <vector>

#include "tests/test_io_util.hpp"

using namespace mm;
using namespace mm::test;

namespace {

const std::vector<Vec3> kTetraV = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<Tri> kTetraF = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

}  // namespace

TEST(ReadObj, AllIndexFormsRelativeIndicesAndPolygons) {
  const TriMesh m = read_mesh(data_path("forms.obj"));
  ASSERT_EQ(m.V.size(), 5u);
  EXPECT_EQ(m.V[2], Vec3(1, 1, 0));
  EXPECT_EQ(m.V[4], Vec3(0.5, 0.5, 1));
  const std::vector<Tri> want = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3},
                                 {0, 1, 4}, {4, 3, 2}, {4, 2, 1}, {4, 1, 0}};
  EXPECT_EQ(m.F, want);
}

TEST(ReadObj, CrlfAndMissingFinalNewlineReadTheSame) {
  const std::string text = slurp(data_path("forms.obj"));
  const TriMesh lf = parse_mesh(text, "lf.obj", "obj");
  expect_same(lf, parse_mesh(crlf(text), "crlf.obj", "obj"));
  expect_same(lf, parse_mesh(text.substr(0, text.size() - 1), "nonl.obj", ".OBJ"));
}

TEST(ReadObj, ForwardReferencesAreAllowed) {
  const TriMesh m = parse_mesh("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "fwd.obj", "obj");
  ASSERT_EQ(m.F.size(), 1u);
  EXPECT_EQ(m.F[0], tri(0, 1, 2));
}

TEST(ReadObj, NumbersAreExactAndNonFiniteValuesParse) {
  const TriMesh m = parse_mesh(
      "v 0.1 -2.5e-3 0.30000000000000004\nv nan inf -inf\nv 1e400 -1e400 1e-400\n"
      "v 4.9406564584124654e-324 1.7976931348623157e308 -0\n",
      "num.obj", "obj");
  ASSERT_EQ(m.V.size(), 4u);
  EXPECT_EQ(m.V[0][0], 0.1);
  EXPECT_EQ(m.V[0][1], -2.5e-3);
  EXPECT_EQ(m.V[0][2], 0.30000000000000004);
  EXPECT_TRUE(std::isnan(m.V[1][0]));
  EXPECT_EQ(m.V[1][1], INFINITY);
  EXPECT_EQ(m.V[1][2], -INFINITY);
  EXPECT_EQ(m.V[2], Vec3(INFINITY, -INFINITY, 0));
  EXPECT_EQ(m.V[3][0], std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(m.V[3][1], std::numeric_limits<double>::max());
  EXPECT_TRUE(std::signbit(m.V[3][2]));
}

TEST(ReadOff, QuadsColorsCommentsAndCountsOnTheHeaderLine) {
  const TriMesh m = read_mesh(data_path("cube.off"));
  ASSERT_EQ(m.V.size(), 8u);
  ASSERT_EQ(m.F.size(), 12u);
  EXPECT_EQ(m.V[6], Vec3(1, 1, 1));
  EXPECT_EQ(m.F[0], tri(0, 3, 2));
  EXPECT_EQ(m.F[1], tri(0, 2, 1));
  EXPECT_EQ(m.F[11], tri(3, 4, 7));
}

TEST(ReadOff, HeaderVariantsAndCrlf) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const TriMesh plain = parse_mesh("OFF\n4 4 6\n" + body, "a.off", "off");
  EXPECT_EQ(plain.V, kTetraV);
  EXPECT_EQ(plain.F, kTetraF);
  expect_same(plain, parse_mesh("# leading comment\nOFF\n\n# counts next\n4 4\n" + body, "b.off", "off"));
  expect_same(plain, parse_mesh(crlf("OFF 4 4 6\n" + body), "c.off", "off"));
  const std::string colored =
      "COFF\n4 4 6\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n0 0 1 1 1 1 1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_same(plain, parse_mesh(colored, "d.off", "off"));
}

TEST(ReadPly, AsciiAnyPropertyOrderAndSkippedElements) {
  const TriMesh m = read_mesh(data_path("tetra.ply"));
  EXPECT_EQ(m.V, kTetraV);
  EXPECT_EQ(m.F, kTetraF);
  expect_same(m, parse_mesh(crlf(slurp(data_path("tetra.ply"))), "crlf.ply", "ply"));
}

TEST(ReadPly, BinaryBothByteOrdersAndMixedTypes) {
  for (bool big : {false, true}) {
    const TriMesh m = parse_mesh(binary_ply(big, false), "bin.ply", "ply");
    ASSERT_EQ(m.V.size(), 6u) << big;
    for (int i = 0; i < 6; ++i) EXPECT_EQ(m.V[i], Vec3(0.5 * i, -1.25 * i, i - 3)) << big << " " << i;
    const std::vector<Tri> want = {{0, 1, 3}, {0, 3, 2}, {2, 3, 5}};
    EXPECT_EQ(m.F, want) << big;
  }
}

TEST(ReadPly, TristripsRestartAndAlternateWinding) {
  for (bool big : {false, true}) {
    const TriMesh m = parse_mesh(binary_ply(big, true), "strips.ply", "ply");
    // Strip 0 1 2 3, strip 2 3 4 5, strip 0 0 1 2 (its first triangle is degenerate and dropped, but
    // still counts for the winding of the next one).
    const std::vector<Tri> want = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {4, 3, 5}, {1, 0, 2}};
    EXPECT_EQ(m.F, want) << big;
  }
}

TEST(ReadStl, AsciiWeldsInFirstSeenOrder) {
  const TriMesh m = read_mesh(data_path("tetra.stl"));
  const std::vector<Vec3> V = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
  const std::vector<Tri> F = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {2, 1, 3}};
  EXPECT_EQ(m.V, V);
  EXPECT_EQ(m.F, F);
  expect_same(m, parse_mesh(crlf(slurp(data_path("tetra.stl"))), "crlf.stl", "stl"));
}

TEST(ReadStl, BinaryDetectedByContentAndWelded) {
  const TriMesh ascii = read_mesh(data_path("tetra.stl"));
  // A binary file whose header starts with "solid", with -0 in some corners: still binary, still welded.
  expect_same(ascii, parse_mesh(binary_stl("solid but binary", tetra_tris(-0.0)), "a.stl", "stl"));
  // No "solid", and trailing bytes after the last triangle.
  expect_same(ascii, parse_mesh(binary_stl("exported", tetra_tris(0.0)) + "xx", "b.stl", "stl"));
}

TEST(ReadStl, WeldingIsExactNotApproximate) {
  auto tris = tetra_tris(0.0);
  tris[3][0] = Vec3(1.0000001, 0, 0);  // a different float: a separate vertex
  const TriMesh m = parse_mesh(binary_stl("", tris), "c.stl", "stl");
  EXPECT_EQ(m.V.size(), 5u);
  EXPECT_EQ(m.F[3], tri(4, 1, 3));
}

TEST(ReadMesh, AllFormatsAgreeOnTheSameTetrahedron) {
  const TriMesh ply = read_mesh(data_path("tetra.ply"));
  const TriMesh off = parse_mesh(
      "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n", "t.off", "off");
  const TriMesh obj =
      parse_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n", "t.obj", "obj");
  expect_same(ply, off);
  expect_same(ply, obj);
}
