// Registry of subcommands: each cli/cmd_*.cpp registers itself with a static MM_COMMAND object.
// A command only parses arguments, calls the engine and prints; errors propagate as mm::Error.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

#include "engine/core/exec.hpp"

namespace mm::cli {

struct Command {
  int order;  // position in --help
  // Adds the subcommand to app. The callback it installs stores its exit status in *status.
  std::function<void(CLI::App& app, int* status)> setup;
};

std::vector<Command>& commands();

struct Register {
  Register(int order, std::function<void(CLI::App&, int*)> setup) {
    commands().push_back({order, std::move(setup)});
  }
};

// The main job with no arguments: morph the built-in default pair (cli/cmd_morph.cpp).
int run_default();

// --threads N and --serial, shared by the commands that run parallel kernels: they fill in exec, which
// the command hands to the engine (the engine applies the thread count).
void add_exec_options(CLI::App& sub, Exec& exec);

}  // namespace mm::cli
