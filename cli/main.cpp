// metamorph: morph between two closed genus-0 triangle meshes (Mocanu & Zaharia, "A Complete Framework
// for 3D Mesh Morphing"). This file only dispatches to the subcommands and maps errors to exit codes
// (mm::error_kind): 0 success, 1 unreadable input or a failed stage, 2 invalid input, 64 invalid option or
// usage, 70 internal error.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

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

namespace {

// Fresh memory is slow here (first touch about 0.3 GiB/s: page faults), and the morph's buffers are
// large. glibc backs its big allocations with transparent huge pages when the tunable
// glibc.malloc.hugetlb=1 is set, which it reads at process start only: so the process sets it and
// restarts itself once (metamesh 1.8 -> 1.2 s and frame writing 2.2 -> 1.7 s on cow -> horse). Results
// do not depend on it. METAMORPH_NO_HUGEPAGES=1 turns it off; if the restart fails, the run goes on.
void restart_with_huge_pages(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (std::getenv("METAMORPH_NO_HUGEPAGES") || (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")))
    return;
  const bool had = tunables != nullptr;
  const std::string old = had ? tunables : "";
  const std::string value = old.empty() ? "glibc.malloc.hugetlb=1" : old + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  if (had)  // exec failed: carry on as we are
    setenv("GLIBC_TUNABLES", old.c_str(), 1);
  else
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace

}  // namespace mm::cli

int main(int argc, char** argv) {
  using namespace mm::cli;
  restart_with_huge_pages(argv);
  CLI::App app{"metamorph: 3D mesh morphing between closed genus-0 triangle meshes"};
  app.require_subcommand(0, 1);
  int status = 0;
  auto& list = commands();
  std::sort(list.begin(), list.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  for (const Command& c : list) c.setup(app, &status);
  try {
    if (argc == 1) return run_default();
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {  // --help is one too (exit code 0)
    return app.exit(e) == 0 ? 0 : mm::kExitUsage;
  } catch (const std::exception& e) {
    const mm::ErrorKind kind = mm::error_kind(e);
    std::cerr << "metamorph: " << kind.label << (kind.status == mm::kExitInternal ? " (a bug, please report it)" : "") << ": "
              << e.what() << "\n";
    return kind.status;
  }
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  return status;
}
