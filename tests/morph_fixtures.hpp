// Shared helpers of the morph and batch tests: small generated inputs written to a temporary folder.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm::test {

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("mm-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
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
