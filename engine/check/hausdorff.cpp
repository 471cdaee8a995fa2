// Sampled Hausdorff distance (see hausdorff.hpp): serial reference loop and TBB loop over the same
// per-point computation, then a serial reduction in point order. Each closest-point query starts from
// an upper bound (a point known to be on B: the sample's face corners when A's vertices lie on B, else
// B's nearest vertex by a nanoflann KD-tree); the bound prunes the search, never changes the result.
#include "engine/check/hausdorff.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/check/closest_point.hpp"
#include "engine/check/vertex_kdtree.hpp"
#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace mm {
namespace {

uint64_t mix(uint64_t x) {  // splitmix64 finalizer
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double unit(uint64_t x) { return static_cast<double>(mix(x) >> 11) * 0x1p-53; }  // [0, 1)

void check_indices(const TriMesh& M, const char* which) {
  const int32_t n = M.num_vertices();
  for (size_t f = 0; f < M.F.size(); ++f)
    for (int32_t v : M.F[f])
      if (v < 0 || v >= n)
        throw Error(std::string("hausdorff: mesh ") + which + " face " + std::to_string(f) +
                    " has vertex index " + std::to_string(v) + " out of range");
}

// Point i of A: area samples first (i < samples), then the vertices.
struct PointsOn {
  const TriMesh& A;
  std::vector<double> cdf;  // prefix sums of face areas
  int64_t samples;
  uint64_t seed;

  // Point i; *face receives its face (-1 for a vertex).
  Vec3 operator()(int64_t i, int32_t* face = nullptr) const {
    if (face) *face = -1;
    if (i >= samples) return A.V[i - samples];
    const uint64_t key = seed * 0x9e3779b97f4a7c15ULL + 3 * static_cast<uint64_t>(i);
    const double target = unit(key) * cdf.back();
    const size_t f = std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), target) - cdf.begin(),
                                      cdf.size() - 1);
    const double r = std::sqrt(unit(key + 1)), s = unit(key + 2);
    const Tri& t = A.F[f];
    if (face) *face = static_cast<int32_t>(f);
    return (1 - r) * A.V[t[0]] + (r * (1 - s)) * A.V[t[1]] + (r * s) * A.V[t[2]];
  }
};

OneSidedDistance one_sided(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt, const Exec& exec) {
  check_indices(A, "A");
  check_indices(B, "B");
  if (B.F.empty()) throw Error("hausdorff: mesh B has no faces");
  PointsOn pts{A, {}, 0, opt.seed};
  pts.cdf.reserve(A.F.size());
  double total = 0.0;
  for (const Tri& t : A.F) {
    total += 0.5 * (A.V[t[1]] - A.V[t[0]]).cross(A.V[t[2]] - A.V[t[0]]).norm();
    pts.cdf.push_back(total);
  }
  pts.samples = total > 0 ? opt.samples : 0;

  const int64_t count = pts.samples + (opt.a_on_b ? 0 : A.num_vertices());
  const ClosestPointBvh bvh(B.V, B.F, count < static_cast<int64_t>(B.F.size()));  // fewer queries: fast build
  // Each query starts from an upper bound, the distance to a point on B: with opt.a_on_b the nearest
  // corner of the sample's face, else B's nearest vertex (KD-tree). Without one, a query into a mesh of
  // long overlapping slivers (a metamesh at t = 0) visits thousands of boxes.
  std::unique_ptr<VertexKdTree> tree;
  if (!opt.a_on_b && !B.V.empty()) tree = std::make_unique<VertexKdTree>(B.V);
  std::vector<double> dist(count);
  auto run = [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      int32_t f;
      const Vec3 p = pts(i, &f);
      double bound = std::numeric_limits<double>::infinity();
      if (opt.a_on_b && f >= 0)
        for (int32_t v : A.F[f]) bound = std::min(bound, (p - A.V[v]).norm());
      if (tree) {
        double d2 = 0.0;
        tree->nearest(p, &d2);
        bound = std::sqrt(d2);
      }
      dist[i] = std::sqrt(bvh.closest(p, bound).distance2);
    }
  };
  mm::for_range(exec, int64_t{0}, count, 256, run);

  OneSidedDistance out;
  out.points = count;
  double sum = 0.0;
  int64_t worst = -1;
  for (int64_t i = 0; i < count; ++i) {
    sum += dist[i];
    if (worst < 0 || dist[i] > dist[worst]) worst = i;
  }
  if (count > 0) {
    out.max = dist[worst];
    out.mean = sum / static_cast<double>(count);
    out.worst = pts(worst);
  }
  return out;
}

}  // namespace

OneSidedDistance hausdorff_one_sided(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt,
                                     const Exec& exec) {
  // The BVH and KD-tree builds under the policy too; a stage that applied it already is not re-arenaed
  // (a private arena would keep the threads of the caller's other tasks out of this loop).
  return with_threads(exec, [&] { return one_sided(A, B, opt, exec); });
}

HausdorffDistance hausdorff(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt, const Exec& exec) {
  HausdorffDistance h;
  h.a_to_b = hausdorff_one_sided(A, B, opt, exec);
  HausdorffOptions swapped = opt;
  std::swap(swapped.a_on_b, swapped.b_on_a);
  h.b_to_a = hausdorff_one_sided(B, A, swapped, exec);
  h.max = std::max(h.a_to_b.max, h.b_to_a.max);
  const int64_t n = h.a_to_b.points + h.b_to_a.points;
  if (n > 0)
    h.mean = (h.a_to_b.mean * static_cast<double>(h.a_to_b.points) +
              h.b_to_a.mean * static_cast<double>(h.b_to_a.points)) / static_cast<double>(n);
  return h;
}

double hausdorff_relative(const TriMesh& A, const TriMesh& B, const HausdorffOptions& opt, const Exec& exec) {
  const double diag = bbox_diagonal(A.V);
  if (!(diag > 0)) throw Error("hausdorff_relative: mesh A has a zero bounding-box diagonal");
  return hausdorff(A, B, opt, exec).max / diag;
}

}  // namespace mm
