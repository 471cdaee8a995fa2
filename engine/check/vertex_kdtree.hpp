// Nearest vertex of a point set: a nanoflann KD-tree over positions held elsewhere (they must outlive
// it). Queries are const and thread-safe. Used to snap feature coordinates to vertices and to bound
// closest-point searches (a vertex of a mesh is a point on it).
#pragma once
#include <cstdint>
#include <nanoflann.hpp>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

class VertexKdTree {
 public:
  explicit VertexKdTree(const std::vector<Vec3>& P)
      : cloud_{P}, tree_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  VertexKdTree(const VertexKdTree&) = delete;  // the tree refers to cloud_
  VertexKdTree& operator=(const VertexKdTree&) = delete;

  // Index of the vertex nearest to q (P non-empty) and its squared distance.
  uint32_t nearest(const Vec3& q, double* d2 = nullptr) const {
    uint32_t idx = 0;
    double dist2 = 0.0;
    tree_.knnSearch(q.data(), 1, &idx, &dist2);
    if (d2) *d2 = dist2;
    return idx;
  }

 private:
  struct Cloud {
    const std::vector<Vec3>& P;
    size_t kdtree_get_point_count() const { return P.size(); }
    double kdtree_get_pt(size_t i, size_t k) const { return P[i][k]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  Cloud cloud_;
  nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, uint32_t> tree_;
};

}  // namespace mm
