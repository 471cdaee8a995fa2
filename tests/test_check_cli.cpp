// `metamorph info`: exit status 0 on a valid file, 2 on an invalid one (with the problem printed),
// 1 on an unreadable one; --json output parses and agrees with the exit status; the surface defects
// printed and in the JSON.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli_util.hpp"

namespace {
using mm::test::CliRun;

CliRun info(const std::string& args) { return mm::test::run_cli("info " + args); }

std::string data(const std::string& name) { return std::string(MM_TEST_DATA) + "/check/" + name; }
}  // namespace

class InfoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(MM_CLI)) GTEST_SKIP() << "metamorph binary not built: " << MM_CLI;
  }
};

TEST_F(InfoCli, ValidFileExitsZero) {
  const CliRun r = info(data("octahedron.obj"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("valid"), std::string::npos) << r.out;
}

TEST_F(InfoCli, InvalidFileExitsTwoAndSaysWhy) {
  const CliRun r = info(data("pinched_vertex.obj"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("vertex 0 is non-manifold: 2 separate fans"), std::string::npos) << r.out;
}

TEST_F(InfoCli, UnreadableFileExitsOne) {
  const std::string bad = (std::filesystem::temp_directory_path() / "mm_check_cli_corrupt.off").string();
  {
    std::ofstream f(bad);
    f << "OFF\n4 2 0\n0 0 0\n1 0\n";  // truncated
  }
  const CliRun r = info(bad);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("mm_check_cli_corrupt.off"), std::string::npos) << r.out;
  std::filesystem::remove(bad);
  EXPECT_EQ(info(data("no_such_file.obj")).status, 1);
}

TEST_F(InfoCli, JsonAgreesWithExitStatus) {
  for (const char* file : {"octahedron.obj", "torus.obj"}) {
    CliRun r = info("--json " + data(file));
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["valid_morph_input"].get<bool>(), r.status == 0) << file;
    EXPECT_EQ(j["problems"].empty(), r.status == 0) << file;
  }
  const nlohmann::json t = nlohmann::json::parse(info("--json " + data("torus.obj")).out);
  EXPECT_EQ(t["genus"].get<int>(), 1);
}

TEST_F(InfoCli, ReportsFoldedEdgesAndSelfIntersectingPairs) {
  // A closed pillow: one triangle and its reverse, folded flat onto each other (3 folded edges, 1 pair).
  const std::string pillow = (std::filesystem::temp_directory_path() / "mm_check_cli_pillow.obj").string();
  {
    std::ofstream f(pillow);
    f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n";
  }
  const CliRun text = info(pillow);
  EXPECT_NE(text.out.find("3 folded edges"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("1 self-intersecting face pairs"), std::string::npos) << text.out;
  const nlohmann::json j = nlohmann::json::parse(info("--json " + pillow).out);
  EXPECT_EQ(j["folded_edges"].get<int>(), 3);
  EXPECT_EQ(j["self_intersecting_pairs"].get<int>(), 1);
  // With a non-finite vertex nothing is measured: null, and the text says so.
  {
    std::ofstream f(pillow);
    f << "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n";
  }
  const nlohmann::json n = nlohmann::json::parse(info("--json " + pillow).out);
  EXPECT_TRUE(n["folded_edges"].is_null());
  EXPECT_TRUE(n["self_intersecting_pairs"].is_null());
  EXPECT_NE(info(pillow).out.find("not measured"), std::string::npos);
  std::filesystem::remove(pillow);
  const nlohmann::json o = nlohmann::json::parse(info("--json " + data("octahedron.obj")).out);
  EXPECT_EQ(o["folded_edges"].get<int>(), 0);
  EXPECT_EQ(o["self_intersecting_pairs"].get<int>(), 0);
}
