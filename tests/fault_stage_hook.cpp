// The stage hook of metamorph_fault, a build of the metamorph commands for the tests only (CMakeLists.txt;
// never installed, and the metamorph binary has no such hook: it links cli/stage_hook.cpp). With
// METAMORPH_FAULT_STAGE=STAGE in the environment, every morph (of `morph`, or of each pair of `batch`)
// throws mm::InternalError when it reaches STAGE ("read", "sphere", "warp", ...), as a broken invariant
// there would. No input reaches exit status 70, so this is how tests/test_morph_cli.cpp produces it.
#include <cstdlib>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"

namespace mm::cli {

void stage_hook(const std::string& stage) {
  const char* fault = std::getenv("METAMORPH_FAULT_STAGE");
  if (fault && stage == fault) throw InternalError("fault injected by metamorph_fault at the start of stage " + stage);
}

}  // namespace mm::cli
