// Helpers shared by the io tests: in-memory parsing, error capture, tiny binary file builders.
#pragma once
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm::test {

inline std::string data_path(const std::string& file) { return std::string(MM_TEST_DATA) + "/io/" + file; }

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The ReadError message of parsing `data` as `ext`, or "" when it parsed.
inline std::string parse_error(const std::string& data, const std::string& ext) {
  try {
    parse_mesh(data, "mem." + ext, ext);
  } catch (const ReadError& e) {
    return e.what();
  }
  return "";
}

// Appends values in a chosen byte order.
struct Bytes {
  std::string s;
  bool big = false;
  template <class T>
  Bytes& put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    const bool swap = big != (std::endian::native == std::endian::big);
    for (size_t i = 0; i < sizeof(T); ++i) s += static_cast<char>(b[swap ? sizeof(T) - 1 - i : i]);
    return *this;
  }
};

inline Tri tri(int a, int b, int c) { return Tri{a, b, c}; }

inline std::string crlf(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '\n') r += '\r';
    r += c;
  }
  return r;
}

inline void expect_same(const TriMesh& a, const TriMesh& b) {
  ASSERT_EQ(a.V.size(), b.V.size());
  ASSERT_EQ(a.F.size(), b.F.size());
  for (size_t i = 0; i < a.V.size(); ++i) EXPECT_EQ(a.V[i], b.V[i]) << "vertex " << i;
  EXPECT_EQ(a.F, b.F);
}

// Six vertices with mixed types and a skipped list; a "material" element with a list; then either a face
// element (a quad and a triangle, uint16 counts, uint32 indices) or a tristrips element with restarts.
inline std::string binary_ply(bool big, bool strips) {
  Bytes b;
  b.big = big;
  b.s =
      std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\ncomment generated\nelement vertex 6\nproperty short id\nproperty float x\nproperty double y\n"
      "property list uchar float junk\nproperty int8 z\nelement material 2\nproperty list int uchar name\n"
      "property float shine\n" +
      (strips ? "element tristrips 1\nproperty list int int vertex_indices\n"
              : "element face 2\nproperty list ushort uint vertex_indices\nproperty list uchar float uv\n") +
      "end_header\n";
  for (int i = 0; i < 6; ++i) {
    b.put<int16_t>(static_cast<int16_t>(100 + i)).put<float>(0.5f * i).put<double>(-1.25 * i);
    b.put<uint8_t>(static_cast<uint8_t>(i % 3));
    for (int k = 0; k < i % 3; ++k) b.put<float>(9.f);
    b.put<int8_t>(static_cast<int8_t>(i - 3));
  }
  for (int i = 0; i < 2; ++i) {
    b.put<int32_t>(3);
    b.s += "abc";
    b.put<float>(1.f);
  }
  if (strips) {
    const std::vector<int32_t> list = {0, 1, 2, 3, -1, 2, 3, 4, 5, -1, 0, 0, 1, 2};
    b.put<int32_t>(static_cast<int32_t>(list.size()));
    for (int32_t i : list) b.put<int32_t>(i);
  } else {
    b.put<uint16_t>(4).put<uint32_t>(0).put<uint32_t>(1).put<uint32_t>(3).put<uint32_t>(2);
    b.put<uint8_t>(2).put<float>(0.f).put<float>(1.f);
    b.put<uint16_t>(3).put<uint32_t>(2).put<uint32_t>(3).put<uint32_t>(5);
    b.put<uint8_t>(0);
  }
  return b.s;
}

inline std::string binary_stl(const std::string& header, const std::vector<std::array<Vec3, 3>>& tris) {
  Bytes b;
  b.s = header;
  b.s.resize(80, ' ');
  b.put<uint32_t>(static_cast<uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) b.put<float>(0.f);
    for (const Vec3& v : t)
      for (int k = 0; k < 3; ++k) b.put<float>(static_cast<float>(v[k]));
    b.put<uint16_t>(0);
  }
  return b.s;
}

inline std::vector<std::array<Vec3, 3>> tetra_tris(double zero) {
  const Vec3 o(zero, 0, -zero), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  return {{o, y, x}, {o, x, z}, {o, z, y}, {x, y, z}};
}

}  // namespace mm::test
