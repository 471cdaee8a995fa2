// Local smoothing of the in-between frames where they intersect themselves; see untangle.hpp.
#include "engine/morph/untangle.hpp"

#include <algorithm>

#include "engine/check/surface_defects.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "engine/metamesh/face_grid.hpp"

namespace mm {
namespace {

using Pair = std::pair<int32_t, int32_t>;

// Each vertex's neighbours, sorted, once each.
std::vector<std::vector<int32_t>> vertex_rings(size_t n, const std::vector<Tri>& F) {
  std::vector<std::vector<int32_t>> ring(n);
  for (const Tri& t : F)
    for (int i = 0; i < 3; ++i) ring[t[i]].push_back(t[(i + 1) % 3]), ring[t[i]].push_back(t[(i + 2) % 3]);
  for (std::vector<int32_t>& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return ring;
}

// The intersecting pairs of (X, F) with a dirty face, sorted, all of them (the same as those of a count
// over the whole mesh): the candidates are the dirty faces and the faces whose box meets one of theirs
// (a grid of the dirty faces' boxes, rounded outwards), counted as one face set.
std::vector<Pair> pairs_of_dirty(const std::vector<Vec3>& X, const std::vector<Tri>& F,
                                 const std::vector<uint8_t>& dirty, const Exec& exec) {
  auto box = [&](int32_t f, Vec3& lo, Vec3& hi) {
    const Tri& t = F[f];
    lo = X[t[0]].cwiseMin(X[t[1]]).cwiseMin(X[t[2]]), hi = X[t[0]].cwiseMax(X[t[1]]).cwiseMax(X[t[2]]);
  };
  const int32_t n = static_cast<int32_t>(F.size());
  std::vector<uint8_t> skip(F.size());
  double extent = 0.0;
  int64_t count = 0;
  Vec3 lo, hi;
  for (int32_t f = 0; f < n; ++f) {
    skip[f] = !dirty[f];
    if (dirty[f]) box(f, lo, hi), extent += (hi - lo).maxCoeff(), ++count;
  }
  if (count == 0) return {};
  std::vector<Tri> sub;
  std::vector<int32_t> global;
  if (2 * count > n) {  // most faces: the whole mesh
    sub = F, global.resize(F.size());
    for (int32_t f = 0; f < n; ++f) global[f] = f;
  } else {
    FaceGrid grid;
    grid.build(4.0 * std::max(extent / static_cast<double>(count), 1e-300), n, skip, box);
    for (int32_t f = 0; f < n; ++f) {
      box(f, lo, hi);
      bool near = false;
      grid.query(lo, hi, [&](int32_t) { near = true; });
      if (near) sub.push_back(F[f]), global.push_back(f);
    }
  }
  std::vector<Pair> p, out;
  count_self_intersections(X, sub, exec, &p);
  for (const Pair& q : p) {
    const Pair g = {global[q.first], global[q.second]};
    if (dirty[g.first] || dirty[g.second]) out.push_back(g);
  }
  return out;
}

double ease(double t) {
  const double x = std::min(t, 1.0 - t) / Untangle::kTau;
  return x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x);
}

}  // namespace

nlohmann::json UntangleReport::to_json() const {
  return {{"skipped", skipped}, {"rounds", rounds}, {"vertices", vertices}, {"pairs_before", pairs_before},
          {"pairs_after", pairs_after}, {"seconds", seconds}};
}

Untangle::Untangle(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
                   const Frames& frames, const Exec& exec) {
  const Timer timer;
  if (F.size() > kMaxFaces) {
    report_.skipped = true;
    return;
  }
  const std::vector<std::vector<int32_t>> ring = vertex_rings(P0.size(), F);
  // The faces that intersect at an end: the inputs' own intersections, in pieces, which no correction is
  // asked to remove (a pair with one of them is theirs).
  std::vector<uint8_t> at_end[2];
  for (int e = 0; e < 2; ++e) {
    std::vector<Pair> pairs;
    at_end[e].assign(F.size(), 0);
    count_self_intersections(e ? P1 : P0, F, exec, &pairs);
    for (const Pair& p : pairs) at_end[e][p.first] = at_end[e][p.second] = 1;
  }

  const std::vector<double> ts = {1 / 32., 1 / 16., 1 / 8., 2 / 8., 3 / 8., 4 / 8., 5 / 8., 6 / 8., 7 / 8.,
                                  15 / 16., 31 / 32.};
  std::vector<std::vector<Vec3>> raw;
  frames(ts, raw);
  // Per sample time: every intersecting pair of the corrected frame (sorted), and the new ones among them.
  std::vector<std::vector<Pair>> all(ts.size()), found(ts.size());
  std::vector<uint8_t> dirty(F.size(), 1);  // faces a corner of which the last round moved: all at first
  // The pairs of every sample time under the current rounds: those of the dirty faces counted again, the
  // others kept; the new ones into found; their number.
  auto count = [&] {
    mm::for_range(exec, size_t{0}, ts.size(), 1, [&](size_t lo, size_t hi) {
      for (size_t k = lo; k < hi; ++k) {
        std::vector<Vec3> X = raw[k];
        apply(ts[k], X);
        std::vector<Pair> kept;
        for (const Pair& p : all[k])
          if (!dirty[p.first] && !dirty[p.second]) kept.push_back(p);
        const std::vector<Pair> again = pairs_of_dirty(X, F, dirty, exec);
        all[k].clear();
        std::merge(kept.begin(), kept.end(), again.begin(), again.end(), std::back_inserter(all[k]));
        found[k].clear();
        const std::vector<uint8_t>& own = at_end[ts[k] < 0.5 ? 0 : 1];  // the nearer end's
        for (const Pair& p : all[k])
          if (!own[p.first] && !own[p.second]) found[k].push_back(p);
      }
    });
    int64_t total = 0;
    for (const std::vector<Pair>& p : found) total += static_cast<int64_t>(p.size());
    return total;
  };

  std::vector<std::vector<int32_t>> rounds;
  int64_t total = count(), best = total;
  report_.pairs_before = total;
  size_t keep = 0;
  std::vector<uint8_t> in(P0.size());
  for (int32_t since = 0; total > 0 && static_cast<int32_t>(rounds.size()) < kMaxRounds && since < kPatience;) {
    std::fill(in.begin(), in.end(), 0);
    std::vector<int32_t> region;
    auto add = [&](int32_t v) {
      if (!in[v]) in[v] = 1, region.push_back(v);
    };
    for (const std::vector<Pair>& p : found)
      for (const Pair& q : p)
        for (int32_t f : {q.first, q.second})
          for (int32_t v : F[f]) add(v);
    const int32_t grow = 1 + static_cast<int32_t>(rounds.size()) / 3;
    for (int32_t g = 0, begin = 0; g < grow; ++g) {
      const int32_t end = static_cast<int32_t>(region.size());
      for (int32_t i = begin; i < end; ++i)
        for (int32_t u : ring[region[i]]) add(u);
      begin = end;
    }
    std::sort(region.begin(), region.end());
    for (size_t f = 0; f < F.size(); ++f) dirty[f] = in[F[f][0]] || in[F[f][1]] || in[F[f][2]];
    rounds.push_back(std::move(region));
    set_rounds(rounds, ring);
    total = count();
    if (total < best) {
      best = total, keep = rounds.size(), since = 0;
    } else {
      ++since;
    }
  }
  rounds.resize(keep);
  set_rounds(rounds, ring);
  report_.rounds = static_cast<int32_t>(keep);
  report_.vertices = static_cast<int64_t>(verts_.size());
  report_.pairs_after = best;
  report_.seconds = timer.seconds();
}

void Untangle::set_rounds(const std::vector<std::vector<int32_t>>& rounds,
                          const std::vector<std::vector<int32_t>>& ring) {
  verts_.clear();
  for (const std::vector<int32_t>& r : rounds) verts_.insert(verts_.end(), r.begin(), r.end());
  std::sort(verts_.begin(), verts_.end());
  verts_.erase(std::unique(verts_.begin(), verts_.end()), verts_.end());
  auto local = [&](int32_t v) {
    const auto it = std::lower_bound(verts_.begin(), verts_.end(), v);
    return it != verts_.end() && *it == v ? static_cast<int32_t>(it - verts_.begin()) : -1 - v;
  };
  nbr_offset_.assign(1, 0);
  nbr_.clear();
  for (int32_t v : verts_) {
    for (int32_t u : ring[v]) nbr_.push_back(local(u));
    nbr_offset_.push_back(static_cast<int32_t>(nbr_.size()));
  }
  rounds_.clear();
  for (const std::vector<int32_t>& r : rounds) {
    std::vector<int32_t> l(r.size());
    for (size_t i = 0; i < r.size(); ++i) l[i] = local(r[i]);
    rounds_.push_back(std::move(l));
  }
}

void Untangle::smooth(const std::vector<Vec3>& X, std::vector<Vec3>& local) const {
  local.resize(verts_.size());
  for (size_t i = 0; i < verts_.size(); ++i) local[i] = X[verts_[i]];
  std::vector<Vec3> next;
  for (const std::vector<int32_t>& set : rounds_) {
    next.resize(set.size());
    for (int32_t it = 0; it < kIterations; ++it) {
      for (size_t j = 0; j < set.size(); ++j) {
        const int32_t i = set[j], lo = nbr_offset_[i], hi = nbr_offset_[i + 1];
        Vec3 sum = Vec3::Zero();
        for (int32_t e = lo; e < hi; ++e) sum += nbr_[e] >= 0 ? local[nbr_[e]] : X[-1 - nbr_[e]];
        next[j] = 0.5 * local[i] + 0.5 * (sum / static_cast<double>(hi - lo));
      }
      for (size_t j = 0; j < set.size(); ++j) local[set[j]] = next[j];
    }
  }
}

void Untangle::apply(double t, std::vector<Vec3>& X) const {
  if (rounds_.empty() || !(t > 0.0 && t < 1.0)) return;
  const double s = ease(t);
  std::vector<Vec3> local;
  smooth(X, local);
  for (size_t i = 0; i < verts_.size(); ++i) X[verts_[i]] += s * (local[i] - X[verts_[i]]);
}

}  // namespace mm
