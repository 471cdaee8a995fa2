// Execution policy handed to every kernel: the serial reference path or the TBB parallel path.
// Both paths of a kernel live behind one function and must give the same result (tests prove it).
#pragma once

namespace mm {

struct Exec {
  bool serial = false;  // true: run the plain serial reference implementation
  int threads = 0;      // parallel path: number of worker threads (0 = all cores)
};

}  // namespace mm
