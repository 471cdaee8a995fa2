// Registry of subcommands: each cli/cmd_*.cpp registers itself with a static MM_COMMAND object.
// A command only parses arguments, calls the engine and prints; errors propagate as mm::Error.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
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

// Called at the start of every stage of every morph the commands run (`morph`, and each pair of `batch`).
// The metamorph binary links cli/stage_hook.cpp, where it does nothing. metamorph_fault, a build of the
// same commands for the tests only, links tests/fault_stage_hook.cpp instead, which throws
// mm::InternalError at a chosen stage: no input reaches exit status 70 (a broken invariant is a bug), so
// that is how the tests produce it.
void stage_hook(const std::string& stage);

}  // namespace mm::cli
