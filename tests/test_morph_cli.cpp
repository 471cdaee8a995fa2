// The metamorph binary: every exit status of the README's table (70, an internal error, which no input
// reaches, from metamorph_fault: the same commands with a stage hook that throws mm::InternalError at the
// stage named by METAMORPH_FAULT_STAGE, tests/fault_stage_hook.cpp), bitwise equal outputs for --threads 1 and 2, and
// faults: a morph killed with SIGKILL while writing leaves no output folder (and the next run clears what
// it left), a killed batch completes on --resume, a full file system and a read-only output folder give a
// clear error and leave nothing behind.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/cli_util.hpp"
#include "tests/morph_fixtures.hpp"

namespace fs = std::filesystem;
using mm::test::CliChild;
using mm::test::CliRun;
using mm::test::run_cli;

namespace {

// A quick morph between generated shapes.
const std::string kPair = "gen:icosphere:2 gen:u-capsule:8 --frames 3 --error-samples 1000";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Names in `dir` (hidden ones included), sorted.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The report without what may differ between two runs of the same morph: times and the thread count.
nlohmann::json stable(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto& [k, v] : j.items())
      if (k.find("seconds") == std::string::npos && k != "threads") out[k] = stable(v);
    return out;
  }
  if (j.is_array())
    for (nlohmann::json& v : j) v = stable(v);
  return j;
}

// Runs a shell script in a private mount namespace (root, or an unprivileged user namespace); "" when
// neither is allowed here. The script's output is returned.
std::string in_mount_namespace(const std::string& script, bool* ran) {
  for (const char* unshare : {"unshare -m", "unshare -r -m"}) {
    const CliRun probe = mm::test::run_shell(std::string(unshare) + " sh -c 'mount -t tmpfs tmpfs /mnt'");
    if (probe.status != 0) continue;
    *ran = true;
    return mm::test::run_shell(std::string(unshare) + " sh -c '" + script + "'").out;
  }
  *ran = false;
  return "";
}

class MorphCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(MM_CLI)) GTEST_SKIP() << "metamorph binary not built: " << MM_CLI;
  }
  const fs::path dir = mm::test::temp_dir("morph-cli");
};

}  // namespace

TEST_F(MorphCli, ExitStatusZeroOnSuccessAndHelp) {
  const CliRun ok = run_cli("morph " + kPair + " -o " + (dir / "ok").string());
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(fs::is_regular_file(dir / "ok" / "report.json"));
  EXPECT_EQ(run_cli("morph --help").status, 0);
}

TEST_F(MorphCli, ExitStatusOneOnAnUnreadableFile) {
  const CliRun r = run_cli("morph " + (dir / "missing.obj").string() + " gen:icosphere:2 -o " + (dir / "o").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("unreadable input: " + (dir / "missing.obj").string() + ": cannot open"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(MorphCli, ExitStatusTwoOnInvalidInput) {
  mm::test::write_open_mesh(dir / "open.obj");
  const CliRun r = run_cli("morph " + (dir / "open.obj").string() + " gen:icosphere:2 -o " + (dir / "o").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("invalid input: " + (dir / "open.obj").string() + ":"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("boundary"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(MorphCli, ExitStatus64OnAnInvalidOptionOrUsage) {
  const std::string out = " -o " + (dir / "o").string();
  for (const std::string& args : {"morph gen:icosphere:2 gen:u-capsule:8" + out + " --bogus",        // unknown option
                                  std::string("morph gen:icosphere:2 gen:u-capsule:8"),               // -o missing
                                  "morph gen:icosphere:2 gen:u-capsule:8" + out + " --topology nope",  // bad name
                                  "morph gen:icosphere:2 gen:u-capsule:8" + out + " --frames -1",      // out of range
                                  "morph gen:icosphere:2 gen:u-capsule:8" + out + " --steps 0",
                                  "morph gen:icosphere:2 gen:u-capsule:8" + out + " --max-input-vertices -1",
                                  "morph gen:cube gen:u-capsule:8" + out,                              // unknown shape
                                  std::string("nosuchcommand")}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 64) << args << "\n" << r.out;
  }
  const CliRun r = run_cli("morph gen:icosphere:2 gen:u-capsule:8" + out + " --topology nope");
  EXPECT_NE(r.out.find("invalid option: unknown topology 'nope'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(MorphCli, ExitStatus130WhenABatchIsInterrupted) {
  const fs::path manifest = dir / "manifest.json";
  mm::test::write_text(manifest, R"({"pairs": [
    {"name": "a", "source": "gen:icosphere:3", "target": "gen:u-capsule:10", "frames": 3},
    {"name": "b", "source": "gen:icosphere:3", "target": "gen:plate:6", "frames": 3},
    {"name": "c", "source": "gen:icosphere:3", "target": "gen:hand:48", "frames": 3}]})");
  CliChild batch({"batch", manifest.string(), "-o", (dir / "b").string(), "--jobs", "1"});
  ASSERT_TRUE(batch.await_line("a: sphere")) << batch.log();
  batch.signal(SIGINT);
  EXPECT_EQ(batch.wait(), 130) << batch.log();
  const nlohmann::json s = nlohmann::json::parse(slurp(dir / "b" / "batch.json"));
  EXPECT_GT(s["totals"]["interrupted"].get<int>(), 0);
}

TEST_F(MorphCli, ExitStatus70WithAClearMessageWhenAMorphHitsAnInternalErrorAndNothingIsLeft) {
  const CliRun r = mm::test::run_shell("METAMORPH_FAULT_STAGE=warp " + std::string(MM_CLI_FAULT) + " morph " + kPair +
                                       " -o " + (dir / "o").string());
  EXPECT_EQ(r.status, 70) << r.out;
  EXPECT_NE(r.out.find("metamorph: internal error (a bug, please report it): fault injected by metamorph_fault at "
                       "the start of stage warp"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("metamorph: sphere"), std::string::npos) << r.out;  // it got as far as the warp
  EXPECT_EQ(entries(dir), std::vector<std::string>{});                     // no output, no staging remains
  // Without the variable, the same binary morphs (the hook is all that differs from metamorph).
  const CliRun ok = run_cli("morph " + kPair + " -o " + (dir / "ok").string());
  const CliRun fault_ok = mm::test::run_shell(std::string(MM_CLI_FAULT) + " morph " + kPair + " -o " + (dir / "f").string());
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_EQ(fault_ok.status, 0) << fault_ok.out;
  EXPECT_EQ(slurp(dir / "f" / "meta_source.obj"), slurp(dir / "ok" / "meta_source.obj"));
}

TEST_F(MorphCli, BatchExits70WhenAPairFailsOnAnInternalErrorAndRecordsEachPairsKind) {
  mm::test::write_open_mesh(dir / "open.obj");
  const fs::path manifest = dir / "manifest.json";
  mm::test::write_text(manifest, R"({"pairs": [
    {"name": "bug", "source": "gen:icosphere:2", "target": "gen:u-capsule:8", "frames": 2},
    {"name": "open", "source": "gen:icosphere:2", "target": "open.obj", "frames": 2}]})");
  // The open target fails while reading, before the fault's stage; the other pair reaches it.
  const CliRun r = mm::test::run_shell("METAMORPH_FAULT_STAGE=sphere " + std::string(MM_CLI_FAULT) + " batch " +
                                       manifest.string() + " -o " + (dir / "b").string() + " --quiet");
  EXPECT_EQ(r.status, 70) << r.out;  // a bug outranks a failure (which alone exits 1)
  EXPECT_NE(r.out.find("failed: bug: fault injected by metamorph_fault"), std::string::npos) << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir / "b" / "batch.json"));
  EXPECT_EQ(s["totals"]["failed"], 2);
  EXPECT_EQ(s["pairs"][0]["kind"], "internal error");
  EXPECT_EQ(s["pairs"][0]["exit_status"], 70);
  EXPECT_EQ(s["pairs"][1]["kind"], "invalid input");
  EXPECT_EQ(s["pairs"][1]["exit_status"], 2);
  EXPECT_EQ(entries(dir / "b"), std::vector<std::string>{"batch.json"});
}

// --max-input-vertices reaches the engine: the larger input is reduced to that many vertices, the other
// is left alone, and the report says so (and keeps the file's sizes).
TEST_F(MorphCli, MaxInputVerticesReducesTheLargerInputAndTheReportSaysSo) {
  const CliRun r = run_cli("morph gen:icosphere:4 gen:u-capsule:8 --frames 2 --error-samples 1000 "
                           "--max-input-vertices 600 -o " + (dir / "r").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json rep = nlohmann::json::parse(slurp(dir / "r" / "report.json"));
  EXPECT_EQ(rep["options"]["max_input_vertices"], 600);
  EXPECT_GT(rep["source"]["vertices"].get<int>(), 600);
  EXPECT_EQ(rep["source"]["reduced"]["vertices"], 600);
  EXPECT_GT(rep["source"]["reduced"]["max_vertex_distance_relative"].get<double>(), 0.0);
  EXPECT_LE(rep["target"]["vertices"].get<int>(), 600) << "the target is small enough not to be reduced";
  EXPECT_TRUE(rep["target"]["reduced"].is_null());
}

// --threads applies inside the engine: one and two threads write the same bytes.
TEST_F(MorphCli, OneAndTwoThreadsWriteBitwiseEqualOutputs) {
  for (const char* threads : {"1", "2"}) {
    const CliRun r = run_cli("morph " + kPair + " --threads " + threads + " -o " + (dir / threads).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  int files = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir / "1")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), dir / "1");
    ASSERT_TRUE(fs::is_regular_file(dir / "2" / rel)) << rel;
    if (rel == "report.json") {
      const nlohmann::json a = nlohmann::json::parse(slurp(e.path())), b = nlohmann::json::parse(slurp(dir / "2" / rel));
      EXPECT_EQ(a["options"]["threads"], 1);
      EXPECT_EQ(b["options"]["threads"], 2);
      EXPECT_EQ(stable(a), stable(b));
    } else {
      EXPECT_TRUE(slurp(e.path()) == slurp(dir / "2" / rel)) << rel << " differs";
    }
    ++files;
  }
  EXPECT_EQ(files, 9);  // meta_source, meta_target, sphere_source, sphere_target, 3 frames, morph.glb, report
}

TEST_F(MorphCli, KilledWhileWritingLeavesNoOutputFolderAndTheNextRunClearsItsRemains) {
  // Many large frames, so that the write stage lasts; the kill comes once the first frame is on disk.
  const fs::path out = dir / "killed";
  const std::vector<std::string> args = {"morph", "gen:icosphere:4", "gen:u-capsule:24", "--frames", "400",
                                         "--frame-precision", "double", "--error-samples", "0", "-o", out.string()};
  bool killed_mid_write = false;
  {
    CliChild morph(args);
    ASSERT_TRUE(morph.await_line("metamorph: write")) << morph.log();
    for (int i = 0; i < 20000 && !killed_mid_write; ++i) {
      for (const fs::directory_entry& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind(".killed.tmp-", 0) == 0 && fs::exists(e.path() / "frames" / "frame_0000.obj"))
          killed_mid_write = true;
      if (!killed_mid_write) usleep(500);
    }
    morph.signal(SIGKILL);
    EXPECT_EQ(morph.wait(), -SIGKILL);
  }
  ASSERT_TRUE(killed_mid_write) << "the morph ended before its first frame was seen";
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(entries(dir), std::vector<std::string>{});  // the staging folder of the killed run
  std::string line;
  for (const std::string& a : args) line += a + " ";
  const CliRun again = run_cli(line);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(entries(dir), std::vector<std::string>{"killed"});  // the killed run's staging folder is gone
}

TEST_F(MorphCli, KilledBatchCompletesOnResume) {
  const fs::path manifest = dir / "manifest.json", out = dir / "batch";
  mm::test::write_text(manifest, R"({"pairs": [
    {"name": "a", "source": "gen:icosphere:2", "target": "gen:u-capsule:8", "frames": 3},
    {"name": "b", "source": "gen:icosphere:2", "target": "gen:plate:4", "frames": 3},
    {"name": "c", "source": "gen:icosphere:3", "target": "gen:u-capsule:10", "frames": 3}]})");
  {
    CliChild batch({"batch", manifest.string(), "-o", out.string(), "--jobs", "1"});
    ASSERT_TRUE(batch.await_line("[1/3]")) << batch.log();  // one pair done
    batch.signal(SIGKILL);
    EXPECT_EQ(batch.wait(), -SIGKILL);
  }
  EXPECT_FALSE(fs::exists(out / "batch.json"));
  const CliRun r = run_cli("batch " + manifest.string() + " -o " + out.string() + " --resume --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "batch.json"));
  int resumed = 0;
  for (const nlohmann::json& p : s["pairs"]) {
    const std::string status = p["status"];
    EXPECT_TRUE(status == "ok" || status == "complete (resumed)") << p.dump();
    resumed += status == "complete (resumed)";
  }
  EXPECT_GE(resumed, 1);
  EXPECT_EQ(entries(out), (std::vector<std::string>{"a", "b", "batch.json", "c"}));  // no staging remains
}

TEST_F(MorphCli, FullFileSystemGivesAClearErrorAndLeavesNothing) {
  const fs::path mnt = dir / "full";
  fs::create_directories(mnt);
  bool ran = false;
  const std::string out = in_mount_namespace("mount -t tmpfs -o size=256k tmpfs " + mnt.string() + " && " + MM_CLI +
                                                 " morph " + kPair + " -o " + (mnt / "out").string() +
                                                 " 2>&1; echo status=$?; ls -A " + mnt.string(),
                                             &ran);
  if (!ran) GTEST_SKIP() << "cannot mount a small tmpfs here (no mount namespace): the test needs unshare -m";
  EXPECT_NE(out.find("status=1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;
  EXPECT_NE(out.find(mnt.string()), std::string::npos) << out;  // the message names the file
  EXPECT_EQ(out.substr(out.find("status=1\n") + 9), "") << "left behind: " << out;
}

TEST_F(MorphCli, ReadOnlyOutputFolderGivesAClearError) {
  const fs::path ro = dir / "ro";
  fs::create_directories(ro);
  bool ran = false;
  const std::string out = in_mount_namespace("mount -t tmpfs -o ro tmpfs " + ro.string() + " && " + MM_CLI +
                                                 " morph " + kPair + " -o " + (ro / "out").string() +
                                                 " 2>&1; echo status=$?",
                                             &ran);
  if (!ran) GTEST_SKIP() << "cannot mount a read-only tmpfs here (no mount namespace): the test needs unshare -m";
  EXPECT_NE(out.find("status=1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("Read-only file system"), std::string::npos) << out;
  EXPECT_EQ(out.find("metamorph: sphere"), std::string::npos) << "refused only after the work: " << out;
  EXPECT_NE(out.find(ro.string()), std::string::npos) << out;
  EXPECT_TRUE(fs::is_empty(ro));  // outside the namespace: the folder under the mount is untouched
}
