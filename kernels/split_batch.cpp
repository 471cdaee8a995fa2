// Batches of commuting vertex splits (see split_batch.hpp).
#include "kernels/split_batch.hpp"

#include <algorithm>
#include <cassert>

#include "engine/core/parallel.hpp"

namespace mm {
namespace {

// The footprint of step q: k, r, the record ring y, then k's ring in m as it is now (none while k is
// not in the mesh); its size first, then written from `out`.
int32_t footprint_size(const SplitMesh& m, const CollapseRecord& rec, size_t q) {
  const size_t i = replay_record_index(rec, q);
  const int32_t k = rec.kept[i];
  int32_t n = 2 + rec.ring_offset[i + 1] - rec.ring_offset[i] - 1;
  if (m.out[k] >= 0) {
    const int32_t h0 = m.out[k];
    int32_t h = h0;
    do {
      ++n;
      h = m.ccw(h);
    } while (h != h0);
  }
  return n;
}

void write_footprint(const SplitMesh& m, const CollapseRecord& rec, size_t q, int32_t* out) {
  const size_t i = replay_record_index(rec, q);
  const int32_t k = rec.kept[i];
  *out++ = k;
  *out++ = rec.removed[i];
  out = std::copy(&rec.ring[rec.ring_offset[i] + 1], &rec.ring[rec.ring_offset[i + 1]], out);
  if (m.out[k] >= 0) {
    const int32_t h0 = m.out[k];
    int32_t h = h0;
    do {
      *out++ = m.to(h);
      h = m.ccw(h);
    } while (h != h0);
  }
}

// The parallel path: the footprints of the next steps not done gathered side by side, in windows that
// double (the scan may stop early), then claimed in order under the serial path's rule.
void batch_side_by_side(const SplitMesh& m, const CollapseRecord& rec, const std::vector<uint8_t>& done,
                        size_t first, size_t end, size_t budget, SplitBatchMarks& marks, SplitBatch& batch,
                        const Exec& exec) {
  std::vector<int32_t> &steps = batch.scan_steps, &offset = batch.scan_offset, &foot = batch.scan_foot;
  std::vector<uint32_t>& stamp = marks.stamp;
  size_t passed = 0, q = first, window = 128;
  auto open = [&] { return batch.steps.size() < budget && passed <= batch.steps.size() / 2 + 64; };
  while (q < end && open()) {
    steps.clear();
    for (; q < end && steps.size() < window; ++q)
      if (!done[q]) steps.push_back(static_cast<int32_t>(q));
    window *= 2;
    offset.resize(steps.size() + 1);
    offset[0] = 0;
    mm::for_range(exec, size_t{0}, steps.size(), 64, [&](size_t lo, size_t hi) {
      for (size_t x = lo; x < hi; ++x) offset[x + 1] = footprint_size(m, rec, steps[x]);
    });
    for (size_t x = 0; x < steps.size(); ++x) offset[x + 1] += offset[x];
    foot.resize(static_cast<size_t>(offset[steps.size()]));
    mm::for_range(exec, size_t{0}, steps.size(), 64, [&](size_t lo, size_t hi) {
      for (size_t x = lo; x < hi; ++x) write_footprint(m, rec, steps[x], &foot[offset[x]]);
    });
    for (size_t x = 0; x < steps.size() && open(); ++x) {
      const int32_t *f = &foot[offset[x]], n = offset[x + 1] - offset[x];
      bool free = m.out[f[0]] >= 0;
      for (int32_t e = 0; e < n && free; ++e) free = stamp[f[e]] != marks.tick;
      for (int32_t e = 0; e < n; ++e) stamp[f[e]] = marks.tick;
      if (free) {
        batch.steps.push_back(steps[x]);
        batch.foot.insert(batch.foot.end(), f, f + n);
        batch.offset.push_back(static_cast<int32_t>(batch.foot.size()));
      } else {
        ++passed;
      }
    }
  }
}

}  // namespace

void next_split_batch(const SplitMesh& m, const CollapseRecord& rec, const std::vector<uint8_t>& done,
                      size_t first, size_t end, size_t budget, SplitBatchMarks& marks, SplitBatch& batch,
                      const Exec& exec) {
  assert(first < end && !done[first] && marks.stamp.size() >= m.out.size());
  batch.steps.clear();
  batch.offset.assign(1, 0);
  batch.foot.clear();
  if (++marks.tick == 0) std::fill(marks.stamp.begin(), marks.stamp.end(), 0u), marks.tick = 1;
  if (!exec.serial) return batch_side_by_side(m, rec, done, first, end, budget, marks, batch, exec);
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
