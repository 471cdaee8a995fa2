// Writers: write -> read gives bitwise the same positions and the same faces (OBJ through the shortest
// round-trip decimal form, PLY through raw doubles); writes are atomic (no temporary left behind, nothing
// created on failure).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "tests/test_io_util.hpp"

using namespace mm;
using namespace mm::test;
namespace fs = std::filesystem;

namespace {

// Positions of every kind: ordinary, huge, tiny, subnormal, signed zeros, integers, infinities.
TriMesh awkward_mesh(int nv, int nf, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> e(-1074, 1023), kind(0, 7), pick(0, nv - 1);
  TriMesh m;
  for (int i = 0; i < nv; ++i) {
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      switch (kind(rng)) {
        case 0:
          v[k] = std::ldexp(u(rng), e(rng));
          break;
        case 1:
          v[k] = std::nextafter(0.0, u(rng));
          break;
        case 2:
          v[k] = u(rng) < 0 ? -0.0 : 0.0;
          break;
        case 3:
          v[k] = std::round(u(rng) * 1e6);
          break;
        case 4:
          v[k] = u(rng) < 0 ? -INFINITY : INFINITY;
          break;
        default:
          v[k] = u(rng) * 1000;
          break;
      }
    }
    m.V.push_back(v);
  }
  for (int f = 0; f < nf; ++f) m.F.push_back({pick(rng), pick(rng), pick(rng)});
  return m;
}

void expect_bitwise(const TriMesh& a, const TriMesh& b) {
  ASSERT_EQ(a.V.size(), b.V.size());
  ASSERT_EQ(a.F, b.F);
  for (size_t i = 0; i < a.V.size(); ++i)
    ASSERT_EQ(std::memcmp(a.V[i].data(), b.V[i].data(), 3 * sizeof(double)), 0)
        << "vertex " << i << ": " << a.V[i].transpose() << " vs " << b.V[i].transpose();
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("mm_io_rt_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& f : fs::directory_iterator(path)) names.push_back(f.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

}  // namespace

TEST(WriteMesh, ObjAndPlyRoundTripBitwise) {
  TempDir dir;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const TriMesh m = awkward_mesh(2000, 3000, seed);
    for (const char* ext : {"obj", "ply", "PLY"}) {
      const std::string path = (dir.path / (std::string("m.") + ext)).string();
      write_mesh(path, m);
      expect_bitwise(m, read_mesh(path));
    }
  }
  EXPECT_EQ(dir.files(), (std::vector<std::string>{"m.PLY", "m.obj", "m.ply"}));
}

// Files of 1 MiB and more are written with O_DIRECT (whole blocks) and a buffered tail; where the file
// system refuses O_DIRECT (tmpfs: /dev/shm), buffered. Both must give the same bytes back.
TEST(WriteMesh, LargeFilesRoundTripBitwise) {
  TempDir dir;
  const TriMesh m = awkward_mesh(40000, 60000, 11);
  std::vector<fs::path> places{dir.path};
  if (fs::is_directory("/dev/shm")) places.push_back(fs::path("/dev/shm"));
  for (const fs::path& place : places)
    for (const char* name : {"big.obj", "big.ply"}) {
      const fs::path path = place / (std::to_string(::getpid()) + name);
      write_mesh(path.string(), m);
      EXPECT_GT(fs::file_size(path), size_t{1} << 20);
      EXPECT_NE(fs::file_size(path) % 4096, 0u);  // a tail after the whole blocks
      expect_bitwise(m, read_mesh(path.string()));
      fs::remove(path);
    }
}

TEST(WriteMesh, SinglePrecisionReadsBackAsTheFloats) {
  TempDir dir;
  TriMesh m = awkward_mesh(2000, 3000, 7);
  for (Vec3& v : m.V)  // within float range (beyond it the float is inf, which also reads back as such)
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(v[k]) && std::abs(v[k]) > 1e30) v[k] = std::ldexp(v[k], -900);
  auto to_float = [](TriMesh x) {
    for (Vec3& v : x.V)
      for (int k = 0; k < 3; ++k) v[k] = static_cast<double>(static_cast<float>(v[k]));
    return x;
  };
  for (const char* ext : {"obj", "ply"}) {
    const std::string path = (dir.path / (std::string("s.") + ext)).string();
    write_mesh(path, m, Precision::Single);
    // The text is the float's shortest form: a reader that parses into float gets the float; ours
    // parses into double, so rounding what it reads to float gives the float again.
    expect_bitwise(to_float(m), to_float(read_mesh(path)));
    write_mesh(path + ".d." + ext, m, Precision::Double);
    EXPECT_LT(fs::file_size(path), fs::file_size(path + ".d." + ext)) << ext;
  }
}

TEST(WriteMesh, ObjFrameEqualsWriteMesh) {
  TempDir dir;
  const TriMesh m = awkward_mesh(3000, 5000, 13);
  const std::string faces = obj_face_lines(m.F);
  for (Precision p : {Precision::Double, Precision::Single}) {
    write_mesh((dir.path / "a.obj").string(), m, p);
    write_obj_frame((dir.path / "b.obj").string(), m.V, faces, p);
    std::ifstream a(dir.path / "a.obj", std::ios::binary), b(dir.path / "b.obj", std::ios::binary);
    const std::string ta((std::istreambuf_iterator<char>(a)), {}), tb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(ta.empty());
    EXPECT_EQ(ta, tb);
  }
}

TEST(WriteMesh, NanStaysNan) {
  TempDir dir;
  TriMesh m;
  m.V = {Vec3(NAN, 1, 2), Vec3(0, -NAN, 0), Vec3(0, 0, 1)};
  m.F = {{0, 1, 2}};
  for (const char* name : {"n.obj", "n.ply"}) {
    write_mesh((dir.path / name).string(), m);
    const TriMesh r = read_mesh((dir.path / name).string());
    EXPECT_TRUE(std::isnan(r.V[0][0]) && std::isnan(r.V[1][1])) << name;
    EXPECT_EQ(r.V[2], m.V[2]);
  }
}

TEST(WriteMesh, OverwritesAndFailsCleanly) {
  TempDir dir;
  const TriMesh a = awkward_mesh(10, 5, 7), b = awkward_mesh(20, 9, 8);
  const std::string path = (dir.path / "x.obj").string();
  write_mesh(path, a);
  write_mesh(path, b);
  expect_bitwise(b, read_mesh(path));
  EXPECT_THROW(write_mesh((dir.path / "missing" / "y.obj").string(), a), Error);
  EXPECT_THROW(write_mesh((dir.path / "y.stl").string(), a), Error);
  EXPECT_THROW(write_mesh((dir.path / "noext").string(), a), Error);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x.obj"});
  try {
    write_mesh((dir.path / "y.off").string(), a);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("y.off"), std::string::npos) << e.what();
  }
}
