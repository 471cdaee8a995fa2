// Errors are exceptions with a precise message: which file, what is wrong, and where. Each kind has its
// exit status (error_kind below; the CLI returns it, the README's table lists it):
//   ReadError 1 (unreadable file), a stage that failed (Error) 1, InputError 2 (invalid input),
//   OptionError 64 (invalid option or usage), InternalError 70 (a broken invariant: a bug).
#pragma once
#include <exception>
#include <stdexcept>
#include <string>

namespace mm {

// An expected failure; the base of the kinds below. Thrown as itself: a stage that cannot finish on valid
// input and options (an embedding that cannot be built, a file that cannot be written).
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

// An option or argument is invalid (out of range, unknown name, malformed value, bad combination).
struct OptionError : Error {
  using Error::Error;
};

// An invariant that holds by construction failed: a bug. Not an mm::Error, so that no handler of
// expected failures (catch (const Error&)) can turn it into a warning.
struct InternalError : std::logic_error {
  using std::logic_error::logic_error;
};

// Exit statuses (64 and 70 are sysexits.h's EX_USAGE and EX_SOFTWARE).
enum ExitStatus { kExitFailure = 1, kExitInvalidInput = 2, kExitUsage = 64, kExitInternal = 70 };

struct ErrorKind {
  int status;         // exit status
  const char* label;  // "invalid input", ...
};

// The kind of any exception: the most derived of the above, std::bad_alloc as a failed stage ("out of
// memory"), anything else as an internal error.
ErrorKind error_kind(const std::exception& e);

}  // namespace mm
