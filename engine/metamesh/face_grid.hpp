// A uniform hash grid of triangle bounding boxes for a mesh that changes: faces are inserted into every
// cell their box overlaps and never removed; a query returns the faces listed in the cells a box
// overlaps, old entries included, and the caller checks them against the mesh as it is now. Used by the
// two-ended simplification (engine/metamesh/simplify_two_ended.cpp) to find the faces a new face could
// intersect.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

class FaceGrid {
 public:
  explicit FaceGrid(double cell) : inv_(1.0 / cell) { resize(1 << 16); }

  void clear() {
    std::fill(keys_.begin(), keys_.end(), kEmpty);
    entries_.clear();
    used_ = 0;
  }

  void insert(int32_t face, const Vec3& lo, const Vec3& hi) {
    each_cell(lo, hi, [&](uint64_t key) {
      int32_t& head = slot(key);
      entries_.push_back({face, head});
      head = static_cast<int32_t>(entries_.size()) - 1;
    });
  }

  // f(face) for every entry of every cell that [lo, hi] overlaps (a face may come more than once).
  template <class F>
  void query(const Vec3& lo, const Vec3& hi, F&& f) const {
    each_cell(lo, hi, [&](uint64_t key) {
      for (int32_t e = find(key); e >= 0; e = entries_[e].next) f(entries_[e].face);
    });
  }

 private:
  struct Entry {
    int32_t face, next;
  };

  template <class F>
  void each_cell(const Vec3& lo, const Vec3& hi, F&& f) const {
    int64_t a[3], b[3];
    for (int k = 0; k < 3; ++k) a[k] = cell_of(lo[k]), b[k] = cell_of(hi[k]);
    for (int64_t x = a[0]; x <= b[0]; ++x)
      for (int64_t y = a[1]; y <= b[1]; ++y)
        for (int64_t z = a[2]; z <= b[2]; ++z) f(pack(x, y, z));
  }
  int64_t cell_of(double c) const { return static_cast<int64_t>(std::floor(c * inv_)); }
  static uint64_t pack(int64_t x, int64_t y, int64_t z) {  // 21 bits per axis, offset to be positive
    const uint64_t m = (uint64_t{1} << 21) - 1;
    return ((static_cast<uint64_t>(x + (1 << 20)) & m) << 42) | ((static_cast<uint64_t>(y + (1 << 20)) & m) << 21) |
           (static_cast<uint64_t>(z + (1 << 20)) & m);
  }
  static size_t hash(uint64_t key) { return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20); }

  // Open addressing, linear probing; keys_ of ~0 are empty.
  int32_t& slot(uint64_t key) {
    if (2 * (used_ + 1) > keys_.size()) resize(2 * keys_.size());
    size_t i = hash(key) & (keys_.size() - 1);
    while (keys_[i] != key && keys_[i] != kEmpty) i = (i + 1) & (keys_.size() - 1);
    if (keys_[i] == kEmpty) keys_[i] = key, heads_[i] = -1, ++used_;
    return heads_[i];
  }
  int32_t find(uint64_t key) const {
    size_t i = hash(key) & (keys_.size() - 1);
    while (keys_[i] != key) {
      if (keys_[i] == kEmpty) return -1;
      i = (i + 1) & (keys_.size() - 1);
    }
    return heads_[i];
  }
  void resize(size_t n) {
    std::vector<uint64_t> keys(n, kEmpty);
    std::vector<int32_t> heads(n, -1);
    for (size_t i = 0; i < keys_.size(); ++i)
      if (keys_[i] != kEmpty) {
        size_t j = hash(keys_[i]) & (n - 1);
        while (keys[j] != kEmpty) j = (j + 1) & (n - 1);
        keys[j] = keys_[i], heads[j] = heads_[i];
      }
    keys_.swap(keys), heads_.swap(heads);
  }

  static constexpr uint64_t kEmpty = ~uint64_t{0};
  double inv_;
  std::vector<uint64_t> keys_;
  std::vector<int32_t> heads_;
  std::vector<Entry> entries_;
  size_t used_ = 0;
};

}  // namespace mm
