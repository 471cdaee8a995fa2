// Execution policy: the serial reference path or the TBB parallel path, with its thread count. Every stage
// and kernel that can run in parallel takes it as an explicit argument (no option struct carries a copy),
// and both paths of a kernel live behind one function and must give the same result (tests prove it).
// The library applies the thread count itself (mm::with_threads, engine/core/parallel.hpp: a
// tbb::task_arena), so a caller needs no tbb::global_control.
#pragma once

namespace mm {

struct Exec {
  bool serial = false;  // true: the plain serial reference implementation, on one thread
  int threads = 0;      // parallel path: worker threads (0 = those of the calling arena: all cores by default)
};

}  // namespace mm
