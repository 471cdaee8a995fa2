// Paper 3.4: stepwise RBF warping of both spherical embeddings toward the pairs' midpoints, with fold-over
// checks after every step (see warp.hpp for the scheme and its invariant).
#include "engine/warp/warp.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/core/timer.hpp"
#include "engine/warp/rbf_fit.hpp"
#include "kernels/predicates.hpp"
#include "kernels/rbf.hpp"

namespace mm {

namespace {

// The point the fraction t of the great-circle arc from a to b (unit vectors, not antipodal).
Vec3 slerp(const Vec3& a, const Vec3& b, double t) {
  const double theta = std::atan2(a.cross(b).norm(), a.dot(b));
  if (theta < 1e-12) return b;
  return snap_to_sphere((std::sin((1.0 - t) * theta) * a + std::sin(t * theta) * b) / std::sin(theta));
}

// Local repair of a folded step: every vertex (not a control) of a non-positive face keeps its position
// of before the step, repeated until no face is non-positive. Fails (false) when more than `limit`
// vertices would be held or a bad face has no vertex left to hold. Serial, in face order: deterministic.
bool hold_folded(const std::vector<Vec3>& S, std::vector<Vec3>& next, const std::vector<Tri>& F,
                 const std::vector<uint8_t>& is_ctrl, std::vector<uint8_t>& held, int64_t limit, int64_t& count) {
  held.assign(S.size(), 0);
  count = 0;
  for (bool bad = true; bad;) {
    bad = false;
    bool changed = false;
    for (const Tri& t : F) {
      if (orient_sphere(next[t[0]], next[t[1]], next[t[2]]) > 0) continue;
      bad = true;
      for (int32_t v : t)
        if (!is_ctrl[v] && !held[v]) {
          held[v] = 1;
          next[v] = S[v];
          changed = true;
          ++count;
        }
    }
    if (bad && (!changed || count > limit)) return false;
  }
  return true;
}

void warp_one(std::vector<Vec3>& S, const std::vector<Tri>& F, const std::vector<int32_t>& ctrl,
              const std::vector<Vec3>& goal, const WarpOptions& opt, const char* side, MeshWarpReport& rep) {
  const size_t n = ctrl.size();
  std::vector<Vec3> next(S.size()), c(n), d(n);
  std::vector<uint8_t> is_ctrl(S.size(), 0), held;
  for (int32_t v : ctrl) is_ctrl[v] = 1;
  const int64_t hold_limit = opt.max_held_fraction > 0.0
      ? std::max<int64_t>(64, static_cast<int64_t>(opt.max_held_fraction * static_cast<double>(S.size())))
      : 0;
  RbfField field;
  field.radius = opt.radius;
  int64_t left = opt.steps;  // steps left at the current step size
  while (left > 0) {
    for (size_t i = 0; i < n; ++i) {
      c[i] = S[ctrl[i]];
      d[i] = (left == 1 ? goal[i] : slerp(c[i], goal[i], 1.0 / static_cast<double>(left))) - c[i];
    }
    rbf_fit(c, d, field, opt.degree);
    const double moved = rbf_displace(field, S, next, opt.exec);
    SphereValidity v = validate_sphere_embedding(next, F, opt.exec);
    int64_t count = 0;
    if (!v.ok() && hold_limit > 0 && hold_folded(S, next, F, is_ctrl, held, hold_limit, count)) {
      v = validate_sphere_embedding(next, F, opt.exec);
      if (v.ok()) {
        ++rep.repaired_steps;
        rep.held_vertices += count;
      }
    }
    if (v.ok()) {
      S.swap(next);
      --left;
      ++rep.steps;
      rep.step_max_displacement.push_back(moved);
      continue;
    }
    if (rep.retries == opt.max_retries) {
      std::ostringstream s;
      s << "warp: the " << side << " embedding folds over at step " << rep.steps + 1 << " (" << left
        << " steps left) even after " << rep.retries << " step halvings: " << v.summary();
      if (v.first_bad_face >= 0) {
        const Tri& t = F[v.first_bad_face];
        s << "; that face has vertices " << t[0] << ", " << t[1] << ", " << t[2];
        for (size_t i = 0; i < n; ++i)
          if (ctrl[i] == t[0] || ctrl[i] == t[1] || ctrl[i] == t[2]) s << " (vertex " << ctrl[i] << " is control " << i << ")";
      }
      s << "; try more steps or a larger radius (now " << opt.radius << ")";
      throw Error(s.str());
    }
    ++rep.retries;
    left *= 2;
  }
}

void check_valid(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Exec& exec, const char* what) {
  const SphereValidity v = validate_sphere_embedding(S, F, exec);
  if (!v.ok()) throw InputError(std::string("warp: ") + what + " is not a valid spherical embedding: " + v.summary());
}

}  // namespace

nlohmann::json MeshWarpReport::to_json() const {
  return {{"steps", steps},
          {"retries", retries},
          {"repaired_steps", repaired_steps},
          {"held_vertices", held_vertices},
          {"step_max_displacement", step_max_displacement}};
}

nlohmann::json WarpReport::to_json() const {
  nlohmann::json rot = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rot.push_back({align.rotation(r, 0), align.rotation(r, 1), align.rotation(r, 2)});
  return {{"pairs", pairs},
          {"radius", radius},
          {"degree", degree},
          {"align", {{"applied", align.applied}, {"note", align.note}, {"angle", align.angle},
                     {"rms_before", align.rms_before}, {"rms_after", align.rms_after}, {"rotation", rot}}},
          {"source", source.to_json()},
          {"target", target.to_json()},
          {"max_residual", max_residual},
          {"seconds", seconds},
          {"warnings", warnings}};
}

WarpReport warp_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src, std::vector<Vec3>& S_tgt,
                           const std::vector<Tri>& F_tgt, const std::vector<FeaturePair>& pairs,
                           const WarpOptions& opt) {
  const Timer timer;
  if (!(opt.radius > 0.0)) throw InputError("warp: radius must be > 0, got " + std::to_string(opt.radius));
  if (opt.steps < 1 || opt.steps > 1000)
    throw InputError("warp: steps must be in 1..1000, got " + std::to_string(opt.steps));
  if (!(opt.max_held_fraction >= 0.0 && opt.max_held_fraction <= 1.0))
    throw InputError("warp: max_held_fraction must be in [0, 1], got " + std::to_string(opt.max_held_fraction));
  if (opt.degree != 0 && opt.degree != 1)
    throw InputError("warp: polynomial degree must be 0 or 1, got " + std::to_string(opt.degree));
  if (opt.max_retries < 0 || opt.max_retries > 20)
    throw InputError("warp: max_retries must be in 0..20, got " + std::to_string(opt.max_retries));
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
  check_valid(S_src, F_src, opt.exec, "the source sphere");
  check_valid(S_tgt, F_tgt, opt.exec, "the target sphere");

  WarpReport rep;
  rep.pairs = static_cast<int32_t>(n);
  rep.radius = opt.radius;
  rep.degree = opt.degree;
  if (opt.align)
    rep.align = align_embeddings(S_src, F_src, S_tgt, pairs, opt.exec);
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

  if (n > 0) {
    warp_one(S_src, F_src, cs, goal, opt, "source", rep.source);
    warp_one(S_tgt, F_tgt, ct, goal, opt, "target", rep.target);
  }
  for (size_t i = 0; i < n; ++i) {
    rep.max_residual = std::max(rep.max_residual, (S_src[cs[i]] - S_tgt[ct[i]]).norm());
    S_src[cs[i]] = S_tgt[ct[i]] = goal[i];
  }
  for (const auto& [S, F, what] : {std::tuple{&S_src, &F_src, "source"}, std::tuple{&S_tgt, &F_tgt, "target"}}) {
    const SphereValidity v = validate_sphere_embedding(*S, *F, opt.exec);
    if (!v.ok())
      throw Error(std::string("warp: the ") + what + " embedding is invalid after the final snap of the pairs: " +
                  v.summary());
  }
  rep.seconds = timer.seconds();
  return rep;
}

}  // namespace mm
