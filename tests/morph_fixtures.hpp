// Shared helpers of the morph and batch tests: small generated inputs written to a temporary folder.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm::test {

// A fresh folder under the system's temporary folder, removed when the test program exits.
inline std::filesystem::path temp_dir(const std::string& name) {
  struct Cleanup {
    std::vector<std::filesystem::path> dirs;
    ~Cleanup() {
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Cleanup cleanup;
  const auto d = std::filesystem::temp_directory_path() / ("mm-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  cleanup.dirs.push_back(d);
  return d;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// An open mesh (a single triangle fan missing its cap): refused by validation.
inline void write_open_mesh(const std::filesystem::path& p) {
  write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n");
}

}  // namespace mm::test
