// metamorph batch MANIFEST -o DIR [--jobs J] [--shard K/N] [--resume], and
// metamorph batch-merge SHARD/batch.json... -o merged.json.
#include <csignal>
#include <fstream>
#include <iostream>

#include "cli/commands.hpp"
#include "engine/batch/batch.hpp"
#include "engine/core/error.hpp"

namespace mm::cli {
namespace {

struct BatchArgs {
  std::string manifest, out, shard = "1/1";
  BatchOptions opt;
  Exec exec;
  bool quiet = false;
};

extern "C" void on_sigint(int) {
  batch_stop_flag() = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

int run(BatchArgs& a) {
  const size_t slash = a.shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    a.opt.shard_k = std::stoi(a.shard.substr(0, slash));
    a.opt.shard_n = std::stoi(a.shard.substr(slash + 1));
  } catch (const std::exception&) {
    throw OptionError("--shard '" + a.shard + "': expected K/N, e.g. 2/4");
  }
  a.opt.progress = !a.quiet;
  a.opt.run_pair = [](const BatchPair& p, const MorphOptions& mo, const Exec& exec, const std::filesystem::path& dir,
                      const ProgressFn& progress) {
    return morph_pair(p, mo, exec, dir, [&](const std::string& stage) {
      stage_hook(stage);
      progress(stage);
    });
  };
  std::signal(SIGINT, on_sigint);
  const nlohmann::json s = run_batch(a.manifest, a.out, a.opt, a.exec);
  std::signal(SIGINT, SIG_DFL);
  const nlohmann::json& t = s["totals"];
  std::cout << "batch: " << t["ok"] << " ok, " << t["failed"] << " failed, " << t["interrupted"]
            << " interrupted of " << t["pairs"] << " pairs in " << t["seconds"].get<double>() << " s ("
            << t["pairs_per_minute"].get<double>() << " pairs/min, peak " << t["peak_memory_mb"].get<double>()
            << " MB); summary in " << a.out << "/batch.json\n";
  for (const nlohmann::json& p : s["pairs"])
    if (p["status"] == "failed") std::cout << "  failed: " << p["name"].get<std::string>() << ": " << p["error"].get<std::string>() << "\n";
  return batch_exit_status(s);
}

Register reg(50, [](CLI::App& app, int* status) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* sub = app.add_subcommand("batch", "morph every pair of a manifest into DIR/NAME/");
  sub->add_option("manifest", a->manifest, "manifest JSON: {\"pairs\": [{\"name\", \"source\", \"target\", ...}]}")
      ->required();
  sub->add_option("-o,--output", a->out, "output folder")->required();
  sub->add_option("--jobs", a->opt.jobs, "pairs morphed at once (0: chosen from the input sizes)")
      ->capture_default_str();
  sub->add_option("--shard", a->shard, "take shard K of N of the manifest (K/N, 1-based)")->capture_default_str();
  sub->add_option("--max-input-vertices", a->opt.morph.max_input_vertices,
                  "reduce an input with more vertices to this many before its morph (as morph's option; 0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--resume", a->opt.resume, "skip pairs whose output is complete");
  sub->add_flag("--quiet", a->quiet, "no progress lines on stderr");
  add_exec_options(*sub, a->exec);
  sub->callback([a, status] { *status = run(*a); });
});

Register merge(51, [](CLI::App& app, int* status) {
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("batch-merge", "join the batch.json files of a batch's shards");
  sub->add_option("inputs", *inputs, "batch.json of each shard")->required();
  sub->add_option("-o,--output", *out, "merged summary")->required();
  sub->callback([inputs, out, status] {
    const nlohmann::json m = merge_batches(*inputs);
    write_file(*out, m.dump(2) + "\n");
    std::cout << "merged " << inputs->size() << " shards: " << m["totals"]["pairs"] << " pairs\n";
    *status = m["totals"]["failed"].get<int64_t>() > 0 ? 1 : 0;
  });
});

}  // namespace
}  // namespace mm::cli
