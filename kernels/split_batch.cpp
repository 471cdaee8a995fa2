// Batches of commuting vertex splits (see split_batch.hpp).
#include "kernels/split_batch.hpp"

#include <algorithm>
#include <cassert>

namespace mm {

void next_split_batch(const SplitMesh& m, const CollapseRecord& rec, const std::vector<uint8_t>& done,
                      size_t first, size_t end, size_t budget, SplitBatchMarks& marks, SplitBatch& batch) {
  assert(first < end && !done[first] && marks.stamp.size() >= m.out.size());
  batch.steps.clear();
  batch.offset.assign(1, 0);
  batch.foot.clear();
  if (++marks.tick == 0) std::fill(marks.stamp.begin(), marks.stamp.end(), 0u), marks.tick = 1;
  std::vector<uint32_t>& stamp = marks.stamp;
  size_t passed = 0;
  for (size_t q = first; q < end && batch.steps.size() < budget && passed <= batch.steps.size() / 2 + 64; ++q) {
    if (done[q]) continue;
    const size_t i = replay_record_index(rec, q);
    const int32_t r = rec.removed[i], k = rec.kept[i];
    const int32_t* y = &rec.ring[rec.ring_offset[i] + 1];
    const int32_t j = rec.ring_offset[i + 1] - rec.ring_offset[i] - 1;
    const size_t at = batch.foot.size();
    batch.foot.insert(batch.foot.end(), {k, r});
    batch.foot.insert(batch.foot.end(), y, y + j);
    if (m.out[k] >= 0) {  // k's ring as it is now; an earlier step that changes it wrote into it
      const int32_t h0 = m.out[k];
      int32_t h = h0;
      do {
        batch.foot.push_back(m.to(h));
        h = m.ccw(h);
      } while (h != h0);
    }
    bool free = m.out[k] >= 0;
    for (size_t x = at; x < batch.foot.size() && free; ++x) free = stamp[batch.foot[x]] != marks.tick;
    for (size_t x = at; x < batch.foot.size(); ++x) stamp[batch.foot[x]] = marks.tick;
    if (free) {
      batch.steps.push_back(static_cast<int32_t>(q));
      batch.offset.push_back(static_cast<int32_t>(batch.foot.size()));
    } else {
      batch.foot.resize(at);
      ++passed;
    }
  }
}

}  // namespace mm
