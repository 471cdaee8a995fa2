// The hot loops of the surface-defect measures (engine/check/surface_defects.hpp): folded edges and
// self-intersecting face pairs, each a serial reference and a TBB path behind one function (exec.serial).
//
// Self-intersections: a bounding-box tree over the non-degenerate faces (FaceBoxTree), descended against
// itself for the pairs of overlapping boxes, each pair decided exactly by CGAL's face rule
// (kernels/tri_tri.hpp). Invariant: the pairs found are a function of the mesh alone (the boxes only
// prune: they are the double bounds rounded outward to float and compared closed, so no pair that meets
// is ever culled), and they are sorted, so both paths and every thread count give the same result.
// Folded edges: every per-edge value is computed by the same arithmetic on both paths, and the count is
// an integer sum.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/mesh.hpp"

namespace mm {
using FacePair = std::pair<int32_t, int32_t>;

// A float box, closed.
struct Box3f {
  float lo[3], hi[3];
  bool overlaps(const Box3f& b) const {  // branch-free: most tests of the descent fail at random
    return (lo[0] <= b.hi[0]) & (b.lo[0] <= hi[0]) & (lo[1] <= b.hi[1]) & (b.lo[1] <= hi[1]) & (lo[2] <= b.hi[2]) &
           (b.lo[2] <= hi[2]);
  }
};

// Boxes of a set of faces and a balanced binary tree over them in heap layout: node k has children 2k+1
// and 2k+2, covers a range of the faces' order, and is split at its middle, the faces ordered by their
// box centres along the widest axis (a median split; a leaf holds at most kLeaf faces). Built serially
// or in parallel (exec.serial), with the same result.
class FaceBoxTree {
 public:
  static constexpr size_t kLeaf = 8;

  // `faces`: indices into F (its corners index V; unchecked).
  FaceBoxTree(const std::vector<Vec3>& V, const std::vector<Tri>& F, const std::vector<int32_t>& faces,
              const Exec& exec);

  size_t size() const { return order_.size(); }

  // visit(f, g) once for every unordered pair of distinct faces whose boxes overlap, by a descent of the
  // tree against itself (self: both children and the pair of them; cross: the larger side split until
  // two leaves meet). Serial: in one thread, in a fixed order. Parallel: subtrees of kTask faces and more
  // as TBB tasks, so visit is called concurrently and in no fixed order.
  template <class Visit>
  void for_each_overlap(bool serial, const Visit& visit) const {
    if (!order_.empty()) Walk<Visit>{*this, serial, visit}.self(0, 0, order_.size());
  }

 private:
  static constexpr size_t kTask = 4096;

  template <class Visit>
  struct Walk {
    const FaceBoxTree& t;
    bool serial;
    const Visit& visit;

    template <class A, class B>
    void both(bool one, const A& a, const B& b) const {
      if (one) {
        a();
        b();
      } else {
        mm::parallel_invoke(Exec{false, 0}, a, b);  // in the dispatcher's arena
      }
    }
    void self(size_t n, size_t lo, size_t hi) const {
      if (hi - lo <= kLeaf) {
        for (size_t a = lo; a < hi; ++a)
          for (size_t b = a + 1; b < hi; ++b)
            if (t.box_[a].overlaps(t.box_[b])) visit(t.order_[a], t.order_[b]);
        return;
      }
      const size_t mid = lo + (hi - lo) / 2;
      const bool one = serial || hi - lo < kTask;
      both(
          one, [&] { self(2 * n + 1, lo, mid); },
          [&] { both(one, [&] { self(2 * n + 2, mid, hi); }, [&] { cross(2 * n + 1, lo, mid, 2 * n + 2, mid, hi); }); });
    }
    void cross(size_t a, size_t alo, size_t ahi, size_t b, size_t blo, size_t bhi) const {
      if (!t.node_[a].overlaps(t.node_[b])) return;
      const bool aleaf = ahi - alo <= kLeaf, bleaf = bhi - blo <= kLeaf;
      if (aleaf && bleaf) {  // only the faces of each leaf that overlap the other leaf's box
        const uint32_t ma = t.leaf_mask(alo, ahi, t.node_[b]), mb = t.leaf_mask(blo, bhi, t.node_[a]);
        for (uint32_t x = ma; x; x &= x - 1) {
          const size_t i = alo + __builtin_ctz(x);
          for (uint32_t y = mb; y; y &= y - 1) {
            const size_t j = blo + __builtin_ctz(y);
            if (t.box_[i].overlaps(t.box_[j])) visit(t.order_[i], t.order_[j]);
          }
        }
        return;
      }
      const bool one = serial || (ahi - alo) + (bhi - blo) < kTask;
      if (bleaf || (!aleaf && ahi - alo >= bhi - blo)) {
        const size_t mid = alo + (ahi - alo) / 2;
        both(one, [&] { cross(2 * a + 1, alo, mid, b, blo, bhi); }, [&] { cross(2 * a + 2, mid, ahi, b, blo, bhi); });
      } else {
        const size_t mid = blo + (bhi - blo) / 2;
        both(one, [&] { cross(a, alo, ahi, 2 * b + 1, blo, mid); }, [&] { cross(a, alo, ahi, 2 * b + 2, mid, bhi); });
      }
    }
  };

  // Bit k set when the box of face lo + k overlaps q (hi - lo <= kLeaf).
  uint32_t leaf_mask(size_t lo, size_t hi, const Box3f& q) const {
    uint32_t m = 0;
    for (size_t a = lo; a < hi; ++a) m |= uint32_t(box_[a].overlaps(q)) << (a - lo);
    return m;
  }

  struct Item {
    float c[3];  // box centre
    int32_t at;  // face index
  };
  Box3f build(const std::vector<Vec3>& V, const std::vector<Tri>& F, std::vector<Item>& items, const Box3f& centres,
              size_t node, size_t lo, size_t hi, bool serial);

  std::vector<int32_t> order_;  // the faces, in the tree's order
  std::vector<Box3f> box_;      // box_[a]: the box of order_[a]
  std::vector<Box3f> node_;     // node boxes, heap layout
};

// Interior edges (used by exactly two faces) whose faces' unit normals have a dot product below
// dot_threshold. Faces with an exactly zero cross product have no normal: their edges are not counted.
// F's corners must index V.
int64_t folded_edges(const std::vector<Vec3>& V, const std::vector<Tri>& F, double dot_threshold, const Exec& exec);

// Self-intersecting face pairs by CGAL's rule (kernels/tri_tri.hpp faces_intersect), plus one pair (f, f)
// for every collinear face f, which is not tested against the others (as CGAL 5.5 does). `pairs`, when
// given, receives them sorted. F's corners must index V, and V must be finite.
int64_t self_intersections(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                           std::vector<FacePair>* pairs);

// The serial references (what the functions above run when exec.serial).
int64_t folded_edges_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F, double dot_threshold);
int64_t self_intersections_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                                  std::vector<FacePair>* pairs);

}  // namespace mm
