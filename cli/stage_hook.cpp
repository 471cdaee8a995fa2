// The stage hook of the metamorph binary (cli/commands.hpp): nothing. Only the tests' metamorph_fault
// replaces it (tests/fault_stage_hook.cpp).
#include "cli/commands.hpp"

namespace mm::cli {

void stage_hook(const std::string&) {}

}  // namespace mm::cli
