// Extended tier: every model of the shared corpus (MM_SHARED_MODELS, skipped when absent) reads with the
// vertex and face counts of its README (bad/ models: the counts their own headers and statements give),
// with every index in range; a rewrite as OBJ and PLY reads back bitwise equal.
#include <filesystem>

#include "tests/test_io_util.hpp"

using namespace mm;
using namespace mm::test;
namespace fs = std::filesystem;

namespace {

struct Model {
  const char* file;
  int vertices, faces;
};

const Model kModels[] = {
    {"sphere.obj", 382, 760},
    {"decimated-knight.off", 502, 1000},
    {"cow.off", 2762, 5520},
    {"spot.obj", 2930, 5856},
    {"bunny.off", 3485, 6966},
    {"decimated-max.obj", 5272, 10540},
    {"homer.obj", 6002, 12000},
    {"armadillo.obj", 43243, 86482},
    {"horse.ply", 48485, 96966},
    {"bad/fertility.off", 4494, 9000},
    {"bad/woody.obj", 694, 1267},
    {"bad/truck.obj", 2956, 4770},
    {"bad/cow-pinched.obj", 2903, 5804},
};

}  // namespace

TEST(SharedModels, ReadWithListedCountsAndRoundTrip) {
  const fs::path root = MM_SHARED_MODELS;
  if (!fs::exists(root)) GTEST_SKIP() << "no shared models at " << root;
  const fs::path tmp = fs::temp_directory_path() / ("mm_io_models_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  for (const Model& m : kModels) {
    const std::string path = (root / m.file).string();
    if (!fs::exists(path)) {
      ADD_FAILURE() << "missing " << path;
      continue;
    }
    const TriMesh mesh = read_mesh(path);
    EXPECT_EQ(mesh.num_vertices(), m.vertices) << m.file;
    EXPECT_EQ(mesh.num_faces(), m.faces) << m.file;
    for (const Tri& t : mesh.F)
      for (int32_t i : t) ASSERT_TRUE(i >= 0 && i < mesh.num_vertices()) << m.file;
    for (const char* ext : {".obj", ".ply"}) {
      const std::string out = (tmp / (fs::path(m.file).stem().string() + ext)).string();
      write_mesh(out, mesh);
      const TriMesh back = read_mesh(out);
      ASSERT_EQ(back.F, mesh.F) << out;
      ASSERT_EQ(back.V.size(), mesh.V.size()) << out;
      EXPECT_EQ(std::memcmp(back.V.data(), mesh.V.data(), mesh.V.size() * sizeof(Vec3)), 0) << out;
    }
  }
  fs::remove_all(tmp);
}
