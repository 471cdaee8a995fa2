// A uniform hash grid of triangle bounding boxes for a mesh that changes, used by the two-ended
// simplification (engine/metamesh/simplify_two_ended.cpp) to find the faces a new face could intersect.
// A face is listed in every cell its box overlaps, with its box as it was then. build() lists a whole
// face set, each cell's entries side by side (one cache miss per cell, not per entry); insert() adds
// one face to its cells' short chains. Entries are never removed: a query returns the entries, old ones
// included, of the cells a box overlaps whose box meets the query box, and the caller checks them
// against the mesh as it is now (a face that changed was inserted again with its new box).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

class FaceGrid {
 public:
  FaceGrid() : cells_(kMinCells) {}

  // Empties the grid and sets its cell size. Only the cells in use are reset: the table keeps the size of
  // its largest use, and a smaller build after it does not fill all of it again.
  void clear(double cell) {
    inv_ = 1.0 / cell;
    for (uint32_t i : used_) cells_[i] = Cell{};
    fixed_.clear(), chain_.clear(), used_.clear();
  }

  // Empties the grid, then lists faces 0..n-1 but those with skip[f], box_of(f, lo, hi) giving each box.
  template <class BoxOf>
  void build(double cell, int32_t n, const std::vector<uint8_t>& skip, BoxOf&& box_of) {
    clear(cell);
    Vec3 lo, hi;
    for (int32_t f = 0; f < n; ++f)  // count, then place
      if (!skip[f]) box_of(f, lo, hi), each_cell(lo, hi, [&](uint64_t key) { ++cells_[slot(key)].end; });
    uint32_t sum = 0;
    for (uint32_t i : used_) {
      Cell& c = cells_[i];
      c.begin = sum, sum += c.end, c.end = c.begin;
    }
    fixed_.resize(sum);
    for (int32_t f = 0; f < n; ++f)
      if (!skip[f]) {
        box_of(f, lo, hi);
        const Box box = Box::around(lo, hi);
        each_cell(lo, hi, [&](uint64_t key) { fixed_[cells_[slot(key)].end++] = {box, f}; });
      }
  }

  void insert(int32_t face, const Vec3& lo, const Vec3& hi) {
    const Box box = Box::around(lo, hi);
    each_cell(lo, hi, [&](uint64_t key) {
      Cell& c = cells_[slot(key)];
      chain_.push_back({{box, face}, c.chain});
      c.chain = static_cast<int32_t>(chain_.size()) - 1;
    });
  }

  // Room for n inserted entries, allocated once and kept by clear() and build(): growing the chains by
  // doubling would touch fresh memory again and again (slow on first touch).
  void reserve_inserted(size_t n) { chain_.reserve(n); }

  double cell() const { return 1.0 / inv_; }
  size_t inserted() const { return chain_.size(); }
  size_t built() const { return fixed_.size(); }

  // f(face) for every entry of every cell that [lo, hi] overlaps whose box meets [lo, hi] (a face may
  // come more than once).
  template <class F>
  void query(const Vec3& lo, const Vec3& hi, F&& f) const {
    const Box q = Box::around(lo, hi);
    each_cell(lo, hi, [&](uint64_t key) {
      const Cell* c = find(key);
      if (!c) return;
      for (uint32_t i = c->begin; i < c->end; ++i)
        if (fixed_[i].box.meets(q)) f(fixed_[i].face);
      for (int32_t i = c->chain; i >= 0; i = chain_[i].next)
        if (chain_[i].entry.box.meets(q)) f(chain_[i].entry.face);
    });
  }

 private:
  struct Box {  // in floats, rounded outwards
    float lo[3], hi[3];
    // Moved out by 2^-22 of the value (and 2^-100) before rounding: a float's half ulp is at most 2^-24
    // of it, so the rounded bound stays outside (coordinates are far inside the float range).
    static Box around(const Vec3& lo, const Vec3& hi) {
      Box b;
      for (int k = 0; k < 3; ++k) {
        b.lo[k] = static_cast<float>(lo[k] - std::abs(lo[k]) * 0x1p-22 - 0x1p-100);
        b.hi[k] = static_cast<float>(hi[k] + std::abs(hi[k]) * 0x1p-22 + 0x1p-100);
      }
      return b;
    }
    bool meets(const Box& o) const {
      return lo[0] <= o.hi[0] && o.lo[0] <= hi[0] && lo[1] <= o.hi[1] && o.lo[1] <= hi[1] && lo[2] <= o.hi[2] &&
             o.lo[2] <= hi[2];
    }
  };
  struct Entry {
    Box box;
    int32_t face;
  };
  struct Link {
    Entry entry;
    int32_t next;
  };
  struct Cell {  // open addressing, linear probing; key ~0 is empty
    uint64_t key = kEmpty;
    uint32_t begin = 0, end = 0;  // the built entries, fixed_[begin, end)
    int32_t chain = -1;           // the inserted ones, newest first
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

  size_t slot(uint64_t key) {
    if (2 * (used_.size() + 1) > cells_.size()) grow();
    size_t i = hash(key) & (cells_.size() - 1);
    while (cells_[i].key != key && cells_[i].key != kEmpty) i = (i + 1) & (cells_.size() - 1);
    if (cells_[i].key == kEmpty) cells_[i].key = key, used_.push_back(static_cast<uint32_t>(i));
    return i;
  }
  const Cell* find(uint64_t key) const {
    size_t i = hash(key) & (cells_.size() - 1);
    while (cells_[i].key != key) {
      if (cells_[i].key == kEmpty) return nullptr;
      i = (i + 1) & (cells_.size() - 1);
    }
    return &cells_[i];
  }
  void grow() {
    std::vector<Cell> cells(2 * cells_.size());
    for (uint32_t& i : used_) {
      const Cell& c = cells_[i];
      size_t j = hash(c.key) & (cells.size() - 1);
      while (cells[j].key != kEmpty) j = (j + 1) & (cells.size() - 1);
      cells[j] = c;
      i = static_cast<uint32_t>(j);
    }
    cells_.swap(cells);
  }

  static constexpr uint64_t kEmpty = ~uint64_t{0};
  static constexpr size_t kMinCells = size_t{1} << 12;
  double inv_ = 1.0;
  std::vector<Cell> cells_;
  std::vector<Entry> fixed_;
  std::vector<Link> chain_;
  std::vector<uint32_t> used_;  // the slots in use
};

}  // namespace mm
