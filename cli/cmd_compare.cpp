// metamorph compare SOURCE TARGET [--features F] [--threads N]: serial vs parallel, per stage.
#include <cstdio>
#include <iostream>
#include <thread>

#include "cli/commands.hpp"
#include "engine/morph/compare.hpp"

namespace mm::cli {
namespace {

struct CompareArgs {
  std::string source, target, features;
  int threads = 0;
};

Register reg(60, [](CLI::App& app, int* status) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand("compare", "run the morph on the serial and the parallel path and "
                                                "print the largest difference per stage");
  sub->add_option("source", a->source, "source mesh")->required();
  sub->add_option("target", a->target, "target mesh")->required();
  sub->add_option("--features", a->features, "feature pairs (JSON)");
  sub->add_option("--threads", a->threads, "threads of the parallel run (0: all cores)");
  sub->callback([a, status] {
    MorphOptions opt;
    opt.features = a->features;
    const int n = a->threads > 0 ? a->threads : static_cast<int>(std::thread::hardware_concurrency());
    const CompareResult r = compare_paths(a->source, a->target, opt, n);
    std::printf("%-22s %-22s %-22s\n", "run", "source sphere", "target sphere");
    for (const RunSummary& s : r.runs) {
      auto side = [&](const std::string& path, int64_t moves) {
        return path + ", " + std::to_string(moves) + " moves";
      };
      std::printf("%-22s %-22s %-22s\n", s.name.c_str(), side(s.source_path, s.source_flatten_moves).c_str(),
                  side(s.target_path, s.target_flatten_moves).c_str());
    }
    std::printf("curvature flattening: the serial reference run used the serial kernel (one vertex at a time "
                "from a max-|K| heap), the parallel runs the batched kernel (independent sets): their move "
                "orders differ, so the serial row may differ below; the parallel rows must not.\n\n");
    std::printf("%-22s %-28s %14s %8s %9s\n", "stage", "between", "max diff", "bitwise", "topology");
    for (const StageDiff& d : r.diffs)
      std::printf("%-22s %-28s %14.3g %8s %9s\n", d.stage.c_str(), d.between.c_str(), d.max_diff,
                  d.bitwise ? "yes" : "no", d.same_topology ? "same" : "differs");
    std::printf("thread-count invariant: %s; all embeddings valid: %s\n", r.thread_invariant ? "yes" : "NO",
                r.all_valid ? "yes" : "NO");
    *status = r.thread_invariant && r.all_valid ? 0 : 1;
  });
});

}  // namespace
}  // namespace mm::cli
