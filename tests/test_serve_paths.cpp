// resolve_under_root keeps client paths inside --root: relative paths under it resolve; absolute paths,
// '..' components and symlinks that lead out are refused with the reason; safe_file_name keeps only a
// base name of safe characters.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/serve/safe_path.hpp"

namespace fs = std::filesystem;
using namespace mm;

namespace {

struct ServePaths : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("mm-test-serve-" + std::to_string(::getpid()));
  fs::path root = dir / "root", outside = dir / "outside";
  void SetUp() override {
    fs::create_directories(root / "sub");
    fs::create_directories(outside);
    std::ofstream(root / "sub" / "a.obj") << "v 0 0 0\n";
    std::ofstream(outside / "secret.obj") << "v 0 0 0\n";
    fs::create_directory_symlink(outside, root / "out");
    fs::create_symlink(outside / "secret.obj", root / "sub" / "link.obj");
    fs::create_symlink(root / "sub" / "a.obj", root / "inner.obj");  // a symlink that stays inside
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string why(const std::string& rel) {
    try {
      resolve_under_root(root, rel);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(ServePaths, RelativePathsUnderTheRootResolve) {
  EXPECT_EQ(resolve_under_root(root, "sub/a.obj"), fs::canonical(root / "sub" / "a.obj"));
  EXPECT_EQ(resolve_under_root(root, "./sub/a.obj"), fs::canonical(root / "sub" / "a.obj"));
  EXPECT_EQ(resolve_under_root(root, "inner.obj"), fs::canonical(root / "sub" / "a.obj"));
}

TEST_F(ServePaths, DotDotAbsoluteAndSymlinksOutAreRefused) {
  EXPECT_NE(why("../outside/secret.obj").find("'..' is refused"), std::string::npos);
  EXPECT_NE(why("sub/../../outside/secret.obj").find("'..' is refused"), std::string::npos);
  EXPECT_NE(why((outside / "secret.obj").string()).find("absolute"), std::string::npos);
  EXPECT_NE(why("out/secret.obj").find("outside --root"), std::string::npos);
  EXPECT_NE(why("sub/link.obj").find("outside --root"), std::string::npos);
  EXPECT_NE(why("sub/missing.obj").find("not found"), std::string::npos);
}

TEST_F(ServePaths, ARootThatIsAPrefixOfASiblingDoesNotAdmitTheSibling) {
  fs::create_directories(dir / "rootx");
  std::ofstream(dir / "rootx" / "b.obj") << "v 0 0 0\n";
  fs::create_symlink(dir / "rootx" / "b.obj", root / "sibling.obj");
  EXPECT_NE(why("sibling.obj").find("outside --root"), std::string::npos);
}

TEST(ServeNames, UploadNamesAreReducedToSafeBaseNames) {
  EXPECT_EQ(safe_file_name("spot.obj"), "spot.obj");
  EXPECT_EQ(safe_file_name("../../etc/x.obj"), "x.obj");
  EXPECT_EQ(safe_file_name("C:\\models\\cow.off"), "cow.off");
  EXPECT_EQ(safe_file_name("my cow (1).ply"), "my_cow__1_.ply");
  EXPECT_EQ(safe_file_name(".hidden.obj"), "hidden.obj");
  EXPECT_EQ(safe_file_name("../.."), "");
}

}  // namespace
