// Paper 3.3.3 on several cores: batches of vertex splits that commute, after the dependencies of Hoppe's
// selective refinement (Hoppe 1997, "View-dependent refinement of progressive meshes", section 4: a
// split needs the vertices and faces that earlier splits made around it).
//
// A split of k (record index i, replay order: the newest collapse first) reads and writes only its
// footprint: k, the re-inserted r, k's ring, and its record ring y (which lies in k's ring, or is made
// by an earlier split). Placing r reads the positions of k and y; inserting r rewrites the faces around
// k; the two relaxation moves that follow read the rings of r and k, which lie in the footprint. Two
// splits whose footprints are disjoint commute, and a split may be moved ahead of earlier ones when
// its footprint is disjoint from all of theirs: a batch applied side by side then gives bitwise the
// one-by-one replay's result. (A weaker rule, each split's k and r outside the other's footprint, gave
// different positions on the tests: the disjoint footprints are what is proven and tested.)
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/simplify/simplify.hpp"
#include "kernels/split_mesh.hpp"

namespace mm {

// Marks of the vertices that a scan has claimed (one stamp per scan, no clearing).
struct SplitBatchMarks {
  std::vector<uint32_t> stamp;  // per vertex slot
  uint32_t tick = 0;
};

// A batch: replay steps in order, with their footprints (CSR: foot[offset[x] .. offset[x+1])).
struct SplitBatch {
  std::vector<int32_t> steps, offset, foot;
  std::vector<int32_t> scan_steps, scan_offset, scan_foot;  // the parallel path's scratch
};

// The record index of replay step q (0 = the newest collapse).
inline size_t replay_record_index(const CollapseRecord& rec, size_t q) { return rec.size() - 1 - q; }

// The next batch: replay steps q in [first, end) not yet done, in order, each taken when its footprint
// (with k's ring in m as it is now) is disjoint from the footprints of every step scanned before it in
// this call, taken or not. A step whose k is not in the mesh yet (an earlier step makes it) is never
// taken. The scan stops after `budget` steps are taken, or once the steps passed over outnumber
// taken / 2 + 64: each batch scans them again (on a 500k-vertex model, a limit of 2 x taken + 256
// scanned 2.0M steps for 0.69M taken). `first` must be the first step not done, which is always taken.
// The parallel path gathers the footprints of the next steps side by side (the mesh does not change
// during a scan) and then claims them in order: the same batch.
void next_split_batch(const SplitMesh& m, const CollapseRecord& rec, const std::vector<uint8_t>& done,
                      size_t first, size_t end, size_t budget, SplitBatchMarks& marks, SplitBatch& batch,
                      const Exec& exec = {});

}  // namespace mm
