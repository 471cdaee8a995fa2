// Extended tier: the whole morph (paper 3.1-3.6) on the three shared pairs of ../shared/models/pairs and
// their reverses. For each: both warped embeddings valid, the features coincide, the metamesh is closed and
// genus 0, at t = 1 it is the target surface (Hausdorff < 1e-6 of the diagonal) and at t = 0 it is within 1%
// of the source (two-sided Hausdorff over the bbox diagonal). Skips without the shared models.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/check/analyze.hpp"
#include "engine/check/hausdorff.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/morph/morph.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {

void check_pair(const std::string& pair, bool reverse) {
  const fs::path dir = MM_SHARED_MODELS;
  const fs::path file = dir / "pairs" / (pair + ".json");
  if (!fs::exists(file)) GTEST_SKIP() << "no shared models";
  nlohmann::json j = nlohmann::json::parse(std::ifstream(file));
  std::string source = (dir / j["source"].get<std::string>()).string();
  std::string target = (dir / j["target"].get<std::string>()).string();
  MorphOptions opt;
  opt.features = file.string();
  if (reverse) {
    std::swap(source, target);
    for (auto& p : j["pairs"]) std::swap(p["source"], p["target"]);
    const fs::path rev = fs::temp_directory_path() / ("mm-test-" + pair + "-reverse.json");
    std::ofstream(rev) << j.dump();
    opt.features = rev.string();
  }
  SCOPED_TRACE(source + " -> " + target);
  const MorphComputation c = compute_morph(source, target, opt, Exec{});
  EXPECT_TRUE(c.warped_src.ok()) << c.warped_src.summary();
  EXPECT_TRUE(c.warped_tgt.ok()) << c.warped_tgt.summary();
  EXPECT_LE(c.residual, 1e-9);
  const MeshStats st = analyze_mesh(c.start);
  EXPECT_TRUE(st.closed_manifold);
  EXPECT_EQ(st.genus, 0);
  const TriMesh src = read_mesh(source), tgt = read_mesh(target);
  EXPECT_LT(hausdorff_relative(tgt, TriMesh{c.end, c.start.F}, HausdorffOptions{}, Exec{}), 1e-6);
  const double h0 = hausdorff_relative(src, c.start, HausdorffOptions{}, Exec{});
  EXPECT_LE(h0, 0.01);
  std::printf("%s -> %s: metamesh %zu vertices, source Hausdorff %.4f of the diagonal\n", source.c_str(),
              target.c_str(), c.start.V.size(), h0);
}

}  // namespace

TEST(MorphShared, ArmadilloHomer) { check_pair("armadillo-homer", false); }
TEST(MorphShared, HomerArmadillo) { check_pair("armadillo-homer", true); }
TEST(MorphShared, CowHorse) { check_pair("cow-horse", false); }
TEST(MorphShared, HorseCow) { check_pair("cow-horse", true); }
TEST(MorphShared, SpotCow) { check_pair("spot-cow", false); }
TEST(MorphShared, CowSpot) { check_pair("spot-cow", true); }
