// The steps that the serial and the parallel paths of kernels/defects.hpp share: the set-up of each
// measure, and the work on one range of it, so the two paths differ only in how the ranges are run.
#pragma once
#include <cstdint>
#include <vector>

#include "kernels/defects.hpp"

namespace mm::defects {

// Folded edges: unit face normals (zero for a zero cross product) and the 3|F| halfedges grouped by
// their lower vertex (counting sort; within a vertex in face order).
struct FoldSetup {
  std::vector<Vec3> normal;
  std::vector<size_t> offset;  // halfedges under vertex v: [offset[v], offset[v + 1])
  std::vector<int32_t> upper;  // the other vertex of each halfedge
  std::vector<int32_t> face;   // its face
};
FoldSetup fold_setup(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec);

// Folded edges among those whose lower vertex is in [lo, hi).
int64_t folded_in(const FoldSetup& s, double dot_threshold, size_t lo, size_t hi);

// Self-intersections: the collinear faces (ascending) and the tree over the others.
struct IntersectSetup {
  std::vector<int32_t> collinear;
  FaceBoxTree tree;
};
IntersectSetup intersect_setup(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec);

// Appends the pairs (f, f) of the collinear faces to `pairs` and sorts it (std::sort when serial, else
// mm::parallel_sort: the pairs are distinct, so the order is the same).
void finish_pairs(const std::vector<int32_t>& collinear, std::vector<FacePair>& pairs, bool serial);

}  // namespace mm::defects
