// libFuzzer entry point of one fuzz target (tests/fuzz/targets.hpp), chosen at compile time:
// -DMM_FUZZ_TARGET=obj|off|ply|stl|features|manifest|validate (CMakeLists.txt, option MM_FUZZ).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mm::fuzz::MM_FUZZ_TARGET(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
