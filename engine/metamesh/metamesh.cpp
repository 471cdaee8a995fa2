// Paper 3.5 pipeline; see metamesh.hpp.
#include "engine/metamesh/metamesh.hpp"

#include <algorithm>
#include <cmath>

#include "engine/check/closest_point.hpp"
#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "engine/metamesh/refine.hpp"
#include "kernels/locate.hpp"

namespace mm {
namespace {

// err[f], the source-side error of face f at t = 0, the larger of: the distance from a source vertex
// located in f to f's triangle (a cut tip), and, at 7 points of f (centroid, edge midpoints, inner
// points), the distance between the point of f's triangle there (the same barycentric weights of its
// corners) and the source surface point that eq. (6) gives for it: an upper bound of that triangle
// point's distance to the source, so the sampled Hausdorff distance follows the tolerance (measured on
// the six shared pairs: 0.9-1.1x it). The distance from eq. (6)'s point to the whole triangle, used
// before, let a point slide along the surface for free and missed long faces cutting through a leg
// (cow -> horse: 1.65% Hausdorff at a tolerance of 0.3%).
void face_errors(const Metamesh& M, const std::vector<int32_t>& src_face, const std::vector<Vec3>& V,
                 const std::vector<int32_t>& loc, const SphereLocator& source_locator, const TriMesh& source3d,
                 const std::vector<int32_t>& todo, const Exec& exec, std::vector<Vec3>& probes,
                 std::vector<double>& probe_err, std::vector<double>& err) {
  constexpr int kProbes = 7;
  // Barycentric weights of the probes: the same for the sphere point and the triangle point.
  static constexpr double kWeights[kProbes][3] = {{1 / 3., 1 / 3., 1 / 3.}, {.5, .5, 0}, {0, .5, .5}, {.5, 0, .5},
                                                  {4 / 6., 1 / 6., 1 / 6.}, {1 / 6., 4 / 6., 1 / 6.},
                                                  {1 / 6., 1 / 6., 4 / 6.}};
  constexpr size_t kBlock = 1 << 17;  // faces probed at once: bounds the probe buffers (memory)
  probe_err.resize(M.F.size(), 0.0);
  std::vector<int32_t> block;
  std::vector<Vec3> surface;
  auto on_sphere = [&](size_t lo, size_t hi) {
    for (size_t j = lo; j < hi; ++j) {
      const Tri& t = M.F[block[j]];
      const Vec3 &a = M.S[t[0]], &b = M.S[t[1]], &c = M.S[t[2]];
      Vec3* q = &probes[kProbes * j];  // centroid, edge midpoints, the corners' inner points
      for (int k = 0; k < kProbes; ++k) {
        const double* w = kWeights[k];
        q[k] = (w[0] * a + w[1] * b + w[2] * c).normalized();
      }
    }
  };
  auto probe_side = [&](size_t lo, size_t hi) {
    for (size_t j = lo; j < hi; ++j) {
      const Tri& t = M.F[block[j]];
      const Vec3 &a = M.source_pos[t[0]], &b = M.source_pos[t[1]], &c = M.source_pos[t[2]];
      double e2 = 0.0;
      for (int i = 0; i < kProbes; ++i) {
        const double* w = kWeights[i];
        e2 = std::max(e2, (w[0] * a + w[1] * b + w[2] * c - surface[kProbes * j + i]).squaredNorm());
      }
      probe_err[block[j]] = e2;
    }
  };
  auto run = [&](size_t n, auto&& body) { mm::for_range(exec, size_t{0}, n, 4096, body); };
  // A face whose corners lie on one source face lies in that face's plane: error 0, no probe needed.
  for (size_t lo = 0; lo < todo.size();) {
    block.clear();
    for (; lo < todo.size() && block.size() < kBlock; ++lo) {
      const Tri& t = M.F[todo[lo]];
      if (src_face[t[0]] == src_face[t[1]] && src_face[t[1]] == src_face[t[2]])
        probe_err[todo[lo]] = 0.0;
      else
        block.push_back(todo[lo]);
    }
    probes.resize(kProbes * block.size());
    run(block.size(), on_sphere);
    surface = map_to_surface(probes, source_locator, source3d, exec);
    run(block.size(), probe_side);
  }
  std::vector<double> d(loc.size());
  run(loc.size(), [&](size_t lo, size_t hi) {
    for (size_t p = lo; p < hi; ++p) {
      const Tri& t = M.F[loc[p]];
      d[p] = point_triangle_distance2(V[p], M.source_pos[t[0]], M.source_pos[t[1]], M.source_pos[t[2]]);
    }
  });
  err = probe_err;
  for (size_t p = 0; p < loc.size(); ++p) err[loc[p]] = std::max(err[loc[p]], d[p]);
  for (double& e : err) e = std::sqrt(e);
}

}  // namespace

Metamesh build_metamesh(const TriMesh& source3d, const std::vector<Vec3>& S_src, const TriMesh& target3d,
                        const std::vector<Vec3>& S_tgt, const MetameshOptions& opt, const Exec& exec) {
  if (S_src.size() != source3d.V.size())
    throw Error("build_metamesh: " + std::to_string(S_src.size()) + " sphere positions for a source of " +
                std::to_string(source3d.V.size()) + " vertices");
  if (S_tgt.size() != target3d.V.size())
    throw Error("build_metamesh: " + std::to_string(S_tgt.size()) + " sphere positions for a target of " +
                std::to_string(target3d.V.size()) + " vertices");
  const Timer total;
  Metamesh M;
  MetameshReport& r = M.report;
  r.source_vertices = source3d.num_vertices();
  r.target_vertices = target3d.num_vertices();

  Timer t;
  const SphereLocator source_locator(S_src, source3d.F);  // validates the source embedding up front
  std::vector<int32_t> loc(S_src.size());
  std::vector<int32_t> twin;
  {
    const SphereLocator target_locator(S_tgt, target3d.F);
    std::vector<Location> where;
    locate(target_locator, S_src, where, exec);
    for (size_t i = 0; i < where.size(); ++i) loc[i] = where[i].face;
    twin = target_locator.twins();
  }
  r.seconds_locate = t.seconds();

  t.reset();
  M.S = S_tgt;
  M.F = target3d.F;
  M.target_pos = target3d.V;
  const RefineStats st = refine_to_separate(M.S, M.target_pos, M.F, twin, S_src, loc, opt.max_depth, exec);
  r.red_splits = st.red_splits;
  r.green_splits = st.green_splits;
  r.refused_splits = st.refused_splits;
  r.walked_points = st.walked_points;
  r.depth = st.levels;
  r.faces_over = st.faces_over;
  r.seconds_refine = t.seconds();

  t.reset();
  std::vector<int32_t> src_face, fresh_face;  // per metamesh vertex: the source face it lies on
  M.source_pos = map_to_surface(M.S, source_locator, source3d, exec, &src_face);
  r.seconds_map = t.seconds();

  // Error-driven levels; after the first, only the faces a level changed or added are probed again.
  const double diag = bbox_diagonal(source3d.V), tol = opt.source_tolerance * diag;
  std::vector<double> err, probe_err;
  std::vector<int32_t> over, todo(M.F.size());
  std::vector<Vec3> probes;
  std::vector<Tri> before;
  for (size_t f = 0; f < todo.size(); ++f) todo[f] = static_cast<int32_t>(f);
  for (int32_t round = 0; opt.source_tolerance > 0.0; ++round) {
    t.reset();
    face_errors(M, src_face, source3d.V, loc, source_locator, source3d, todo, exec, probes, probe_err, err);
    over.clear();
    double worst = 0.0;
    for (size_t f = 0; f < err.size(); ++f) {
      worst = std::max(worst, err[f]);
      if (err[f] > tol) over.push_back(static_cast<int32_t>(f));
    }
    r.faces_over_tolerance = static_cast<int64_t>(over.size());
    r.max_face_error = worst / diag;
    r.seconds_error += t.seconds();
    if (over.empty() || round == opt.error_rounds) break;
    t.reset();
    const size_t old_nv = M.S.size();
    before = M.F;
    const RefineStats es = refine_faces(M.S, M.target_pos, M.F, twin, S_src, loc, over, exec);
    r.seconds_refine += t.seconds();
    if (es.levels == 0) break;  // every split refused
    ++r.error_rounds;
    r.error_splits += es.red_splits;
    r.green_splits += es.green_splits;
    r.refused_splits += es.refused_splits;
    r.walked_points += es.walked_points;
    todo.clear();
    for (size_t f = 0; f < M.F.size(); ++f)
      if (f >= before.size() || M.F[f] != before[f]) todo.push_back(static_cast<int32_t>(f));
    t.reset();
    const std::vector<Vec3> fresh(M.S.begin() + static_cast<std::ptrdiff_t>(old_nv), M.S.end());
    const std::vector<Vec3> mapped = map_to_surface(fresh, source_locator, source3d, exec, &fresh_face);
    M.source_pos.insert(M.source_pos.end(), mapped.begin(), mapped.end());
    src_face.insert(src_face.end(), fresh_face.begin(), fresh_face.end());
    r.seconds_map += t.seconds();
  }

  r.vertices = static_cast<int64_t>(M.S.size());
  r.faces = static_cast<int64_t>(M.F.size());
  r.seconds_total = total.seconds();
  return M;
}

}  // namespace mm
