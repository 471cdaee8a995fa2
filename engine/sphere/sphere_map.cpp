// Paper 3.3: the spherical parameterization pipeline (see sphere_map.hpp for the invariant).
#include "engine/sphere/sphere_map.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "kernels/predicates.hpp"
#include "kernels/split.hpp"
#include "kernels/split_mesh.hpp"

namespace mm {
namespace {

nlohmann::json validity_json(const SphereValidity& v) {
  return {{"ok", v.ok()},           {"flipped", v.flipped},       {"degenerate", v.degenerate},
          {"off_sphere", v.off_sphere}, {"degree", v.degree}, {"first_bad_face", v.first_bad_face}};
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

void require_valid(const SphereValidity& v, const char* stage) {
  if (!v.ok()) throw InternalError(std::string("sphere map: invalid embedding after ") + stage + ": " + v.summary());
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
      simplify_further(s, further);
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

// Relaxation graph over the vertices currently in the mesh.
void build_graph(const SplitMesh& m, RelaxGraph& g, std::vector<int32_t>& row_of) {
  g.verts.clear();
  for (int32_t v = 0; v < static_cast<int32_t>(m.out.size()); ++v)
    if (m.out[v] >= 0) g.verts.push_back(v);
  split_mesh_rings(m, g.verts, g.offset, g.nbr);
  color_relax_graph(g, row_of);
}

// Serial relaxation of the vertices within `rings` edges of `seeds` (moves keep the embedding valid).
void relax_around(std::vector<Vec3>& S, const SplitMesh& m, std::vector<int32_t>& verts, int rings, int rounds,
                  std::vector<int32_t>& offset, std::vector<int32_t>& nbr) {
  for (int ring = 0; ring < rings; ++ring) {
    split_mesh_rings(m, verts, offset, nbr);
    for (int32_t v : nbr)
      if (std::find(verts.begin(), verts.end(), v) == verts.end()) verts.push_back(v);
  }
  split_mesh_rings(m, verts, offset, nbr);
  const RelaxParams p;
  for (int round = 0; round < rounds; ++round)
    for (size_t i = 0; i < verts.size(); ++i) relax_vertex(S, verts[i], &nbr[offset[i]], offset[i + 1] - offset[i], p);
}

// Local repair for a split that found no valid position: relax the 2-ring of k, which reshapes the star
// polygon, then place again.
bool repair_and_place(std::vector<Vec3>& S, const SplitMesh& m, int32_t k, const int32_t* y, int32_t j,
                      SplitScratch& scratch, Vec3& r) {
  std::vector<int32_t> verts, offset, nbr;
  // Slivers at k (faces whose angle is below what a representable point can resolve) leave no room:
  // first move k and its neighbours to their best-angled star positions, a few passes.
  for (int pass = 0; pass < 3; ++pass) {
    verts.assign(1, k);
    split_mesh_rings(m, verts, offset, nbr);
    for (int32_t e = offset[0]; e < offset[1]; ++e) verts.push_back(nbr[e]);
    split_mesh_rings(m, verts, offset, nbr);
    for (size_t i = 0; i < verts.size(); ++i) {
      Vec3 x;
      best_star_position(S, verts[i], &nbr[offset[i]], offset[i + 1] - offset[i], scratch, x);
      S[verts[i]] = x;
    }
    if (place_split_vertex(S, k, y, j, scratch, r) != SplitPlacement::None) return true;
  }
  for (int round = 0; round < 20; ++round) {
    verts.assign(1, k);
    relax_around(S, m, verts, 2, 1, offset, nbr);
    if (place_split_vertex(S, k, y, j, scratch, r) != SplitPlacement::None) return true;
  }
  return false;
}

// The guaranteed coarse embedding: s simplified on to a tetrahedron (topology-only collapses allowed),
// embedded as a regular one.
void to_tetrahedron(SimplifyResult& s, const SphereOptions& opt, std::vector<Vec3>& S, SphereReport& rep) {
  SimplifyOptions tet = opt.simplify;
  tet.use_error_rule = false;
  tet.target_vertices = 4;
  tet.min_vertices = 4;
  const Timer t;
  simplify_further(s, tet);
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
  require_valid(rep.coarse_validity, "the coarse embedding");
}

// 3.3.3: the vertex splits from the coarse embedding in S back to the full mesh, then the final
// relaxation. Returns "" on success, else why a split found no valid position (S is then partial).
std::string split_to_full(const TriMesh& mesh, const SimplifyResult& s, const SphereOptions& opt,
                          const Exec& exec, std::vector<Vec3>& S, SphereReport& rep) {
  rep.splits = rep.kernel_splits = rep.bisector_splits = rep.repaired_splits = 0;
  // Newest collapse first; relaxation each time the vertex count grows by relax_growth.
  Timer t;
  const int32_t nv = mesh.num_vertices();
  SplitMesh m = make_split_mesh(s.F, nv, mesh.F.size());
  const CollapseRecord& rec = s.record;
  SplitScratch scratch;
  std::vector<int32_t> local, local_offset, local_nbr;
  RelaxGraph g;
  std::vector<int32_t> row_of(nv);
  RelaxParams rp;
  rp.sweeps = opt.relax_sweeps;
  rp.target = opt.relax_target;
  rp.V3 = &mesh.V;
  int64_t alive = s.vertices, relaxed_at = s.vertices;
  double relax_seconds = 0.0;
  // Sweeps at a level: at least relax_sweeps, more on small meshes (relax_budget moves per level), where
  // a sweep is cheap and a few sweeps only reach a few rings.
  auto level_relax = [&] {
    Timer tr;
    build_graph(m, g, row_of);
    rp.sweeps = static_cast<int32_t>(std::clamp<int64_t>(opt.relax_budget / alive, opt.relax_sweeps, 1000));
    rep.relax_moves += relax_sphere(S, g, rp, exec);
    relaxed_at = alive;
    relax_seconds += tr.seconds();
  };
  if (opt.relax) level_relax();
  for (size_t i = rec.size(); i-- > 0;) {
    const int32_t r = rec.removed[i], k = rec.kept[i];
    const int32_t* y = &rec.ring[rec.ring_offset[i] + 1];
    const int32_t j = rec.ring_offset[i + 1] - rec.ring_offset[i] - 1;
    Vec3 pos;
    const SplitPlacement how = place_split_vertex(S, k, y, j, scratch, pos);
    if (how == SplitPlacement::Kernel) ++rep.kernel_splits;
    if (how == SplitPlacement::Bisector) ++rep.bisector_splits;
    if (how == SplitPlacement::None) {
      if (!repair_and_place(S, m, k, y, j, scratch, pos)) {
        double near = 1e300, far = 0.0;
        for (int32_t q = 0; q < j; ++q) {
          near = std::min(near, (S[y[q]] - S[k]).norm());
          far = std::max(far, (S[y[q]] - S[k]).norm());
        }
        return "vertex split " + std::to_string(rec.size() - i) + " of " + std::to_string(rec.size()) +
               " (vertex " + std::to_string(r) + " from " + std::to_string(k) + ", ring of " +
               std::to_string(j) + ", ring distances " + fmt(near) + " .. " + fmt(far) +
               "): no valid position, even after local repair";
      }
      ++rep.repaired_splits;
    }
    S[r] = pos;
    split_vertex(m, r, k, y, j);
    if (how != SplitPlacement::Grid) {  // a cramped star: heal the neighbourhood before it cascades
      local.assign({r, k});
      relax_around(S, m, local, 1, 3, local_offset, local_nbr);
    } else if (opt.relax && opt.split_relax_rounds > 0) {
      local.assign({r, k});
      split_mesh_rings(m, local, local_offset, local_nbr);
      for (int32_t round = 0; round < opt.split_relax_rounds; ++round)
        for (int q = 0; q < 2; ++q)
          relax_vertex(S, local[q], &local_nbr[local_offset[q]], local_offset[q + 1] - local_offset[q], rp);
    }
    ++rep.splits;
    if (opt.relax && double(++alive) >= opt.relax_growth * double(relaxed_at) && i > 0) level_relax();
  }
  rep.t_splits = t.seconds() - relax_seconds;
  rep.split_validity = validate_sphere_embedding(S, mesh.F, exec);
  require_valid(rep.split_validity, "the vertex splits");

  t.reset();
  if (opt.relax) {
    build_graph(m, g, row_of);
    rp.sweeps = opt.relax_iterations;
    rep.relax_moves += relax_sphere(S, g, rp, exec);
  }
  rep.t_relax = relax_seconds + t.seconds();
  rep.validity = validate_sphere_embedding(S, mesh.F, exec);
  require_valid(rep.validity, "the relaxation");
  return "";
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
  SimplifyResult s = simplify(mesh, opt.simplify);
  if (s.vertices > opt.max_coarse) {
    SimplifyOptions cap = opt.simplify;
    cap.use_error_rule = false;
    cap.target_vertices = opt.max_coarse;
    simplify_further(s, cap);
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
      to_tetrahedron(s, opt, S, rep);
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
