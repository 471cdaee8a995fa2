// Corrupt input never crashes a reader: every valid tiny file truncated at every byte offset, and with
// random bytes flipped, either parses into a mesh whose indices are all in range or throws mm::ReadError
// naming the file (any other exception, or a crash, fails).
#include <memory>
#include <random>
#include <typeinfo>

#include "tests/test_io_util.hpp"

using namespace mm;
using namespace mm::test;

namespace {

struct Sample {
  std::string name, ext, data;
};

std::vector<Sample> samples() {
  std::vector<Sample> s = {
      {"forms", "obj", slurp(data_path("forms.obj"))},
      {"forms-crlf", "obj", crlf(slurp(data_path("forms.obj")))},
      {"cube", "off", slurp(data_path("cube.off"))},
      {"tetra", "ply", slurp(data_path("tetra.ply"))},
      {"tetra", "stl", slurp(data_path("tetra.stl"))},
      {"le", "ply", binary_ply(false, false)},
      {"be", "ply", binary_ply(true, false)},
      {"strips", "ply", binary_ply(false, true)},
      {"bin", "stl", binary_stl("solid header", tetra_tris(-0.0))},
  };
  for (const Sample& x : s) EXPECT_EQ(parse_error(x.data, x.ext), "") << x.name << "." << x.ext;
  return s;
}

// Parses; records a failure on anything but success (indices in range) or a ReadError naming the file.
void check(const std::string& data, const Sample& s, const std::string& what) {
  const std::string name = s.name + "." + s.ext;
  // An exactly sized heap copy, so any read past the end is visible to AddressSanitizer.
  const auto copy = std::make_unique<char[]>(data.size());
  std::memcpy(copy.get(), data.data(), data.size());
  try {
    const TriMesh m = parse_mesh(std::string_view(copy.get(), data.size()), name, s.ext);
    for (const Tri& t : m.F)
      for (int32_t i : t) ASSERT_TRUE(i >= 0 && i < m.num_vertices()) << name << " " << what;
  } catch (const ReadError& e) {
    ASSERT_EQ(std::string(e.what()).rfind(name + ":", 0), 0u) << e.what();
  } catch (const std::exception& e) {
    FAIL() << name << " " << what << ": unexpected " << typeid(e).name() << ": " << e.what();
  }
}

}  // namespace

TEST(Fuzz, TruncatedAtEveryOffset) {
  int errors = 0;
  for (const Sample& s : samples()) {
    for (size_t n = 0; n < s.data.size(); ++n) {
      const std::string cut = s.data.substr(0, n);
      check(cut, s, "cut at " + std::to_string(n));
      errors += !parse_error(cut, s.ext).empty();
    }
  }
  EXPECT_GT(errors, 0);
}

TEST(Fuzz, RandomByteFlips) {
  std::mt19937_64 rng(12345);
  const char interesting[] = {'\0', '\n', '\r', ' ', '-', '/', '#', '9', 'e', '.', '\xff', '\x80'};
  for (const Sample& s : samples()) {
    std::uniform_int_distribution<size_t> pos(0, s.data.size() - 1);
    std::uniform_int_distribution<int> count(1, 4), byte(0, 255), which(0, sizeof(interesting) - 1),
        mode(0, 2);
    for (int iter = 0; iter < 3000; ++iter) {
      std::string d = s.data;
      for (int k = count(rng); k > 0; --k) {
        const size_t p = pos(rng);
        const int m = mode(rng);
        d[p] = m == 0   ? static_cast<char>(d[p] ^ (1 << (byte(rng) % 8)))
               : m == 1 ? static_cast<char>(byte(rng))
                        : interesting[which(rng)];
      }
      check(d, s, "flip iteration " + std::to_string(iter));
    }
  }
}
