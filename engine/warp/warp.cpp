// Paper 3.4: stepwise RBF warping of both spherical embeddings toward the pairs' midpoints, with fold-over
// checks after every step (see warp.hpp for the scheme and its invariant).
#include "engine/warp/warp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/core/timer.hpp"
#include "engine/warp/rbf_fit.hpp"
#include "kernels/predicates.hpp"
#include "kernels/rbf.hpp"
#include "kernels/relax.hpp"

namespace mm {

namespace {

// The point the fraction t of the great-circle arc from a to b (unit vectors, not antipodal).
Vec3 slerp(const Vec3& a, const Vec3& b, double t) {
  const double theta = std::atan2(a.cross(b).norm(), a.dot(b));
  if (theta < 1e-12) return b;
  return snap_to_sphere((std::sin((1.0 - t) * theta) * a + std::sin(t * theta) * b) / std::sin(theta));
}

// Vertex-face rings and scratch of one mesh, built once per warp.
struct MeshRings {
  VertexRings R;
  RelaxGraph g;                    // the same rings with a colouring, for apply_by_vertex
  std::vector<uint8_t> shortfall;  // apply_by_vertex scratch
  std::vector<uint8_t> is_ctrl;
  std::vector<int32_t> verts, mark, queue;
};

// Local repair of a folded step: every vertex of a non-positive face keeps its position of before the
// step (a control too: the next step aims again from where it is; holding only the others cascaded
// where a control's own star folds), and the faces around each vertex so held are checked again (a
// queue seeded by the bad faces in face order: serial, deterministic). Every face is checked after each
// change of one of its corners, so on success all faces are positive. Fails (false) when more than
// `limit` vertices would be held.
bool hold_folded(const std::vector<Vec3>& S, std::vector<Vec3>& next, const std::vector<Tri>& F,
                 const VertexRings& R, std::vector<uint8_t>& held,
                 std::vector<int32_t>& queue, int64_t limit, int64_t& count) {
  held.assign(S.size(), 0);
  queue.clear();
  count = 0;
  auto hold = [&](int32_t a, int32_t b, int32_t c) {  // a bad face; false if all of it was held already
    bool changed = false;
    for (int32_t v : {a, b, c})
      if (!held[v]) {
        held[v] = 1;
        next[v] = S[v];
        queue.push_back(v);
        ++count;
        changed = true;
      }
    return changed;
  };
  for (const Tri& t : F)
    if (orient_sphere(next[t[0]], next[t[1]], next[t[2]]) <= 0 && (!hold(t[0], t[1], t[2]) || count > limit))
      return false;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int32_t v = queue[q];
    const int32_t* ring = R.nbr.data() + R.offset[v];
    const int32_t d = R.degree(v);
    for (int32_t i = 0; i < d; ++i) {
      const int32_t a = ring[i], b = ring[i + 1 == d ? 0 : i + 1];
      if (orient_sphere(next[v], next[a], next[b]) <= 0 && (!hold(v, a, b) || count > limit)) return false;
    }
  }
  return true;
}

// True if every face incident to v stays strictly positive with v at x (exact predicate).
bool star_positive(const std::vector<Vec3>& S, const VertexRings& R, int32_t v, const Vec3& x) {
  const int32_t* ring = R.nbr.data() + R.offset[v];
  const int32_t d = R.degree(v);
  for (int32_t i = 0; i < d; ++i)
    if (orient_sphere(x, S[ring[i]], S[ring[i + 1 == d ? 0 : i + 1]]) <= 0) return false;
  return true;
}

// Applies the proposal `next` to S vertex by vertex in `passes` passes: each vertex tries its full move,
// then 1/2, 1/4, ... (`halvings` tries), and a move is kept only when its star stays positive, so S stays
// valid after every move. Vertices go colour class by colour class (m.g: no two neighbours share a
// class), in parallel within a class: each move reads only its ring, which no other move of the class
// writes, so the serial reference and the TBB path give bitwise the same S. Returns the number of
// vertices left short of `next`.
int64_t apply_by_vertex(std::vector<Vec3>& S, const std::vector<Vec3>& next, MeshRings& m, int passes,
                        int halvings, const Exec& exec) {
  const RelaxGraph& g = m.g;
  std::vector<uint8_t>& shortfall = m.shortfall;
  shortfall.assign(S.size(), 0);
  auto body = [&](int32_t lo, int32_t hi) {
    for (int32_t o = lo; o < hi; ++o) {
      const int32_t v = g.order[o];
      shortfall[v] = 0;
      if (S[v] == next[v]) continue;
      bool reached = false;
      double f = 1.0;
      for (int k = 0; k < halvings; ++k, f *= 0.5) {
        const Vec3 x = k == 0 ? next[v] : snap_to_sphere(S[v] + f * (next[v] - S[v]));
        if (star_positive(S, m.R, v, x)) {
          S[v] = x;
          reached = k == 0;
          break;
        }
      }
      shortfall[v] = !reached;
    }
  };
  int64_t short_of = 0;
  for (int pass = 0; pass < passes; ++pass) {
    for_each_color_class(g, exec, body);
    short_of = 0;
    for (uint8_t x : shortfall) short_of += x;
    if (short_of == 0) break;
  }
  return short_of;
}

// `rounds` serial relaxation rounds (kernels/relax.hpp, valid-preserving) over m.verts, in their order.
int64_t relax_region(std::vector<Vec3>& S, const MeshRings& m, int rounds) {
  const RelaxParams p;
  int64_t moves = 0;
  for (int round = 0; round < rounds; ++round)
    for (int32_t v : m.verts) moves += relax_vertex(S, v, m.R.nbr.data() + m.R.offset[v], m.R.degree(v), p);
  return moves;
}

// Relaxes (kernels/relax.hpp, valid-preserving) the non-control vertices within `rings` edges of the
// controls that have not reached their targets, to open the compressed regions they must cross. Serial,
// in vertex order, 3 rounds: deterministic whatever the thread count.
int64_t relax_around(std::vector<Vec3>& S, MeshRings& m, const std::vector<int32_t>& stuck, int rings) {
  std::vector<int32_t>& verts = m.verts;
  verts.clear();
  m.mark.assign(S.size(), 0);
  std::vector<int32_t> front = stuck, grown;
  for (int32_t v : stuck) m.mark[v] = 1;
  for (int r = 0; r < rings; ++r) {
    grown.clear();
    for (int32_t v : front)
      for (int32_t k = m.R.offset[v]; k < m.R.offset[v + 1]; ++k)
        if (!m.mark[m.R.nbr[k]]) {
          m.mark[m.R.nbr[k]] = 1;
          grown.push_back(m.R.nbr[k]);
        }
    front.swap(grown);
    for (int32_t v : front)
      if (!m.is_ctrl[v]) verts.push_back(v);
  }
  std::sort(verts.begin(), verts.end());
  return relax_region(S, m, 5);
}

// Drags control v toward its goal g through a compressed region: the largest move of the great-circle
// arc (all, 1/2, .., 2^-20) that keeps its star positive, then one relaxation round of the region
// m.verts (its neighbours follow it), `iters` times or until v is on g. Returns true if v reached g.
bool drag_control(std::vector<Vec3>& S, MeshRings& m, int32_t v, const Vec3& g, int iters, int64_t& moves) {
  for (int it = 0; it < iters; ++it) {
    double f = 1.0;
    bool moved = false;
    for (int k = 0; k < 21 && !moved; ++k, f *= 0.5) {
      const Vec3 x = k == 0 ? g : slerp(S[v], g, f);
      if (star_positive(S, m.R, v, x)) {
        S[v] = x;
        moved = true;
      }
    }
    if (S[v] == g) return true;
    // Blocked at once (v on the line of a sliver edge): step v off it toward its ring centroid when that
    // brings it nearer g (else back: the old position is valid, its ring has not moved).
    const Vec3 old = S[v];
    if (!moved && relax_vertex(S, v, m.R.nbr.data() + m.R.offset[v], m.R.degree(v), RelaxParams{})) {
      if ((S[v] - g).norm() < (old - g).norm())
        ++moves;
      else
        S[v] = old;
    }
    moves += relax_region(S, m, 1);
  }
  return false;
}

// One step toward the targets of the controls (left = steps left; 1 = the goals themselves). Returns
// false only when the step folds over and the caller may still halve (`may_halve`).
bool warp_step(std::vector<Vec3>& S, const std::vector<Tri>& F, const std::vector<int32_t>& ctrl,
               const std::vector<Vec3>& goal, int64_t left, bool may_halve, const WarpOptions& opt,
               const Exec& exec, const char* side, MeshRings& m, RbfField& field, std::vector<Vec3>& next, std::vector<Vec3>& c,
               std::vector<Vec3>& d, std::vector<Vec3>& aim, std::vector<uint8_t>& held, MeshWarpReport& rep) {
  const size_t n = ctrl.size();
  const int64_t hold_limit = opt.max_held_fraction > 0.0
      ? std::max<int64_t>(64, static_cast<int64_t>(opt.max_held_fraction * static_cast<double>(S.size())))
      : 0;
  for (size_t i = 0; i < n; ++i) {
    c[i] = S[ctrl[i]];
    aim[i] = left == 1 ? goal[i] : slerp(c[i], goal[i], 1.0 / static_cast<double>(left));
    d[i] = aim[i] - c[i];
  }
  rbf_fit(c, d, field, opt.degree);
  const double moved = rbf_displace(field, S, next, exec);
  for (size_t i = 0; i < n; ++i) next[ctrl[i]] = aim[i];
  // Per step only the signs (positions stay on the sphere by construction); the whole validity, the
  // degree included, is checked once at the end of the warp.
  bool ok = all_faces_positive(next, F, exec);
  int64_t count = 0;
  if (!ok && hold_limit > 0 && hold_folded(S, next, F, m.R, held, m.queue, hold_limit, count)) {
    ok = all_faces_positive(next, F, exec);
    if (ok) {
      ++rep.repaired_steps;
      rep.held_vertices += count;
    }
  }
  if (ok) {
    S.swap(next);
    if (count > 0) {  // the held vertices go on vertex by vertex toward their proposal (next: scratch)
      rbf_displace(field, S, next, exec);
      for (size_t i = 0; i < n; ++i) next[ctrl[i]] = aim[i];
      for (size_t v = 0; v < S.size(); ++v)
        if (!held[v]) next[v] = S[v];
      rep.refused_moves += apply_by_vertex(S, next, m, 3, 20, exec);
    }
  } else if (may_halve) {
    return false;
  } else {
    // Validity by construction: single-vertex moves whose stars stay positive.
    if (count > 0) rbf_displace(field, S, next, exec);  // undo the holding: the full proposal again
    for (size_t i = 0; i < n; ++i) next[ctrl[i]] = aim[i];
    ++rep.vertex_steps;
    rep.refused_moves += apply_by_vertex(S, next, m, 3, 20, exec);
    std::vector<int32_t> stuck;
    for (size_t i = 0; i < n; ++i)
      if (S[ctrl[i]] != next[ctrl[i]]) stuck.push_back(ctrl[i]);
    if (!stuck.empty()) rep.relax_moves += relax_around(S, m, stuck, 6);
    if (!all_faces_positive(S, F, exec))  // cannot happen (every move kept its star positive)
      throw InternalError(std::string("warp: the ") + side + " embedding has a non-positive face after a vertex-by-vertex step");
  }
  ++rep.steps;
  rep.linear_steps += field.linear;
  rep.step_max_displacement.push_back(moved);
  return true;
}

void warp_one(std::vector<Vec3>& S, const std::vector<Tri>& F, const std::vector<int32_t>& ctrl,
              const std::vector<Vec3>& goal, const std::vector<FeaturePair>& pairs, const WarpOptions& opt,
              const Exec& exec, const char* side, MeshWarpReport& rep) {
  const size_t n = ctrl.size();
  const int32_t nv = static_cast<int32_t>(S.size());
  MeshRings m;
  m.R = build_vertex_rings(build_halfedges(F, nv), nv);
  m.g.verts.resize(nv);
  for (int32_t v = 0; v < nv; ++v) m.g.verts[v] = v;
  m.g.offset = m.R.offset;
  m.g.nbr = m.R.nbr;
  {
    std::vector<int32_t> row_of(nv);
    color_relax_graph(m.g, row_of);
  }
  m.is_ctrl.assign(S.size(), 0);
  for (int32_t v : ctrl) m.is_ctrl[v] = 1;
  std::vector<Vec3> next(S.size()), c(n), d(n), aim(n);
  std::vector<uint8_t> held;
  RbfField field;
  field.radius = opt.radius;
  int64_t left = opt.steps;  // steps left at the current step size
  try {
    while (left > 0) {
      if (warp_step(S, F, ctrl, goal, left, rep.retries < opt.max_retries, opt, exec, side, m, field, next, c, d, aim,
                    held, rep)) {
        --left;
        continue;
      }
      ++rep.retries;
      left *= 2;
    }
  } catch (const SingularFit& e) {  // S holds the last accepted (valid) step
    if (opt.strict) throw;
    rep.unmet.push_back(std::string("warp: ") + side + " warp stopped: " + e.what());
    return;
  }
  // Finishing rounds: controls short of their goals get their neighbourhood relaxed and one more step.
  auto unfinished = [&] {
    int32_t first = -1;
    rep.max_control_residual = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double r = (S[ctrl[i]] - goal[i]).norm();
      if (S[ctrl[i]] != goal[i] && first < 0) first = static_cast<int32_t>(i);
      rep.max_control_residual = std::max(rep.max_control_residual, r);
    }
    return first;
  };
  for (int32_t i = unfinished(); i >= 0; i = unfinished()) {
    if (rep.finishing_rounds == opt.finishing_rounds) {
      std::ostringstream s;
      s << "warp: pair " << i << " (\"" << pairs[i].name << "\") cannot be honoured: its " << side
        << " vertex " << ctrl[i] << " stays " << (S[ctrl[i]] - goal[i]).norm() << " from its goal after "
        << rep.finishing_rounds << " finishing rounds (the embedding is valid but too compressed there)";
      if (opt.strict) throw Error(s.str());
      rep.unmet.push_back(s.str());  // lenient: keep the valid embedding, leave the pair short of its goal
      break;
    }
    // Rounds of 8 short steps (8, 7, .., 1 steps left) from where the controls are: gentle fields; every
    // 8th round, each unfinished control is dragged through its 4-ring.
    try {
      warp_step(S, F, ctrl, goal, 8 - rep.finishing_rounds % 8, false, opt, exec, side, m, field, next, c, d, aim, held,
                rep);
    } catch (const SingularFit& e) {  // controls dragged together; S is unchanged
      if (opt.strict) throw;
      rep.unmet.push_back(std::string("warp: ") + side + " finishing rounds stopped: " + e.what());
      break;
    }
    ++rep.finishing_rounds;
    if (rep.finishing_rounds % 8 == 0)
      for (size_t k = 0; k < n; ++k)
        if (S[ctrl[k]] != goal[k]) {
          relax_around(S, m, {ctrl[k]}, 4);
          drag_control(S, m, ctrl[k], goal[k], 1000, rep.relax_moves);
        }
    // Signs only (cannot fail: every move kept its star positive); the whole validity, the degree
    // included, is checked once at the end of the warp.
    if (!all_faces_positive(S, F, exec))
      throw InternalError(std::string("warp: the ") + side + " embedding has a non-positive face after a finishing round");
  }
}

void check_valid(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Exec& exec, const char* what) {
  const SphereValidity v = validate_sphere_embedding(S, F, exec);
  if (!v.ok()) throw InputError(std::string("warp: ") + what + " is not a valid spherical embedding: " + v.summary());
}

WarpReport warp_in_arena(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src, std::vector<Vec3>& S_tgt,
                         const std::vector<Tri>& F_tgt, const std::vector<FeaturePair>& pairs,
                         const WarpOptions& opt, const Exec& exec) {
  const Timer timer;
  if (!(opt.radius > 0.0)) throw OptionError("warp: radius must be > 0, got " + std::to_string(opt.radius));
  if (opt.steps < 1 || opt.steps > 1000)
    throw OptionError("warp: steps must be in 1..1000, got " + std::to_string(opt.steps));
  if (!(opt.max_held_fraction >= 0.0 && opt.max_held_fraction <= 1.0))
    throw OptionError("warp: max_held_fraction must be in [0, 1], got " + std::to_string(opt.max_held_fraction));
  if (opt.degree != 0 && opt.degree != 1)
    throw OptionError("warp: polynomial degree must be 0 or 1, got " + std::to_string(opt.degree));
  if (opt.finishing_rounds < 0 || opt.finishing_rounds > 1000)
    throw OptionError("warp: finishing_rounds must be in 0..1000, got " + std::to_string(opt.finishing_rounds));
  if (!(opt.max_moebius >= 0.0 && opt.max_moebius <= 0.95))
    throw OptionError("warp: max_moebius must be in [0, 0.95], got " + std::to_string(opt.max_moebius));
  if (opt.max_retries < 0 || opt.max_retries > 20)
    throw OptionError("warp: max_retries must be in 0..20, got " + std::to_string(opt.max_retries));
  const size_t n = pairs.size();
  for (size_t i = 0; i < n; ++i) {
    const FeaturePair& p = pairs[i];
    const std::string at = "warp: pair " + std::to_string(i) + " (\"" + p.name + "\"): ";
    if (p.source < 0 || static_cast<size_t>(p.source) >= S_src.size())
      throw InputError(at + "source vertex " + std::to_string(p.source) + " out of range [0, " +
                       std::to_string(S_src.size() - 1) + "]");
    if (p.target < 0 || static_cast<size_t>(p.target) >= S_tgt.size())
      throw InputError(at + "target vertex " + std::to_string(p.target) + " out of range [0, " +
                       std::to_string(S_tgt.size() - 1) + "]");
    for (size_t j = 0; j < i; ++j)
      if (pairs[j].source == p.source || pairs[j].target == p.target)
        throw InputError(at + "shares a vertex with pair " + std::to_string(j) + " (\"" + pairs[j].name + "\")");
  }
  check_valid(S_src, F_src, exec, "the source sphere");
  check_valid(S_tgt, F_tgt, exec, "the target sphere");

  WarpReport rep;
  rep.pairs = static_cast<int32_t>(n);
  rep.radius = opt.radius;
  rep.degree = opt.degree;
  if (opt.align)
    rep.align = align_embeddings(S_src, F_src, S_tgt, pairs, opt.max_moebius, exec);
  else
    rep.align.note = "alignment disabled";

  std::vector<int32_t> cs(n), ct(n);
  std::vector<Vec3> goal(n);
  for (size_t i = 0; i < n; ++i) {
    cs[i] = pairs[i].source;
    ct[i] = pairs[i].target;
    const Vec3 sum = S_src[cs[i]] + S_tgt[ct[i]];
    if (!(sum.norm() > 1e-9))
      throw InputError("warp: pair " + std::to_string(i) + " (\"" + pairs[i].name +
                       "\"): source and target are antipodal on the spheres; the midpoint is undefined");
    goal[i] = snap_to_sphere(sum);
  }
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const double ds = (S_src[cs[i]] - S_src[cs[j]]).norm(), dt = (S_tgt[ct[i]] - S_tgt[ct[j]]).norm(),
                   dm = (goal[i] - goal[j]).norm();
      // Rule: a side whose two controls are within 1e-3 of each other, or must move apart or together by
      // a factor over 4, is likely to fold over (the triangles between them cannot follow).
      const double stretch = std::max({dm / std::max(ds, 1e-300), ds / std::max(dm, 1e-300),
                                       dm / std::max(dt, 1e-300), dt / std::max(dm, 1e-300)});
      if (std::min({ds, dt, dm}) < 1e-3 || stretch > 4.0) {
        std::ostringstream s;
        s << "pairs " << i << " (\"" << pairs[i].name << "\") and " << j << " (\"" << pairs[j].name
          << "\") are " << ds << " apart on the source sphere, " << dt << " on the target, " << dm
          << " at their goals: the warp must stretch or compress between them by a factor " << stretch
          << " and may fold over";
        rep.warnings.push_back(s.str());
      }
    }

  if (n > 0)  // the two sides move toward the same fixed goals: independent, side by side
    mm::parallel_invoke(
        exec, [&] { warp_one(S_src, F_src, cs, goal, pairs, opt, exec, "source", rep.source); },
        [&] { warp_one(S_tgt, F_tgt, ct, goal, pairs, opt, exec, "target", rep.target); });
  for (size_t i = 0; i < n; ++i) {
    const double r = (S_src[cs[i]] - S_tgt[ct[i]]).norm();
    rep.max_residual = std::max(rep.max_residual, r);
    if (S_src[cs[i]] == goal[i] && S_tgt[ct[i]] == goal[i]) {
      S_src[cs[i]] = S_tgt[ct[i]] = goal[i];
    } else {  // a pair left short (lenient mode): no snap, which could fold its stars
      rep.final_residual = std::max(rep.final_residual, r);
    }
  }
  for (const MeshWarpReport* m : {&rep.source, &rep.target})
    rep.warnings.insert(rep.warnings.end(), m->unmet.begin(), m->unmet.end());
  for (const auto& [S, F, what] : {std::tuple{&S_src, &F_src, "source"}, std::tuple{&S_tgt, &F_tgt, "target"}}) {
    const SphereValidity v = validate_sphere_embedding(*S, *F, exec);
    if (!v.ok())
      throw InternalError(std::string("warp: the ") + what + " embedding is invalid after the final snap of the pairs: " +
                  v.summary());
  }
  rep.seconds = timer.seconds();
  return rep;
}

}  // namespace

nlohmann::json MeshWarpReport::to_json() const {
  return {{"steps", steps},
          {"linear_steps", linear_steps},
          {"retries", retries},
          {"repaired_steps", repaired_steps},
          {"held_vertices", held_vertices},
          {"vertex_steps", vertex_steps},
          {"refused_moves", refused_moves},
          {"relax_moves", relax_moves},
          {"finishing_rounds", finishing_rounds},
          {"max_control_residual", max_control_residual},
          {"step_max_displacement", step_max_displacement}};
}

nlohmann::json WarpReport::to_json() const {
  nlohmann::json rot = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rot.push_back({align.rotation(r, 0), align.rotation(r, 1), align.rotation(r, 2)});
  return {{"pairs", pairs},
          {"radius", radius},
          {"degree", degree},
          {"align", {{"applied", align.applied}, {"note", align.note}, {"angle", align.angle},
                     {"moebius", {align.moebius[0], align.moebius[1], align.moebius[2]}}, {"zoom", align.zoom},
                     {"rms_before", align.rms_before}, {"rms_after", align.rms_after}, {"rotation", rot}}},
          {"source", source.to_json()},
          {"target", target.to_json()},
          {"max_residual", max_residual},
          {"final_residual", final_residual},
          {"seconds", seconds},
          {"warnings", warnings}};
}

WarpReport warp_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src, std::vector<Vec3>& S_tgt,
                           const std::vector<Tri>& F_tgt, const std::vector<FeaturePair>& pairs,
                           const WarpOptions& opt, const Exec& exec) {
  return with_threads(exec, [&] { return warp_in_arena(S_src, F_src, S_tgt, F_tgt, pairs, opt, exec); });
}

}  // namespace mm
