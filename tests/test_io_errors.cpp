// Malformed, truncated and out-of-range files of every format give mm::ReadError whose message names the
// file and the place (line, or byte offset for binary data) and says what is wrong.
#include <filesystem>

#include "tests/test_io_util.hpp"

using namespace mm;
using namespace mm::test;

namespace {

// Expects parsing to fail with a message containing "mem.EXT" + where and what.
void expect_error(const std::string& data, const std::string& ext, const std::string& where,
                  const std::string& what) {
  const std::string msg = parse_error(data, ext);
  ASSERT_FALSE(msg.empty()) << "parsed without error:\n" << data.substr(0, 200);
  EXPECT_EQ(msg.rfind("mem." + ext + where, 0), 0u) << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << msg;
}

const std::string kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

}  // namespace

TEST(ObjErrors, MessagesNameLineFaceAndIndex) {
  expect_error("v 0 0 0\nv 1 x 0\n", "obj", ":2: ", "non-numeric y coordinate 'x'");
  expect_error("v 1 2\n", "obj", ":1: ", "missing z coordinate");
  expect_error(kTri + "\nf 1 2 3\nf 1 2 9\n", "obj",
               ":6: ", "face 2: vertex index 9 out of range (file has 3 vertices)");
  expect_error(kTri + "f 1 -4 2\n", "obj", ":4: ", "face 1: vertex index -4 out of range");
  expect_error(kTri + "f 0 1 2\n", "obj", ":4: ", "face 1: vertex index 0 out of range");
  expect_error(kTri + "f 1 2 99999999999\n", "obj", ":4: ", "vertex index 99999999999 out of range");
  expect_error(kTri + "f 1 2\n", "obj", ":4: ", "face 1 has 2 vertices");
  expect_error(kTri + "f\n", "obj", ":4: ", "face 1 has 0 vertices");
  expect_error(kTri + "f 1 a 3\n", "obj", ":4: ", "non-numeric vertex index 'a'");
  expect_error(kTri + "f 1 2 3abc\n", "obj", ":4: ", "malformed corner '3abc'");
  expect_error(crlf(kTri + "f 1 2 4\n"), "obj", ":4: ", "vertex index 4 out of range");
}

TEST(OffErrors, HeaderTruncationAndRanges) {
  expect_error("OFX\n3 1 0\n", "off", ":1: ", "bad header: expected 'OFF'");
  expect_error("", "off", ":1: ", "bad header");
  expect_error("OFF BINARY\n", "off", ":1: ", "unsupported OFF variant");
  expect_error("OFF\n3 x 0\n", "off", ":2: ", "non-integer face count 'x'");
  expect_error("OFF\n100000000 1 0\n0 0 0\n", "off", ":2: ", "cannot fit");
  expect_error("OFF\n4 0 0\n0.00000000000 0 0\n1 0 0\n0 1 0\n", "off",
               ":6: ", "file ends after 3 of 4 vertices");
  expect_error("OFF\n3 2 0\n0.0000000 0 0\n1.0000000 0 0\n0.0000000 1 0\n3 0 1 2\n", "off",
               ":7: ", "file ends after 1 of 2 faces");
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  expect_error(head + "3 0 1 7\n", "off", ":6: ", "face 0: vertex index 7 out of range (3 vertices)");
  expect_error(head + "3 0 -1 2\n", "off", ":6: ", "vertex index -1 out of range");
  expect_error(head + "2 0 1\n", "off", ":6: ", "face 0 has 2 vertices");
  expect_error(head + "3 0 1\n", "off", ":6: ", "missing vertex index");
  expect_error("OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "off",
               ":4: ", "non-numeric y coordinate 'zero'");
}

TEST(PlyErrors, HeaderProblems) {
  expect_error("plx\n", "ply", ":1: ", "does not start with 'ply'");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "ply",
               ":5: ", "before 'end_header'");
  expect_error("ply\nformat binary_middle_endian 1.0\nend_header\n", "ply", ":2: ", "unknown format");
  expect_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "ply",
               ":3: ", "property before any element");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n", "ply",
               ":4: ", "unknown property type 'real'");
  expect_error(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", "ply",
      ":3: ", "no 'z' property");
  expect_error(
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 0\nproperty list uchar float vertex_indices\nend_header\n",
      "ply", ":7: ", "indices must be of an integer type");
  expect_error(
      "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n",
      "ply", ":3: ", "1000 'vertex' elements (header line 3) need at least 6 bytes each");
}

TEST(PlyErrors, AsciiBodyTruncatedAndMalformed) {
  const std::string full = slurp(data_path("tetra.ply"));
  const size_t last_face = full.rfind("0 3 1 2 3");
  expect_error(full.substr(0, last_face), "ply", ":24: ", "file ends in face 3 of 4");
  std::string bad = full;
  bad.replace(full.find("1 3 0 1 3"), 9, "1 3 0 1 x");
  expect_error(bad, "ply", ":22: ", "non-integer");
  bad = full;
  bad.replace(full.find("1 3 0 1 3"), 9, "1 3 0 1 4");
  expect_error(bad, "ply", ":22: ", "face 1: vertex index 4 out of range (4 vertices)");
  bad = full;
  bad.replace(full.find("0 3 0 3 2"), 9, "0 2 0 3  ");
  expect_error(bad, "ply", ":23: ", "face 2 has 2 vertices");
}

TEST(PlyErrors, BinaryOffsetsOfTruncationAndBadIndices) {
  for (bool big : {false, true}) {
    const std::string full = binary_ply(big, false);
    const size_t body = full.find("end_header\n") + 11;
    // Six vertices need at least 16 bytes each (short, float, double, list count, int8).
    expect_error(full.substr(0, body + 10), "ply", ": byte " + std::to_string(body) + ": ",
                 "truncated file or bad header: 6 'vertex' elements (header line 4) need at least 16 bytes");
    // Rows are 16 bytes plus 4 per list float (i % 3 of them): all six vertices take 120 bytes, the
    // minimum of the whole body is 118. Cut at 119, the file ends at vertex 5's last property.
    expect_error(full.substr(0, body + 119), "ply", ": byte " + std::to_string(body + 119) + ": ",
                 "file ends in vertex 5 of 6");
    // The last face's last index, cut in half.
    expect_error(full.substr(0, full.size() - 3), "ply", ": byte " + std::to_string(full.size() - 5) + ": ",
                 "file ends in face 1 of 2");
    std::string bad = full;
    Bytes idx;
    idx.big = big;
    idx.put<uint32_t>(6);
    bad.replace(full.size() - 5, 4, idx.s);
    expect_error(bad, "ply", ": byte " + std::to_string(full.size() - 5) + ": ",
                 "face 1: vertex index 6 out of range (6 vertices)");
    idx.s.clear();
    idx.put<uint32_t>(0xFFFFFFFFu);
    bad.replace(full.size() - 5, 4, idx.s);
    expect_error(bad, "ply", ": byte ", "vertex index 4294967295 out of range");
  }
  const std::string strips = binary_ply(false, true);
  std::string bad = strips;
  bad.replace(strips.size() - 4, 4, std::string("\xFE\xFF\xFF\xFF", 4));  // -2 is not a restart
  expect_error(bad, "ply", ": byte " + std::to_string(strips.size() - 4) + ": ",
               "strip 0: vertex index -2 out of range");
}

TEST(StlErrors, BinaryAndAscii) {
  const std::string bin = binary_stl("exported", tetra_tris(0.0));
  expect_error(bin.substr(0, bin.size() - 10), "stl", ": byte 274: ", "file ends inside triangle 3 of 4");
  std::string absurd = bin;
  absurd[82] = 0x10;
  expect_error(absurd, "stl", ": byte 80: ", "triangle count 1048580 cannot fit");
  expect_error("abc", "stl", ": byte 3: ", "84-byte binary STL header");
  const std::string text = slurp(data_path("tetra.stl"));
  expect_error(text.substr(0, text.rfind("endsolid")), "stl", ":30: ", "file ends without 'endsolid'");
  std::string bad = text;
  bad.replace(text.find("vertex 0 1 0"), 6, "vertx ");
  expect_error(bad, "stl", ":5: ", "expected 'vertex' or 'endloop', found 'vertx'");
  bad = text;
  bad.replace(text.find("vertex 0 1 0"), 12, "vertex 0 1 Q");
  expect_error(bad, "stl", ":5: ", "non-numeric z coordinate 'Q'");
  bad = text;
  bad.erase(text.find("      vertex 0 1 0\n"), 19);
  expect_error(bad, "stl", ":6: ", "facet 0 has 2 vertices");
  expect_error(text.substr(0, text.find("endloop")), "stl", ":7: ", "file ends inside facet 0");
}

TEST(AbsurdCounts, RefusedBeforeAllocating) {
  // Counts far beyond what the file could hold: refused from the header alone (an allocation of that
  // size would throw std::bad_alloc or exhaust memory instead).
  expect_error("OFF\n2000000000 2000000000 0\n0 0 0\n", "off", ":2: ", "cannot fit");
  expect_error("OFF\n9223372036854775807 1 0\n", "off", ":2: ", "cannot fit");
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  expect_error(
      ply + std::string(24, '\0'), "ply", ": byte " + std::to_string(ply.size()) + ": ",
      "1099511627776 'vertex' elements (header line 3) need at least 12 bytes each, only 24 are left");
  std::string stl = binary_stl("", tetra_tris(0.0));
  stl[80] = stl[81] = stl[82] = stl[83] = '\xff';
  expect_error(stl, "stl", ": byte 80: ", "triangle count 4294967295 cannot fit");
  // A face list claiming four billion corners in a file of a few bytes.
  Bytes b;
  b.s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\nproperty uchar y\n"
      "property uchar z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  b.s += std::string(9, '\0');
  b.put<uint32_t>(0xFFFFFFFFu).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2);
  expect_error(b.s, "ply", ": byte ", "file ends in face 0 of 1");
}

TEST(ReadMeshErrors, MissingFileUnknownExtensionDirectory) {
  const auto dir = std::filesystem::temp_directory_path() / ("mm_io_err_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "d.obj");
  const auto message = [](const std::string& path) -> std::string {
    try {
      read_mesh(path);
    } catch (const ReadError& e) {
      return e.what();
    }
    return "";
  };
  const std::string missing = (dir / "missing.obj").string();
  EXPECT_EQ(message(missing).rfind(missing + ": cannot open", 0), 0u) << message(missing);
  const std::string xyz = (dir / "points.xyz").string();
  EXPECT_EQ(message(xyz).rfind(xyz + ": unknown mesh extension 'xyz'", 0), 0u) << message(xyz);
  const std::string d = (dir / "d.obj").string();
  EXPECT_EQ(message(d), d + ": not a regular file");
  EXPECT_NE(parse_error("v 0 0 0", "vrml").find("unknown mesh format"), std::string::npos);
  std::filesystem::remove_all(dir);
}
