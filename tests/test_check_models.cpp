// Extended tier (skipped without MM_SHARED_MODELS): every model of the shared corpus reads and is a valid
// morph input; every file in bad/ is refused by prepare_input with the right reason.
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/check/analyze.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {
const fs::path kModels = MM_SHARED_MODELS;

bool has(const MeshStats& s, const std::string& text) {
  for (const std::string& p : s.problems)
    if (p.find(text) != std::string::npos) return true;
  return false;
}

std::string refusal(const fs::path& file) {
  try {
    prepare_input(read_mesh(file.string()), file.filename().string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SharedModels, EveryGoodModelIsAValidMorphInput) {
  if (!fs::exists(kModels)) GTEST_SKIP() << "no shared models at " << kModels;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kModels)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")) continue;
    ++count;
    const TriMesh m = read_mesh(entry.path().string());
    const MeshStats s = analyze_mesh(m);
    EXPECT_TRUE(s.valid_morph_input) << entry.path() << ": " << (s.problems.empty() ? "" : s.problems[0]);
    EXPECT_EQ(s.genus, 0) << entry.path();
    const MorphInput in = prepare_input(m, entry.path().filename().string());
    EXPECT_GT(analyze_mesh(in.mesh).volume, 0) << entry.path();
  }
  EXPECT_GE(count, 9);
}

TEST(SharedModels, BadModelsAreRefusedWithTheRightReason) {
  if (!fs::exists(kModels)) GTEST_SKIP() << "no shared models at " << kModels;
  const fs::path bad = kModels / "bad";

  const MeshStats fertility = analyze_mesh(read_mesh((bad / "fertility.off").string()));
  EXPECT_TRUE(fertility.closed_manifold);
  EXPECT_EQ(fertility.genus, 4);
  EXPECT_EQ(refusal(bad / "fertility.off").rfind("fertility.off: genus 4 (closed, manifold", 0), 0u)
      << refusal(bad / "fertility.off");

  const MeshStats woody = analyze_mesh(read_mesh((bad / "woody.obj").string()));
  EXPECT_EQ(woody.boundary_edges, 119);
  EXPECT_EQ(refusal(bad / "woody.obj").rfind("woody.obj: open mesh: 119 boundary edges, e.g. edge (", 0), 0u)
      << refusal(bad / "woody.obj");

  const MeshStats truck = analyze_mesh(read_mesh((bad / "truck.obj").string()));
  EXPECT_EQ(truck.components, 50);
  EXPECT_GT(truck.boundary_edges, 0);
  EXPECT_GT(truck.nonmanifold_edges, 0);
  EXPECT_GT(truck.inconsistent_edges, 0);
  EXPECT_TRUE(has(truck, "50 components"));
  EXPECT_NE(refusal(bad / "truck.obj").find("truck.obj: "), std::string::npos);

  const MeshStats cow = analyze_mesh(read_mesh((bad / "cow-pinched.obj").string()));
  EXPECT_EQ(cow.boundary_edges, 0);
  EXPECT_EQ(cow.nonmanifold_edges, 0);
  EXPECT_EQ(cow.nonmanifold_vertices, 1);
  EXPECT_EQ(cow.nonmanifold_vertex_fans, 2);
  EXPECT_EQ(cow.euler, 1);
  EXPECT_EQ(refusal(bad / "cow-pinched.obj").rfind("cow-pinched.obj: non-manifold vertices: 1, e.g. vertex ", 0), 0u)
      << refusal(bad / "cow-pinched.obj");
}
