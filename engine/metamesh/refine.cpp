// Paper 3.5 refinement (see refine.hpp for the invariant). One level: group the points by face, pick the
// red faces (> 1 point, not refused before), plan the midpoints and every changed face's children, refuse
// red faces whose plan has a non-positive child and plan again, then commit: append vertices and faces,
// rebuild the twins of the changed region by matching edge keys, and move the points to the children.
#include "engine/metamesh/refine.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "kernels/predicates.hpp"

namespace mm {
namespace {

bool contains(const std::vector<Vec3>& S, const Tri& t, const Vec3& q) {
  return orient_sphere(q, S[t[0]], S[t[1]]) >= 0 && orient_sphere(q, S[t[1]], S[t[2]]) >= 0 &&
         orient_sphere(q, S[t[2]], S[t[0]]) >= 0;
}

// Visibility walk from face f to a face containing q (the edge tried first rotates with the step), then a
// scan of all faces if the budget runs out.
int32_t find_face(const std::vector<Vec3>& S, const std::vector<Tri>& F, const std::vector<int32_t>& twin,
                  const Vec3& q, int32_t f) {
  const int64_t budget = 64 + 4 * static_cast<int64_t>(std::sqrt(static_cast<double>(F.size())));
  for (int64_t step = 0; step < budget; ++step) {
    int exit = -1;
    for (int k = 0; k < 3 && exit < 0; ++k) {
      const int i = static_cast<int>((step + k) % 3);
      if (orient_sphere(q, S[F[f][i]], S[F[f][(i + 1) % 3]]) < 0) exit = i;
    }
    if (exit < 0) return f;
    f = twin[3 * f + exit] / 3;
  }
  for (f = 0; f < static_cast<int32_t>(F.size()); ++f)
    if (contains(S, F[f], q)) return f;
  throw Error("metamesh refinement: a point lies in no face (the spherical mesh is not valid)");
}

uint64_t edge_key(int32_t u, int32_t v) {
  const auto lo = static_cast<uint64_t>(std::min(u, v)), hi = static_cast<uint64_t>(std::max(u, v));
  return lo << 32 | hi;
}

struct Refiner {
  Refiner(std::vector<Vec3>& S_, std::vector<Vec3>& T_, std::vector<Tri>& F_, std::vector<int32_t>& twin_,
          const std::vector<Vec3>& P_, std::vector<int32_t>& loc_)
      : S(S_), T(T_), F(F_), twin(twin_), P(P_), loc(loc_), stuck(F_.size(), 0), mark(F_.size(), 0),
        mid(3 * F_.size(), -1) {}

  std::vector<Vec3>& S;
  std::vector<Vec3>& T;
  std::vector<Tri>& F;
  std::vector<int32_t>& twin;
  const std::vector<Vec3>& P;
  std::vector<int32_t>& loc;
  RefineStats st;

  std::vector<uint8_t> stuck;        // per face: a red split was refused
  std::vector<uint8_t> mark;         // per face: 1 red, 2 changed neighbour, 0 otherwise (between levels)
  std::vector<int32_t> mid;          // per halfedge: midpoint vertex of its edge this level, or -1
  std::vector<int32_t> start, fill, order;  // points grouped by face
  std::vector<int32_t> red, changed, touched, kid_start, kid_id;
  std::vector<Vec3> newS, newT;
  std::vector<Tri> kids;
  std::vector<std::pair<uint64_t, int32_t>> edges;

  const Vec3& pos(int32_t v) const {
    const auto nv = static_cast<int32_t>(S.size());
    return v < nv ? S[v] : newS[v - nv];
  }
  bool positive(const Tri& t) const { return orient_sphere(pos(t[0]), pos(t[1]), pos(t[2])) > 0; }

  void group() {
    const size_t nf = F.size();
    start.assign(nf + 1, 0);
    for (int32_t f : loc) ++start[f + 1];
    for (size_t f = 0; f < nf; ++f) start[f + 1] += start[f];
    fill.assign(start.begin(), start.end() - 1);
    order.resize(loc.size());
    for (size_t p = 0; p < loc.size(); ++p) order[fill[loc[p]]++] = static_cast<int32_t>(p);
  }

  // Children of t (m[i]: midpoint of edge i, or -1) appended to kids; false if one is not positive.
  bool split_face(const Tri& t, const int32_t m[3]) {
    const int n = (m[0] >= 0) + (m[1] >= 0) + (m[2] >= 0);
    if (n == 3) {
      const Tri c[4] = {{m[0], m[1], m[2]}, {t[0], m[0], m[2]}, {m[0], t[1], m[1]}, {m[2], m[1], t[2]}};
      kids.insert(kids.end(), c, c + 4);
      return positive(c[0]) && positive(c[1]) && positive(c[2]) && positive(c[3]);
    }
    if (n == 1) {
      const int i = m[0] >= 0 ? 0 : (m[1] >= 0 ? 1 : 2);
      const int32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      const Tri k[2] = {{a, m[i], c}, {m[i], b, c}};
      kids.insert(kids.end(), k, k + 2);
      return positive(k[0]) && positive(k[1]);
    }
    // Two split edges: the corner at b, and the quad (a, mab, mbc, c) cut along its shorter diagonal
    // (or the other one if that leaves a non-positive triangle).
    const int j = m[0] < 0 ? 0 : (m[1] < 0 ? 1 : 2);
    const int32_t c = t[j], a = t[(j + 1) % 3], b = t[(j + 2) % 3];
    const int32_t mab = m[(j + 1) % 3], mbc = m[(j + 2) % 3];
    const Tri corner{mab, b, mbc};
    const Tri diag_c[2] = {{a, mab, c}, {mab, mbc, c}}, diag_a[2] = {{a, mab, mbc}, {a, mbc, c}};
    const bool prefer_c = (pos(mab) - pos(c)).squaredNorm() <= (pos(a) - pos(mbc)).squaredNorm();
    const Tri* first = prefer_c ? diag_c : diag_a;
    const Tri* second = prefer_c ? diag_a : diag_c;
    const Tri* quad = positive(first[0]) && positive(first[1]) ? first : second;
    kids.push_back(corner);
    kids.insert(kids.end(), quad, quad + 2);
    return positive(corner) && positive(quad[0]) && positive(quad[1]);
  }

  // Plans the level for the current red faces; on a non-positive child, marks the responsible red faces
  // stuck, undoes the plan and returns false.
  bool plan() {
    const auto nv = static_cast<int32_t>(S.size());
    newS.clear();
    newT.clear();
    touched.clear();
    changed.clear();
    kids.clear();
    kid_start.clear();
    for (int32_t f : red) mark[f] = 1;
    for (int32_t f : red) {
      changed.push_back(f);
      for (int i = 0; i < 3; ++i) {
        const int32_t h = 3 * f + i, g = twin[h];
        if (mid[h] < 0) {
          const int32_t a = F[f][i], b = F[f][(i + 1) % 3];
          mid[h] = mid[g] = nv + static_cast<int32_t>(newS.size());
          newS.push_back(snap_to_sphere(S[a] + S[b]));
          newT.push_back(0.5 * (T[a] + T[b]));
          touched.push_back(h);
          touched.push_back(g);
        }
        if (mark[g / 3] == 0) {
          mark[g / 3] = 2;
          changed.push_back(g / 3);
        }
      }
    }
    std::sort(changed.begin(), changed.end());
    bool ok = true;
    for (int32_t f : changed) {
      kid_start.push_back(static_cast<int32_t>(kids.size()));
      const int32_t m[3] = {mid[3 * f], mid[3 * f + 1], mid[3 * f + 2]};
      if (split_face(F[f], m)) continue;
      ok = false;
      if (mark[f] == 1) {
        st.refused_splits += !stuck[f];
        stuck[f] = 1;
      } else {
        for (int i = 0; i < 3; ++i) {
          const int32_t g = twin[3 * f + i] / 3;
          if (m[i] >= 0 && mark[g] == 1) {
            st.refused_splits += !stuck[g];
            stuck[g] = 1;
          }
        }
      }
    }
    kid_start.push_back(static_cast<int32_t>(kids.size()));
    if (!ok) {
      for (int32_t h : touched) mid[h] = -1;
      for (int32_t f : changed) mark[f] = 0;
    }
    return ok;
  }

  void commit(const Exec& exec) {
    S.insert(S.end(), newS.begin(), newS.end());
    T.insert(T.end(), newT.begin(), newT.end());
    for (int32_t h : touched) mid[h] = -1;
    // Halfedges of unchanged faces that face the changed region keep their index; match them too.
    edges.clear();
    for (int32_t f : changed)
      for (int i = 0; i < 3; ++i) {
        const int32_t g = twin[3 * f + i];
        if (mark[g / 3] == 0) edges.emplace_back(edge_key(F[f][i], F[f][(i + 1) % 3]), g);
      }
    kid_id.resize(kids.size());
    for (size_t k = 0; k < changed.size(); ++k)
      for (int32_t j = kid_start[k]; j < kid_start[k + 1]; ++j) {
        if (j == kid_start[k]) {
          kid_id[j] = changed[k];
          F[changed[k]] = kids[j];
        } else {
          kid_id[j] = static_cast<int32_t>(F.size());
          F.push_back(kids[j]);
        }
      }
    twin.resize(3 * F.size(), -1);
    mid.resize(3 * F.size(), -1);
    stuck.resize(F.size(), 0);
    mark.resize(F.size(), 0);
    for (int32_t c : kid_id)
      for (int e = 0; e < 3; ++e) edges.emplace_back(edge_key(F[c][e], F[c][(e + 1) % 3]), 3 * c + e);
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size(); i += 2) {
      const int32_t h = edges[i].second, g = i + 1 < edges.size() ? edges[i + 1].second : -1;
      if (g < 0 || edges[i + 1].first != edges[i].first ||
          (i + 2 < edges.size() && edges[i + 2].first == edges[i].first) ||
          F[h / 3][h % 3] != F[g / 3][(g % 3 + 1) % 3])
        throw Error("metamesh refinement: edge (" + std::to_string(edges[i].first >> 32) + ", " +
                    std::to_string(edges[i].first & 0xffffffffu) + ") is not shared by exactly two faces");
      twin[h] = g;
      twin[g] = h;
    }
    // Points of each changed face go to the child that contains them.
    std::atomic<int64_t> walked{0};
    auto body = [&](size_t lo, size_t hi) {
      for (size_t k = lo; k < hi; ++k) {
        const int32_t f = changed[k];
        for (int32_t s = start[f]; s < start[f + 1]; ++s) {
          const int32_t p = order[s];
          int32_t found = -1;
          for (int32_t j = kid_start[k]; j < kid_start[k + 1] && found < 0; ++j)
            if (contains(S, F[kid_id[j]], P[p])) found = kid_id[j];
          if (found < 0) {
            found = find_face(S, F, twin, P[p], kid_id[kid_start[k]]);
            ++walked;
          }
          loc[p] = found;
        }
      }
    };
    mm::for_range(exec, size_t{0}, changed.size(), 256, body);
    st.walked_points += walked;
    st.red_splits += static_cast<int64_t>(red.size());
    st.green_splits += static_cast<int64_t>(changed.size() - red.size());
    for (int32_t f : changed) mark[f] = 0;
  }
};

}  // namespace

RefineStats refine_faces(std::vector<Vec3>& S, std::vector<Vec3>& T, std::vector<Tri>& F,
                         std::vector<int32_t>& twin, const std::vector<Vec3>& P, std::vector<int32_t>& loc,
                         std::vector<int32_t> faces, const Exec& exec) {
  if (T.size() != S.size() || twin.size() != 3 * F.size() || loc.size() != P.size())
    throw Error("refine_faces: array sizes do not match");
  Refiner r(S, T, F, twin, P, loc);
  r.group();
  r.red = std::move(faces);
  while (!r.red.empty() && !r.plan())
    r.red.erase(std::remove_if(r.red.begin(), r.red.end(), [&](int32_t f) { return r.stuck[f] != 0; }),
                r.red.end());
  if (!r.red.empty()) {
    r.commit(exec);
    r.st.levels = 1;
  }
  return r.st;
}

RefineStats refine_to_separate(std::vector<Vec3>& S, std::vector<Vec3>& T, std::vector<Tri>& F,
                               std::vector<int32_t>& twin, const std::vector<Vec3>& P,
                               std::vector<int32_t>& loc, int32_t max_depth, const Exec& exec) {
  if (T.size() != S.size() || twin.size() != 3 * F.size() || loc.size() != P.size())
    throw Error("refine_to_separate: array sizes do not match");
  Refiner r(S, T, F, twin, P, loc);
  for (int32_t level = 0; level < max_depth; ++level) {
    r.group();
    r.red.clear();
    for (size_t f = 0; f < F.size(); ++f)
      if (r.start[f + 1] - r.start[f] > 1 && !r.stuck[f]) r.red.push_back(static_cast<int32_t>(f));
    while (!r.red.empty() && !r.plan())
      r.red.erase(std::remove_if(r.red.begin(), r.red.end(), [&](int32_t f) { return r.stuck[f] != 0; }),
                  r.red.end());
    if (r.red.empty()) break;
    r.commit(exec);
    ++r.st.levels;
  }
  r.group();
  for (size_t f = 0; f < F.size(); ++f) r.st.faces_over += r.start[f + 1] - r.start[f] > 1;
  return r.st;
}

}  // namespace mm
