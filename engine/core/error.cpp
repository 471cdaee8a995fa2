// Exit status and label of each error kind (engine/core/error.hpp).
#include "engine/core/error.hpp"

#include <new>

namespace mm {

ErrorKind error_kind(const std::exception& e) {
  if (dynamic_cast<const ReadError*>(&e)) return {kExitFailure, "unreadable input"};
  if (dynamic_cast<const InputError*>(&e)) return {kExitInvalidInput, "invalid input"};
  if (dynamic_cast<const OptionError*>(&e)) return {kExitUsage, "invalid option"};
  if (dynamic_cast<const Error*>(&e)) return {kExitFailure, "error"};
  if (dynamic_cast<const std::bad_alloc*>(&e)) return {kExitFailure, "out of memory"};
  return {kExitInternal, "internal error"};
}

}  // namespace mm
