// Errors are exceptions with a precise message: which file, what is wrong, and where.
// The CLI maps them to exit codes: ReadError -> 1 (unreadable), InputError -> 2 (invalid input).
#pragma once
#include <stdexcept>
#include <string>

namespace mm {

// Anything that went wrong; the base of the others.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The file could not be read or parsed (missing, corrupt, truncated, unknown format).
struct ReadError : Error {
  using Error::Error;
};

// The file was read but is not a valid morph input (open, non-manifold, genus != 0, bad features...).
struct InputError : Error {
  using Error::Error;
};

}  // namespace mm
