// Error kinds (engine/core/error.hpp): each maps to its own exit status, and an internal error (a broken
// invariant) is not an mm::Error, so no handler of expected failures can swallow it.
#include <gtest/gtest.h>

#include <new>
#include <stdexcept>

#include "engine/core/error.hpp"

using namespace mm;

TEST(Errors, EachKindHasItsExitStatus) {
  EXPECT_EQ(error_kind(ReadError("f: truncated")).status, 1);
  EXPECT_EQ(error_kind(Error("stage failed")).status, 1);
  EXPECT_EQ(error_kind(std::bad_alloc()).status, 1);
  EXPECT_EQ(error_kind(InputError("f: open mesh")).status, 2);
  EXPECT_EQ(error_kind(OptionError("--frames must be >= 0")).status, 64);
  EXPECT_EQ(error_kind(InternalError("invariant")).status, 70);
  EXPECT_EQ(error_kind(std::out_of_range("vector::at")).status, 70);  // an unexpected library exception
  EXPECT_STREQ(error_kind(InputError("x")).label, "invalid input");
  EXPECT_STREQ(error_kind(OptionError("x")).label, "invalid option");
}

TEST(Errors, InternalErrorEscapesHandlersOfExpectedFailures) {
  bool swallowed = false, escaped = false;
  try {
    try {
      throw InternalError("warp: a non-positive face after a vertex-by-vertex step");
    } catch (const Error&) {
      swallowed = true;
    }
  } catch (const InternalError&) {
    escaped = true;
  }
  EXPECT_FALSE(swallowed);
  EXPECT_TRUE(escaped);
  // An option error is not invalid input (it exits 64, not 2).
  bool as_input = false;
  try {
    throw OptionError("unknown topology 'x'");
  } catch (const InputError&) {
    as_input = true;
  } catch (const Error&) {
  }
  EXPECT_FALSE(as_input);
}
