// Paper 3.3.1 and 3.3.2: curvature flattening in rounds of `check_every` moves, each round followed by
// the projection test; phases and defaults in flatten.hpp. Invariant: S is returned (true) only when
// validate_sphere_embedding(S, F).ok().
//
// Frame: the working copy is translated to its area-weighted centroid, whitened (vertex covariance to
// the identity: an affine map with positive determinant, so orientations and star-shapedness are kept,
// and the barycentre moves cannot collapse an elongated mesh onto a line) and scaled to a maximum radius
// of 1 before flattening and after every round, so `dist` keeps its meaning while the moves shrink it. chi (eq. 1) is the mean face area of the
// current mesh, recomputed at the start of every round.
//
// Projection test, in this order (cheapest rejection first): c = area-weighted centroid of the current
// mesh; T_i = p_i - c; (1) every face (a, b, c) of T must satisfy orient3d(a, b, c, 0) > 0 (exact: every
// face front-facing from c, which with a closed genus-0 mesh makes radial projection a bijection);
// (2) the paper's visibility test: an Embree ray from c towards each vertex must first hit a face incident
// to that vertex or a face no nearer than the vertex (up to a relative 1e-5); a nearer hit (float) is
// confirmed with exact predicates before it counts (segment c -> vertex meets that face);
// (3) S_i = snap_to_sphere(T_i) must pass validate_sphere_embedding (rounding can still flip a sliver:
// then flattening goes on).
#include "engine/sphere/flatten.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/core/timer.hpp"
#include "engine/sphere/flatten_conformal.hpp"
#include "kernels/flatten.hpp"
#include "kernels/predicates.hpp"

namespace mm {

namespace {

// Default budget (max_iterations = 0): this many moves per vertex.
constexpr int64_t kFlattenBudgetPerVertex = 150;
// Default length of the paper's phase (paper_iterations = 0) before inflation, moves per vertex.
constexpr int64_t kPaperBudgetPerVertex = 50;
// Conformal flow of phase 2: number of steps and step size (unit-area frame).
constexpr int kConformalSteps = 40;
constexpr double kConformalDelta = 1e-3;

// Translates V to its centroid, whitens it and scales it to maximum radius 1 (see the frame above).
void renormalize(std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  const Vec3 c = flatten_centroid(V, F, exec);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (Vec3& p : V) {
    p -= c;
    C += p * p.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C / static_cast<double>(V.size()));
  const Eigen::Matrix3d W =  // a flat (degenerate) cloud is only scaled
      eig.eigenvalues().minCoeff() > 1e-200 ? eig.operatorInverseSqrt() : Eigen::Matrix3d::Identity();
  double r = 0.0;
  for (Vec3& p : V) {
    p = W * p;
    r = std::max(r, p.norm());
  }
  for (Vec3& p : V) p /= r;
}

// Translates V to its centroid and scales it to unit total area (the frame of kConformalDelta).
void to_unit_area(std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  const Vec3 c = flatten_centroid(V, F, exec);
  const double s = 1.0 / std::sqrt(flatten_mean_face_area(V, F, exec) * static_cast<double>(F.size()));
  for (Vec3& p : V) p = s * (p - c);
}

// Exact confirmation of an Embree hit (float): does the segment from the origin to q meet triangle
// (a, b, c) (edges and vertices included, q on its plane included)?
bool segment_hits(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q) {
  const Vec3 o = Vec3::Zero();
  const int so = orient3d(a, b, c, o), sq = orient3d(a, b, c, q);
  if (so == 0 || sq == so) return false;
  const int e[3] = {orient3d(o, q, a, b), orient3d(o, q, b, c), orient3d(o, q, c, a)};
  const bool pos = e[0] > 0 || e[1] > 0 || e[2] > 0, neg = e[0] < 0 || e[1] < 0 || e[2] < 0;
  return !(pos && neg);
}

struct Embree {
  RTCDevice device = nullptr;
  ~Embree() {
    if (device) rtcReleaseDevice(device);
  }
};

// Number of vertices of T (seen from the origin) whose ray first hits a face that is neither incident to
// them nor at least as far as they are.
int64_t hidden_vertices(const std::vector<Vec3>& T, const std::vector<Tri>& F, Embree& embree,
                        const Exec& exec) {
  if (!embree.device) embree.device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(embree.device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);  // watertight: rays aimed at vertices must not slip through
  RTCGeometry geom = rtcNewGeometry(embree.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), T.size()));
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), F.size()));
  for (size_t i = 0; i < T.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(T[i][k]);
  for (size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<uint32_t>(F[f][k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);

  auto count = [&](size_t lo, size_t hi) {
    int64_t hidden = 0;
    RTCIntersectContext ctx;
    for (size_t i = lo; i < hi; ++i) {
      const double len = T[i].norm();
      const Vec3 d = T[i] / len;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh{};
      rh.ray.dir_x = static_cast<float>(d.x());
      rh.ray.dir_y = static_cast<float>(d.y());
      rh.ray.dir_z = static_cast<float>(d.z());
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      // A miss (the float ray slipped through at a vertex of sliver faces) has nothing in front of the
      // vertex either; the exact front-facing test made before is the stronger condition.
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      const Tri& t = F[rh.hit.primID];
      const bool incident = t[0] == static_cast<int32_t>(i) || t[1] == static_cast<int32_t>(i) ||
                            t[2] == static_cast<int32_t>(i);
      if (!incident && rh.ray.tfar < len * (1.0 - 1e-5) && segment_hits(T[t[0]], T[t[1]], T[t[2]], T[i]))
        ++hidden;
    }
    return hidden;
  };
  const int64_t hidden = mm::parallel_reduce(
      exec, tbb::blocked_range<size_t>(0, T.size(), 256), int64_t{0},
      [&](const tbb::blocked_range<size_t>& r, int64_t h) { return h + count(r.begin(), r.end()); },
      [](int64_t a, int64_t b) { return a + b; });
  rtcReleaseScene(scene);
  return hidden;
}

// The projection test; on success fills S. `why` says what failed.
bool try_project(const std::vector<Vec3>& V, const std::vector<Tri>& F, std::vector<Vec3>& T,
                 std::vector<Vec3>& S, Embree& embree, const Exec& exec, std::string& why) {
  const Vec3 c = flatten_centroid(V, F, exec);
  T.resize(V.size());
  for (size_t i = 0; i < V.size(); ++i) T[i] = V[i] - c;
  const FlattenStar star = flatten_star_test(T, F, exec);
  if (star.back > 0) {
    why = std::to_string(star.back) + " faces not front-facing from the centroid (first face " +
          std::to_string(star.first) + ")";
    return false;
  }
  const int64_t hidden = hidden_vertices(T, F, embree, exec);
  if (hidden > 0) {
    why = std::to_string(hidden) + " vertices hidden from the centroid";
    return false;
  }
  S.resize(V.size());
  for (size_t i = 0; i < V.size(); ++i) S[i] = snap_to_sphere(T[i]);
  const SphereValidity val = validate_sphere_embedding(S, F, exec);
  if (!val.ok()) {
    why = "projection invalid after rounding: " + val.summary();
    return false;
  }
  return true;
}

bool flatten_in_arena(const TriMesh& coarse, const FlattenOptions& opt, const Exec& exec, std::vector<Vec3>& S,
                      FlattenReport& report) {
  const Timer timer;
  report = FlattenReport{};
  const int32_t n = coarse.num_vertices();
  if (n < 4 || coarse.F.size() != 2 * static_cast<size_t>(n) - 4)
    throw InputError("flatten_to_sphere: expected a closed genus-0 mesh (|F| = 2|V| - 4), got " +
                     std::to_string(n) + " vertices and " + std::to_string(coarse.F.size()) + " faces");
  for (size_t f = 0; f < coarse.F.size(); ++f)
    for (int32_t v : coarse.F[f])
      if (v < 0 || v >= n)
        throw InputError("flatten_to_sphere: face " + std::to_string(f) + " references vertex " +
                         std::to_string(v) + " of " + std::to_string(n));
  if (!(opt.dist >= 0.0) || opt.check_every < 0 || opt.max_iterations < 0)
    throw OptionError("flatten_to_sphere: dist, check_every and max_iterations must be >= 0");
  double volume = 0.0;
  for (const Tri& t : coarse.F) volume += coarse.V[t[0]].dot(coarse.V[t[1]].cross(coarse.V[t[2]]));
  if (!(volume > 0.0))
    throw InputError("flatten_to_sphere: the mesh encloses a non-positive volume (" + std::to_string(volume / 6.0) +
                     "): faces must be counter-clockwise seen from outside");
  const Halfedges he = build_halfedges(coarse.F, n);
  const VertexRings R = build_vertex_rings(he, n);
  for (int32_t v = 0; v < n; ++v)
    if (R.degree(v) < 3)
      throw InputError("flatten_to_sphere: vertex " + std::to_string(v) + " has degree " +
                       std::to_string(R.degree(v)));

  const int64_t round = opt.check_every > 0 ? opt.check_every : n;
  const int64_t budget = opt.max_iterations > 0 ? opt.max_iterations : kFlattenBudgetPerVertex * n;
  const int64_t paper =
      opt.inflate ? std::min(budget, opt.paper_iterations > 0 ? opt.paper_iterations : kPaperBudgetPerVertex * n)
                  : budget;
  std::vector<Vec3> V = coarse.V, T;
  FlattenWork work;
  Embree embree;
  std::string why;
  auto projected = [&] {
    ++report.checks;
    return report.projected = try_project(V, coarse.F, T, S, embree, exec, why);
  };
  // Rounds of moves until the projection test passes, `limit` moves are made, or nothing moves.
  auto flatten = [&](int64_t limit, bool spherical) {
    for (;;) {
      if (projected() || report.iterations >= limit) return;
      FlattenStep step;
      step.chi = flatten_mean_face_area(V, coarse.F, exec);
      step.dist = opt.dist;
      step.spherical = spherical;
      flatten_refresh(V, R, step.chi, work, exec);
      const FlattenMoves m =
          flatten_moves(V, R, step, std::min(round, limit - report.iterations), work, exec);
      report.iterations += m.moves;
      renormalize(V, coarse.F, exec);
      if (m.moves == 0) return;
    }
  };

  // Phase 1: the paper's flattening.
  renormalize(V, coarse.F, exec);
  flatten(paper, false);
  // Phase 2: conformalized mean curvature flow from the input, then from the result of phase 1 (either
  // start wins on some shapes: the input has the better-shaped triangles, phase 1 may have retracted
  // the limbs already), then spherical barycentre moves on the rounded mesh.
  if (!report.projected && opt.inflate) {
    const std::vector<Vec3> flattened = V;
    for (const std::vector<Vec3>* start : {&coarse.V, &flattened}) {
      V = *start;
      renormalize(V, coarse.F, exec);
      ConformalFlow flow(V, coarse.F);
      for (int s = 0; s < kConformalSteps && !report.projected && report.iterations + n <= budget; ++s) {
        to_unit_area(V, coarse.F, exec);
        if (!flow.step(V, kConformalDelta)) break;
        ++report.conformal_steps;
        report.iterations += n;  // a step of the flow moves every vertex
        renormalize(V, coarse.F, exec);
        projected();
      }
      if (report.projected) break;
    }
    if (!report.projected) {
      for (Vec3& p : V) p.normalize();
      flatten(budget, true);
    }
  }
  if (!report.projected)
    report.failure = (report.iterations >= budget ? "budget of " + std::to_string(budget) + " moves exhausted: "
                                                  : "flattening stalled (no move larger than dist): ") + why;
  report.seconds = timer.seconds();
  return report.projected;
}

}  // namespace

bool flatten_to_sphere(const TriMesh& coarse, const FlattenOptions& opt, const Exec& exec, std::vector<Vec3>& S,
                       FlattenReport& report) {
  return with_threads(exec, [&] { return flatten_in_arena(coarse, opt, exec, S, report); });
}

}  // namespace mm
