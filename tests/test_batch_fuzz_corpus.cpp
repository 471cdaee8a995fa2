// The fuzz targets (tests/fuzz/targets.hpp) over their seed corpus (tests/fuzz/corpus/TARGET/) and over
// every input a fuzzer found a bug with (tests/data/fuzz/TARGET/, kept as regression files): each input is
// refused with the right error kind naming the file, or gives a result that satisfies the parser's
// invariant. Under scripts/sanitize the memory bound is checked too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "tests/fuzz/targets.hpp"

namespace fs = std::filesystem;

namespace {

using Target = std::function<void(std::string_view)>;

// Runs `target` on every file of the seed and regression folders; returns how many it ran.
int run_all(const std::string& name, const Target& target) {
  int runs = 0;
  for (const fs::path& dir : {fs::path(MM_SOURCE_DIR) / "tests/fuzz/corpus" / name, fs::path(MM_TEST_DATA) / "fuzz" / name}) {
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      std::ifstream in(e.path(), std::ios::binary);
      std::stringstream s;
      s << in.rdbuf();
      const std::string data = s.str();
      try {
        target(data);
      } catch (const mm::fuzz::Violation& v) {
        ADD_FAILURE() << e.path() << ": " << v.what();
      }
      ++runs;
    }
  }
  return runs;
}

}  // namespace

TEST(FuzzCorpus, ObjInputsAreRefusedOrInRange) { EXPECT_GT(run_all("obj", mm::fuzz::obj), 3); }
TEST(FuzzCorpus, OffInputsAreRefusedOrInRange) { EXPECT_GT(run_all("off", mm::fuzz::off), 3); }
TEST(FuzzCorpus, PlyInputsAreRefusedOrInRange) { EXPECT_GT(run_all("ply", mm::fuzz::ply), 5); }
TEST(FuzzCorpus, StlInputsAreRefusedOrInRange) { EXPECT_GT(run_all("stl", mm::fuzz::stl), 3); }
TEST(FuzzCorpus, FeatureFilesAreRefusedOrValid) { EXPECT_GT(run_all("features", mm::fuzz::features), 5); }
TEST(FuzzCorpus, ManifestsAreRefusedOrValid) { EXPECT_GT(run_all("manifest", mm::fuzz::manifest), 5); }
TEST(FuzzCorpus, ValidationAcceptsOnlyClosedGenusZero) { EXPECT_GT(run_all("validate", mm::fuzz::validate), 10); }

// The oracle can fail: an open mesh handed to it directly is a violation.
TEST(FuzzCorpus, ClosedGenusZeroOracleCatchesAnOpenMesh) {
  mm::TriMesh open;
  open.V = {mm::Vec3(0, 0, 0), mm::Vec3(1, 0, 0), mm::Vec3(0, 1, 0)};
  open.F = {{0, 1, 2}};
  EXPECT_THROW(mm::fuzz::closed_genus0(open, "open"), mm::fuzz::Violation);
}
