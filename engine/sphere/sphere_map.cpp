// Paper 3.3: the spherical parameterization pipeline (see sphere_map.hpp for the invariant).
#include "engine/sphere/sphere_map.hpp"

#include <algorithm>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "engine/sphere/split_to_full.hpp"
#include "kernels/predicates.hpp"

namespace mm {
namespace {

nlohmann::json validity_json(const SphereValidity& v) {
  return {{"ok", v.ok()},           {"flipped", v.flipped},       {"degenerate", v.degenerate},
          {"off_sphere", v.off_sphere}, {"degree", v.degree}, {"first_bad_face", v.first_bad_face}};
}

// Coarse embedding by flattening (3.3.1/3.3.2) at decreasing coarse sizes. True on success.
bool flatten_coarse(SimplifyResult& s, const SphereOptions& opt, const Exec& exec, std::vector<Vec3>& S,
                    SphereReport& rep) {
  std::vector<int32_t> to_input;
  std::vector<Vec3> Sc;
  for (int32_t attempt = 0; attempt < opt.flatten_attempts; ++attempt) {
    if (attempt > 0) {
      SimplifyOptions further = opt.simplify;
      further.use_error_rule = false;
      further.target_vertices = std::max(16, s.vertices / 4);
      if (further.target_vertices >= s.vertices) break;
      Timer t;
      simplify_further(s, further, exec);
      rep.t_simplify += t.seconds();
    }
    const TriMesh coarse = compact(s, to_input);
    FlattenReport fr;
    Timer t;
    const bool ok = flatten_to_sphere(coarse, opt.flatten, exec, Sc, fr);
    rep.t_flatten += t.seconds();
    rep.flatten_iterations += fr.iterations;
    if (ok && validate_sphere_embedding(Sc, coarse.F, exec).ok()) {
      for (size_t i = 0; i < to_input.size(); ++i) S[to_input[i]] = Sc[i];
      return true;
    }
    rep.path_reason += "flattening failed at " + std::to_string(coarse.num_vertices()) + " vertices (" +
                       (ok ? std::string("invalid projection") : fr.failure) + "); ";
  }
  return false;
}

// The guaranteed coarse embedding: s simplified on to a tetrahedron (topology-only collapses allowed),
// embedded as a regular one.
void to_tetrahedron(SimplifyResult& s, const SphereOptions& opt, const Exec& exec, std::vector<Vec3>& S,
                    SphereReport& rep) {
  SimplifyOptions tet = opt.simplify;
  tet.use_error_rule = false;
  tet.target_vertices = 4;
  tet.min_vertices = 4;
  const Timer t;
  simplify_further(s, tet, exec);
  rep.t_simplify += t.seconds();
  if (s.vertices != 4)
    throw Error("sphere map: simplification stopped at " + std::to_string(s.vertices) +
                " vertices, not a tetrahedron (" + to_string(s.stop) + ")");
  embed_tetrahedron(s.F, S);
}

void check_coarse(const SimplifyResult& s, const std::vector<Vec3>& S, const Exec& exec, SphereReport& rep) {
  std::vector<Vec3> Sc;
  std::vector<int32_t> to_input;
  const TriMesh coarse = compact(s, to_input);
  for (int32_t v : to_input) Sc.push_back(S[v]);
  rep.coarse_validity = validate_sphere_embedding(Sc, coarse.F, exec);
  require_valid_sphere(rep.coarse_validity, "the coarse embedding");
}

SphereResult map_in_arena(const TriMesh& mesh, const SphereOptions& opt, const Exec& exec) {
  Timer total;
  SphereResult res;
  SphereReport& rep = res.report;
  const int32_t nv = mesh.num_vertices();
  std::vector<Vec3>& S = res.S;
  S.assign(nv, Vec3::Zero());

  // 3.2: simplification with the paper's rule, capped for the flattening.
  Timer t;
  SimplifyResult s = simplify(mesh, opt.simplify, exec);
  if (s.vertices > opt.max_coarse) {
    SimplifyOptions cap = opt.simplify;
    cap.use_error_rule = false;
    cap.target_vertices = opt.max_coarse;
    simplify_further(s, cap, exec);
  }
  rep.t_simplify = t.seconds();

  // 3.3.1/3.3.2, or the guaranteed tetrahedron: when the flattening fails, or when a split from the
  // flattened coarse mesh finds no valid position (the record is then simplified on to 4 vertices).
  bool flattened = !opt.force_tetrahedron && flatten_coarse(s, opt, exec, S, rep);
  if (opt.force_tetrahedron) rep.path_reason = "forced by option";
  for (;;) {
    if (flattened) {
      rep.path = "paper";
    } else {
      rep.path = "tetrahedron fallback";
      to_tetrahedron(s, opt, exec, S, rep);
    }
    rep.coarse_vertices = s.vertices;
    check_coarse(s, S, exec, rep);
    const std::string failed = split_to_full(mesh, s, opt, exec, S, rep);
    if (failed.empty()) break;
    if (!flattened) throw Error("sphere map: " + failed);
    rep.path_reason += "the splits from the flattened mesh failed: " + failed + "; ";
    flattened = false;
  }
  res.coarse = compact(s, res.coarse_to_input);

  rep.distortion = sphere_distortion(mesh.V, S, mesh.F, exec);
  rep.t_total = total.seconds();
  return res;
}

}  // namespace

void require_valid_sphere(const SphereValidity& v, const char* stage) {
  if (!v.ok()) throw InternalError(std::string("sphere map: invalid embedding after ") + stage + ": " + v.summary());
}

void embed_tetrahedron(const std::vector<Tri>& F, std::vector<Vec3>& S) {
  const Vec3 corner[4] = {snap_to_sphere(Vec3(1, 1, 1)), snap_to_sphere(Vec3(1, -1, -1)),
                          snap_to_sphere(Vec3(-1, 1, -1)), snap_to_sphere(Vec3(-1, -1, 1))};
  if (F.size() != 4) throw Error("embed_tetrahedron: " + std::to_string(F.size()) + " faces, expected 4");
  // Vertices in order of appearance; any placement of K4 gives all faces the same sign.
  int32_t ids[4], n = 0;
  for (const Tri& t : F)
    for (int32_t v : t)
      if (std::find(ids, ids + n, v) == ids + n) {
        if (n == 4) throw Error("embed_tetrahedron: more than 4 vertices");
        ids[n++] = v;
      }
  for (int i = 0; i < 4; ++i) S[ids[i]] = corner[i];
  if (orient_sphere(S[F[0][0]], S[F[0][1]], S[F[0][2]]) < 0) std::swap(S[ids[0]], S[ids[1]]);
}

nlohmann::json SphereReport::to_json() const {
  return {{"path", path},
          {"path_reason", path_reason},
          {"coarse_vertices", coarse_vertices},
          {"flatten_iterations", flatten_iterations},
          {"splits", splits},
          {"fallback_splits", kernel_splits + bisector_splits + repaired_splits},
          {"kernel_splits", kernel_splits},
          {"bisector_splits", bisector_splits},
          {"repaired_splits", repaired_splits},
          {"relax_moves", relax_moves},
          {"seconds",
           {{"simplify", t_simplify}, {"flatten", t_flatten}, {"splits", t_splits}, {"relax", t_relax},
            {"total", t_total}}},
          {"validity",
           {{"coarse", validity_json(coarse_validity)},
            {"after_splits", validity_json(split_validity)},
            {"final", validity_json(validity)}}},
          {"distortion",
           {{"area_log_mean", distortion.area_log_mean},
            {"area_log_p95", distortion.area_log_p95},
            {"area_log_max", distortion.area_log_max},
            {"angle_mean", distortion.angle_mean}}}};
}

SphereResult sphere_map(const TriMesh& mesh, const SphereOptions& opt, const Exec& exec) {
  return with_threads(exec, [&] { return map_in_arena(mesh, opt, exec); });
}

}  // namespace mm
