// metamorph: morph between two closed genus-0 triangle meshes (Mocanu & Zaharia, "A Complete Framework
// for 3D Mesh Morphing"). This file only dispatches to the subcommands and maps errors to exit codes:
// 0 success, 1 unreadable input or failure, 2 invalid input.
#include <tbb/global_control.h>

#include <algorithm>
#include <iostream>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"

namespace mm::cli {

std::vector<Command>& commands() {
  static std::vector<Command> list;
  return list;
}

void add_exec_options(CLI::App& sub, Exec& exec) {
  sub.add_option("--threads", exec.threads, "worker threads for the parallel kernels (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  sub.add_flag("--serial", exec.serial, "run the serial reference kernels");
}

ThreadScope::ThreadScope(const Exec& exec) {
  if (!exec.serial && exec.threads > 0)
    control = new tbb::global_control(tbb::global_control::max_allowed_parallelism, exec.threads);
}
ThreadScope::~ThreadScope() { delete static_cast<tbb::global_control*>(control); }

}  // namespace mm::cli

int main(int argc, char** argv) {
  using namespace mm::cli;
  CLI::App app{"metamorph: 3D mesh morphing between closed genus-0 triangle meshes"};
  app.require_subcommand(0, 1);
  int status = 0;
  auto& list = commands();
  std::sort(list.begin(), list.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  for (const Command& c : list) c.setup(app, &status);
  try {
    if (argc == 1) return run_default();
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mm::InputError& e) {
    std::cerr << "metamorph: invalid input: " << e.what() << "\n";
    return 2;
  } catch (const mm::Error& e) {
    std::cerr << "metamorph: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "metamorph: internal error: " << e.what() << "\n";
    return 1;
  }
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  return status;
}
