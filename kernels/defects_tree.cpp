// The face-box tree of kernels/defects.hpp: float boxes rounded outward and a balanced tree of median
// splits in heap layout, built top-down (subtrees of 8192 faces and more as TBB tasks on the parallel
// path).
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/parallel.hpp"
#include "kernels/defects.hpp"

namespace mm {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

Box3f face_box(const std::vector<Vec3>& V, const Tri& t) {
  const Vec3 lo = V[t[0]].cwiseMin(V[t[1]]).cwiseMin(V[t[2]]), hi = V[t[0]].cwiseMax(V[t[1]]).cwiseMax(V[t[2]]);
  Box3f b;
  for (int k = 0; k < 3; ++k) {  // one float step outward from the nearest float: always conservative
    b.lo[k] = std::nextafter(static_cast<float>(lo[k]), -kInf);
    b.hi[k] = std::nextafter(static_cast<float>(hi[k]), kInf);
  }
  return b;
}

Box3f merge(const Box3f& a, const Box3f& b) {
  Box3f m;
  for (int k = 0; k < 3; ++k) {
    m.lo[k] = std::min(a.lo[k], b.lo[k]);
    m.hi[k] = std::max(a.hi[k], b.hi[k]);
  }
  return m;
}

}  // namespace

FaceBoxTree::FaceBoxTree(const std::vector<Vec3>& V, const std::vector<Tri>& F, const std::vector<int32_t>& faces,
                         const Exec& exec) {
  const size_t n = faces.size();
  std::vector<Item> items(n);
  mm::for_range(exec, size_t{0}, n, 4096, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const Box3f b = face_box(V, F[faces[i]]);
      for (int k = 0; k < 3; ++k) items[i].c[k] = 0.5f * b.lo[k] + 0.5f * b.hi[k];
      items[i].at = faces[i];
    }
  });
  size_t depth = 0;
  for (size_t s = n; s > kLeaf; s -= s / 2) ++depth;
  node_.resize((size_t{2} << depth) - 1);
  if (n == 0) return;
  Box3f centres{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}};
  for (const Item& it : items)
    for (int k = 0; k < 3; ++k) {
      centres.lo[k] = std::min(centres.lo[k], it.c[k]);
      centres.hi[k] = std::max(centres.hi[k], it.c[k]);
    }
  box_.resize(n);
  order_.resize(n);
  build(V, F, items, centres, 0, 0, n, exec.serial);
}

// Splits [lo, hi) at its middle by the box centres along the widest axis of `centres` (a box holding
// them: the root's exact bounds, narrowed at each split), ties by face index (a strict order, so the
// halves are unique and the result does not depend on the schedule).
Box3f FaceBoxTree::build(const std::vector<Vec3>& V, const std::vector<Tri>& F, std::vector<Item>& items,
                         const Box3f& centres, size_t node, size_t lo, size_t hi, bool serial) {
  Box3f b;
  if (hi - lo <= kLeaf) {  // the leaf's faces, in their final order
    for (size_t a = lo; a < hi; ++a) {
      order_[a] = items[a].at;
      box_[a] = face_box(V, F[items[a].at]);
      b = a == lo ? box_[a] : merge(b, box_[a]);
    }
  } else {
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (centres.hi[k] - centres.lo[k] > centres.hi[axis] - centres.lo[axis]) axis = k;
    const size_t mid = lo + (hi - lo) / 2;
    std::nth_element(items.begin() + lo, items.begin() + mid, items.begin() + hi, [axis](const Item& x, const Item& y) {
      return x.c[axis] < y.c[axis] || (x.c[axis] == y.c[axis] && x.at < y.at);
    });
    Box3f left = centres, right = centres;
    left.hi[axis] = right.lo[axis] = items[mid].c[axis];
    Box3f l, r;
    mm::parallel_invoke(
        Exec{serial || hi - lo < 8192, 0}, [&] { l = build(V, F, items, left, 2 * node + 1, lo, mid, serial); },
        [&] { r = build(V, F, items, right, 2 * node + 2, mid, hi, serial); });
    b = merge(l, r);
  }
  node_[node] = b;
  return b;
}

}  // namespace mm
