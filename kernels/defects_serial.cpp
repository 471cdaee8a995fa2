// Surface-defect measures (kernels/defects.hpp): the set-up and per-range steps that both paths share
// (kernels/defects_steps.hpp), and the serial references.

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/parallel.hpp"
#include "engine/core/parallel_sort.hpp"
#include "kernels/defects_steps.hpp"
#include "kernels/tri_tri.hpp"

namespace mm {

namespace defects {

FoldSetup fold_setup(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  FoldSetup s;
  s.normal.resize(F.size());
  mm::for_range(exec, size_t{0}, F.size(), 4096, [&](size_t lo, size_t hi) {
    for (size_t f = lo; f < hi; ++f) {
      const Tri& t = F[f];
      const Vec3 n = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
      const double len = n.norm();
      s.normal[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    }
  });
  s.offset.assign(V.size() + 1, 0);
  for (const Tri& t : F)
    for (int k = 0; k < 3; ++k) ++s.offset[std::min(t[k], t[(k + 1) % 3]) + 1];
  for (size_t v = 0; v < V.size(); ++v) s.offset[v + 1] += s.offset[v];
  s.upper.resize(3 * F.size());
  s.face.resize(3 * F.size());
  std::vector<size_t> fill(s.offset.begin(), s.offset.end() - 1);
  for (size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = F[f][k], b = F[f][(k + 1) % 3];
      const size_t at = fill[std::min(a, b)]++;
      s.upper[at] = std::max(a, b);
      s.face[at] = static_cast<int32_t>(f);
    }
  return s;
}

int64_t folded_in(const FoldSetup& s, double dot_threshold, size_t lo, size_t hi) {
  int64_t count = 0;
  for (size_t v = lo; v < hi; ++v) {
    const size_t b = s.offset[v], e = s.offset[v + 1];
    for (size_t i = b; i < e; ++i) {
      // The edge (v, upper[i]) once, at its first halfedge; interior when exactly two use it.
      size_t uses = 0, other = 0;
      bool first = true;
      for (size_t j = b; j < e; ++j) {
        if (s.upper[j] != s.upper[i]) continue;
        if (j < i) first = false;
        if (j != i) other = j;
        ++uses;
      }
      if (!first || uses != 2) continue;
      const Vec3 &n0 = s.normal[s.face[i]], &n1 = s.normal[s.face[other]];
      if (!n0.isZero(0.0) && !n1.isZero(0.0) && n0.dot(n1) < dot_threshold) ++count;
    }
  }
  return count;
}

IntersectSetup intersect_setup(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  std::vector<uint8_t> flat(F.size());
  mm::for_range(exec, size_t{0}, F.size(), 4096, [&](size_t lo, size_t hi) {
    for (size_t f = lo; f < hi; ++f) flat[f] = collinear(V[F[f][0]], V[F[f][1]], V[F[f][2]]);
  });
  std::vector<int32_t> collinear_faces, faces;
  faces.reserve(F.size());
  for (size_t f = 0; f < F.size(); ++f) (flat[f] ? collinear_faces : faces).push_back(static_cast<int32_t>(f));
  return {std::move(collinear_faces), FaceBoxTree(V, F, faces, exec)};
}

void finish_pairs(const std::vector<int32_t>& collinear, std::vector<FacePair>& pairs, bool serial) {
  for (int32_t f : collinear) pairs.emplace_back(f, f);
  if (serial)
    std::sort(pairs.begin(), pairs.end());
  else
    mm::parallel_sort(pairs);
}

}  // namespace defects

int64_t folded_edges_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F, double dot_threshold) {
  const defects::FoldSetup s = defects::fold_setup(V, F, Exec{true, 0});
  return defects::folded_in(s, dot_threshold, 0, V.size());
}

int64_t self_intersections_serial(const std::vector<Vec3>& V, const std::vector<Tri>& F,
                                  std::vector<FacePair>* pairs) {
  const defects::IntersectSetup s = defects::intersect_setup(V, F, Exec{true, 0});
  int64_t n = static_cast<int64_t>(s.collinear.size());
  if (pairs) pairs->clear();
  s.tree.for_each_overlap(true, [&](int32_t f, int32_t g) {
    if (!faces_intersect(V.data(), F[f], F[g])) return;
    ++n;
    if (pairs) pairs->emplace_back(std::min(f, g), std::max(f, g));
  });
  if (pairs) defects::finish_pairs(s.collinear, *pairs, true);
  return n;
}

}  // namespace mm
