// Test helpers of the check module: a minimal OBJ reader for the tiny regression meshes in
// tests/data/check (v and f lines, 1-based indices, no error checks) and small meshes built in code.
#pragma once
#include <fstream>
#include <sstream>
#include <string>

#include "engine/core/mesh.hpp"

namespace mm::test {

inline std::string check_data(const std::string& name) { return std::string(MM_TEST_DATA) + "/check/" + name; }

inline TriMesh load_obj(const std::string& path) {
  TriMesh m;
  std::ifstream in(path);
  std::string line, tag;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    s >> tag;
    if (tag == "v") {
      Vec3 p;
      s >> p[0] >> p[1] >> p[2];
      m.V.push_back(p);
    } else if (tag == "f") {
      Tri t;
      s >> t[0] >> t[1] >> t[2];
      m.F.push_back({t[0] - 1, t[1] - 1, t[2] - 1});
    }
    tag.clear();
  }
  return m;
}

// Axis-aligned cube [-1, 1]^3, faces counter-clockwise seen from outside.
inline TriMesh cube() {
  TriMesh m;
  for (int i = 0; i < 8; ++i) m.V.push_back(Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  m.F = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
         {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

}  // namespace mm::test
