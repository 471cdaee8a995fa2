// Batch mode: manifest errors, sharding partitions, isolation of failing pairs, resume, interruption.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "engine/batch/batch.hpp"
#include "engine/core/error.hpp"
#include "tests/morph_fixtures.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

BatchOptions quick() {
  BatchOptions o;
  o.progress = false;
  o.morph.error_samples = 2000;
  return o;
}

// Two valid pairs of small generated shapes and one whose target is an open mesh.
fs::path write_manifest(const fs::path& dir) {
  test::write_open_mesh(dir / "open.obj");
  test::write_text(dir / "m.json", R"({"pairs": [
    {"name": "sphere-plate", "source": "gen:icosphere:2", "target": "gen:plate:4", "frames": 3},
    {"name": "broken", "source": "gen:icosphere:2", "target": "open.obj", "frames": 3},
    {"name": "plate-sphere", "source": "gen:plate:4", "target": "gen:icosphere:2", "frames": 2}]})");
  return dir / "m.json";
}

}  // namespace

TEST(Manifest, Errors) {
  const fs::path d = test::temp_dir("manifest");
  EXPECT_THROW(read_manifest((d / "missing.json").string()), ReadError);
  test::write_text(d / "bad.json", "{\"pairs\": [");
  try {
    read_manifest((d / "bad.json").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  test::write_text(d / "dup.json", R"([{"name": "a", "source": "x", "target": "y"},
                                       {"name": "a", "source": "x", "target": "z"}])");
  try {
    read_manifest((d / "dup.json").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate name 'a'"), std::string::npos) << e.what();
  }
  test::write_text(d / "nokey.json", R"([{"name": "a", "source": "x"}])");
  EXPECT_THROW(read_manifest((d / "nokey.json").string()), InputError);
  test::write_text(d / "unsafe.json", R"([{"name": "../up", "source": "x", "target": "y"}])");
  EXPECT_THROW(read_manifest((d / "unsafe.json").string()), InputError);
  test::write_text(d / "ok.json", R"({"pairs": [{"name": "a", "source": "x.obj", "target": "/abs/y.obj"}]})");
  const auto pairs = read_manifest((d / "ok.json").string());
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].source, (d / "x.obj").string());  // relative to the manifest
  EXPECT_EQ(pairs[0].target, "/abs/y.obj");
}

TEST(Manifest, ShardsPartitionIt) {
  std::vector<BatchPair> all(17);
  for (size_t i = 0; i < all.size(); ++i) all[i].name = std::to_string(i) + "p";  // ("p" + s: GCC 12 -Wrestrict false positive)
  for (int n = 1; n <= 5; ++n) {
    std::multiset<std::string> seen;
    for (int k = 1; k <= n; ++k)
      for (const BatchPair& p : shard(all, k, n)) seen.insert(p.name);
    EXPECT_EQ(seen.size(), all.size());
    for (const BatchPair& p : all) EXPECT_EQ(seen.count(p.name), 1u) << n;
  }
  EXPECT_THROW(shard(all, 0, 3), OptionError);
  EXPECT_THROW(shard(all, 4, 3), OptionError);
}

TEST(Batch, IsolatesFailuresAndMatchesMorph) {
  const fs::path d = test::temp_dir("batch");
  const fs::path m = write_manifest(d);
  const nlohmann::json s = run_batch(m.string(), d / "out", quick(), Exec{});
  EXPECT_EQ(s["totals"]["ok"], 2);
  EXPECT_EQ(s["totals"]["failed"], 1);
  EXPECT_EQ(s["pairs"][1]["status"], "failed");
  EXPECT_NE(s["pairs"][1]["error"].get<std::string>().find("open.obj"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "out" / "broken"));
  EXPECT_TRUE(fs::is_regular_file(d / "out" / "batch.json"));
  // The batch's output equals metamorph morph's on the same pair.
  MorphOptions mo = quick().morph;
  mo.frames = 3;
  morph_files("gen:icosphere:2", "gen:plate:4", mo, Exec{}, d / "single");
  for (const char* f : {"meta_source.obj", "meta_target.obj", "frames/frame_0002.obj"})
    EXPECT_EQ(slurp(d / "out" / "sphere-plate" / f), slurp(d / "single" / f)) << f;
}

TEST(Batch, InternalErrorOfAPairIsRecordedWithItsKindAndMakesTheBatchExit70) {
  const fs::path d = test::temp_dir("internal");
  const fs::path m = write_manifest(d);
  BatchOptions o = quick();
  o.jobs = 2;  // the failing pair runs beside another
  // The pair plate-sphere hits a broken invariant at the start of its warp, inside morph_files.
  o.run_pair = [](const BatchPair& p, const MorphOptions& mo, const Exec& exec, const fs::path& dir,
                  const ProgressFn& progress) {
    return morph_pair(p, mo, exec, dir, [&](const std::string& stage) {
      progress(stage);
      if (p.name == "plate-sphere" && stage == "warp") throw InternalError("warp: an invariant failed");
    });
  };
  const nlohmann::json s = run_batch(m.string(), d / "out", o, Exec{});
  EXPECT_EQ(s["pairs"][0]["status"], "ok");
  EXPECT_EQ(s["pairs"][1]["kind"], "invalid input");
  EXPECT_EQ(s["pairs"][1]["exit_status"], 2);
  EXPECT_EQ(s["pairs"][2]["status"], "failed");
  EXPECT_EQ(s["pairs"][2]["kind"], "internal error");
  EXPECT_EQ(s["pairs"][2]["exit_status"], 70);
  EXPECT_EQ(s["pairs"][2]["error"], "warp: an invariant failed");
  EXPECT_FALSE(fs::exists(d / "out" / "plate-sphere"));
  EXPECT_EQ(nlohmann::json::parse(slurp(d / "out" / "batch.json"))["pairs"][2]["kind"], "internal error");
  EXPECT_EQ(batch_exit_status(s), 70);  // a bug outranks the invalid input (which alone exits 1)
}

TEST(Batch, ExitStatusIsInterruptedThenInternalErrorThenFailureThenSuccess) {
  auto summary = [](int interrupted, std::vector<int> failed_statuses) {
    nlohmann::json s = {{"pairs", {{{"name", "ok"}, {"status", "ok"}}}},
                        {"totals", {{"interrupted", interrupted}, {"failed", failed_statuses.size()}}}};
    for (int st : failed_statuses) s["pairs"].push_back({{"status", "failed"}, {"exit_status", st}});
    return s;
  };
  EXPECT_EQ(batch_exit_status(summary(0, {})), 0);
  EXPECT_EQ(batch_exit_status(summary(0, {2, 1})), 1);
  EXPECT_EQ(batch_exit_status(summary(0, {2, 70, 1})), 70);
  EXPECT_EQ(batch_exit_status(summary(1, {70})), 130);
}

TEST(Batch, ResumeSkipsCompletePairs) {
  const fs::path d = test::temp_dir("resume");
  const fs::path m = write_manifest(d);
  run_batch(m.string(), d / "out", quick(), Exec{});
  const auto stamp = fs::last_write_time(d / "out" / "sphere-plate" / "report.json");
  fs::remove_all(d / "out" / "plate-sphere");  // as if the batch had been killed before this pair
  BatchOptions o = quick();
  o.resume = true;
  const nlohmann::json s = run_batch(m.string(), d / "out", o, Exec{});
  EXPECT_EQ(s["pairs"][0]["status"], "complete (resumed)");
  EXPECT_EQ(s["pairs"][2]["status"], "ok");
  EXPECT_EQ(fs::last_write_time(d / "out" / "sphere-plate" / "report.json"), stamp);
  EXPECT_TRUE(output_complete(d / "out" / "plate-sphere", read_manifest(m.string())[2]));
  // A report that lost its fields (or never was JSON) makes the output incomplete, never a crash.
  const BatchPair p = read_manifest(m.string())[0];
  for (const char* bad : {R"({"options": 1, "source": [2]})", R"({"options": {}, "source": {"path": 3}})", "{", ""}) {
    test::write_text(d / "out" / "sphere-plate" / "report.json", bad);
    EXPECT_FALSE(output_complete(d / "out" / "sphere-plate", p)) << bad;
  }
  o.resume = true;
  const nlohmann::json again = run_batch(m.string(), d / "out", o, Exec{});
  EXPECT_EQ(again["pairs"][0]["status"], "ok");  // morphed again
}

// --max-input-vertices changes what a pair's morph is (its inputs may be reduced): an output made with
// another value is not complete, whether or not any input is large enough to be reduced.
TEST(Batch, ResumeMorphsAgainPairsMadeWithAnotherMaxInputVertices) {
  const fs::path d = test::temp_dir("resume-reduce");
  const fs::path m = write_manifest(d);
  const nlohmann::json first = run_batch(m.string(), d / "out", quick(), Exec{});
  BatchOptions o = quick();
  o.resume = true;
  o.morph.max_input_vertices = 1000000;
  const nlohmann::json s = run_batch(m.string(), d / "out", o, Exec{});
  const nlohmann::json again = run_batch(m.string(), d / "out", o, Exec{});
  int ok = 0;
  for (size_t i = 0; i < first["pairs"].size(); ++i) {
    if (first["pairs"][i]["status"] != "ok") continue;  // the manifest's broken pair
    ++ok;
    EXPECT_EQ(s["pairs"][i]["status"], "ok") << s["pairs"][i]["name"];
    EXPECT_EQ(again["pairs"][i]["status"], "complete (resumed)") << again["pairs"][i]["name"];
  }
  EXPECT_EQ(ok, 2);
}

TEST(Batch, StopFlagInterruptsCleanly) {
  const fs::path d = test::temp_dir("stop");
  const fs::path m = write_manifest(d);
  batch_stop_flag() = true;
  const nlohmann::json s = run_batch(m.string(), d / "out", quick(), Exec{});
  batch_stop_flag() = false;
  EXPECT_EQ(s["totals"]["interrupted"], 3);
  EXPECT_FALSE(fs::exists(d / "out" / "sphere-plate"));
}

TEST(Batch, MergeJoinsShardsInManifestOrderAndRefusesMismatchedShards) {
  const fs::path d = test::temp_dir("merge");
  const fs::path m = write_manifest(d);
  BatchOptions o = quick();
  o.shard_n = 2;
  o.shard_k = 1;
  run_batch(m.string(), d / "s1", o, Exec{});
  o.shard_k = 2;
  run_batch(m.string(), d / "s2", o, Exec{});
  const nlohmann::json j = merge_batches({(d / "s1/batch.json").string(), (d / "s2/batch.json").string()});
  EXPECT_EQ(j["totals"]["pairs"], 3);
  EXPECT_EQ(j["totals"]["failed"], 1);
  std::vector<std::string> names;
  for (const nlohmann::json& p : j["pairs"]) names.push_back(p["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"sphere-plate", "broken", "plate-sphere"}));  // shards given 2, 1:
  EXPECT_EQ(merge_batches({(d / "s2/batch.json").string(), (d / "s1/batch.json").string()})["pairs"], j["pairs"]);
  EXPECT_THROW(merge_batches({(d / "s1/batch.json").string(), (d / "s1/batch.json").string()}), InputError);
  test::write_text(d / "third.json", R"({"shard": "2/3", "pairs": [{"name": "x", "status": "ok"}], "totals": {}})");
  try {
    merge_batches({(d / "s1/batch.json").string(), (d / "third.json").string()});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("third.json: shard 2/3"), std::string::npos) << e.what();
  }
}
