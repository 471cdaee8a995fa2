// The cells of the overlay graph (engine/metamesh/overlay_graph.hpp), triangulated.
//
// 1. The rotation at every node: its neighbours in counter-clockwise order. At a crossing of source arc
//    u -> v with target arc p -> q: toward v, toward whichever of p, q lies left of u -> v, toward u, the
//    other. At an input vertex inside a face of the other embedding: its own ring order. At the other
//    input vertices (inside an edge of the other embedding, or at one of its vertices): an exact angular
//    sort of the edge directions, each given by the far end of its input edge; two input edges leaving in
//    the same direction (a shared arc) are one overlay edge.
// 2. The faces: the face left of n -> m continues with m -> w, w the neighbour just before n in m's
//    counter-clockwise order. Each cell is emitted by its lowest directed edge (slot), counted first and
//    written at the prefix sums, so the face order does not depend on the schedule.
// 3. Each cell is convex; a corner is a vertex where the boundary turns (not two pieces of one input
//    edge, and not two collinear input edges through an input vertex: orient_sphere == 0). Ears are cut
//    at corners only, the best-shaped first, so every triangle has three non-collinear corners.
#include <algorithm>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/metamesh/overlay_graph.hpp"
#include "kernels/predicates.hpp"

namespace mm {
namespace {

// One direction out of a node: the neighbour, the source and target edges it runs along (-1: none),
// and the far end of such an input edge, which gives the direction exactly.
struct Dir {
  int32_t nbr = -1, ea = -1, eb = -1;
  const Vec3* far = nullptr;
};

// Angular order around x, exactly: first the directions along ref or left of it, then the others, each
// half counter-clockwise. `w` is a direction not collinear with ref.
struct AroundPoint {
  const Vec3 *x, *ref, *w;
  int half(const Vec3& d) const {
    const int s = orient_sphere(*x, *ref, d);
    if (s != 0) return s > 0 ? 1 : 3;
    return orient_sphere(*x, *w, *ref) == orient_sphere(*x, *w, d) ? 0 : 2;  // along ref, or opposite
  }
  bool operator()(const Dir& a, const Dir& b) const {
    const int ha = half(*a.far), hb = half(*b.far);
    if (ha != hb) return ha < hb;
    return (ha == 1 || ha == 3) && orient_sphere(*x, *a.far, *b.far) > 0;
  }
};

class Cells {
 public:
  Cells(const OverlayGraph& g, const std::vector<Vec3>& S) : g_(g), A_(*g.A), B_(*g.B), S_(S) {
    na_ = static_cast<int32_t>(g.a_in_b.size());
    b_of_node_.assign(g.first_crossing, -1);
    for (size_t j = 0; j < g.node_of_b.size(); ++j)
      if (g.node_of_b[j] >= na_) b_of_node_[g.node_of_b[j]] = static_cast<int32_t>(j);
  }

  std::vector<Tri> run(const Exec& exec) {
    directions();
    const int32_t nn = g_.num_nodes;
    deg_.resize(nn);
    mm::for_range(exec, int32_t{0}, nn, 2048, [&](int32_t lo, int32_t hi) {
      std::vector<Dir> tmp;
      for (int32_t n = lo; n < hi; ++n) deg_[n] = order(n, tmp);
    });
    const int64_t ns = off_[nn];
    twin_.assign(ns, -1);
    next_.assign(ns, -1);
    node_of_.assign(ns, -1);
    mm::for_range(exec, int32_t{0}, nn, 2048, [&](int32_t lo, int32_t hi) {
      for (int32_t n = lo; n < hi; ++n) link(n);
    });
    // Cells: counted per owning slot, then written at the prefix sums.
    std::vector<int64_t> count(ns + 1, 0);
    mm::for_range(exec, int64_t{0}, ns, 8192, [&](int64_t lo, int64_t hi) {
      std::vector<int64_t> cyc;
      for (int64_t s = lo; s < hi; ++s) count[s + 1] = cell(s, cyc) ? static_cast<int64_t>(cyc.size()) - 2 : 0;
    });
    for (int64_t s = 0; s < ns; ++s) count[s + 1] += count[s];
    std::vector<Tri> F(count[ns]);
    mm::for_range(exec, int64_t{0}, ns, 8192, [&](int64_t lo, int64_t hi) {
      std::vector<int64_t> cyc;
      std::vector<int32_t> poly;
      std::vector<uint8_t> corner;
      for (int64_t s = lo; s < hi; ++s)
        if (count[s + 1] > count[s]) {
          cell(s, cyc);
          triangulate(cyc, poly, corner, F.data() + count[s]);
        }
    });
    return F;
  }

 private:
  const Vec3* point(int32_t n) const {  // the node's exact point (an input vertex), nullptr for a crossing
    if (n < na_) return &(*A_.S)[n];
    if (n < g_.first_crossing) return &(*B_.S)[b_of_node_[n]];
    return nullptr;
  }

  template <class F>
  void each_segment(F&& f) const {
    for (int32_t e = 0; e < A_.num_edges(); ++e)
      for (int64_t k = g_.chain_a_offset[e]; k + 1 < g_.chain_a_offset[e + 1]; ++k)
        f(g_.chain_a[k], g_.chain_a[k + 1], e, -1);
    for (int32_t e = 0; e < B_.num_edges(); ++e)
      for (int64_t k = g_.chain_b_offset[e]; k + 1 < g_.chain_b_offset[e + 1]; ++k)
        f(g_.chain_b[k], g_.chain_b[k + 1], -1, e);
  }

  // Both directions of every chain segment, CSR by node (off_).
  void directions() {
    const int32_t nn = g_.num_nodes;
    off_.assign(nn + 1, 0);
    each_segment([&](int32_t m, int32_t n, int32_t, int32_t) { ++off_[m + 1], ++off_[n + 1]; });
    for (int32_t n = 0; n < nn; ++n) off_[n + 1] += off_[n];
    dir_.resize(off_[nn]);
    std::vector<int64_t> fill(off_.begin(), off_.end() - 1);
    each_segment([&](int32_t m, int32_t n, int32_t ea, int32_t eb) {
      const Vec3* lo = ea >= 0 ? &(*A_.S)[A_.ends[ea][0]] : &(*B_.S)[B_.ends[eb][0]];
      const Vec3* hi = ea >= 0 ? &(*A_.S)[A_.ends[ea][1]] : &(*B_.S)[B_.ends[eb][1]];
      dir_[fill[m]++] = Dir{n, ea, eb, hi};
      dir_[fill[n]++] = Dir{m, ea, eb, lo};
    });
  }

  // Orders node n's directions counter-clockwise in place (shared arcs merged); returns their count.
  int32_t order(int32_t n, std::vector<Dir>& tmp) {
    Dir* d = dir_.data() + off_[n];
    const int32_t k = static_cast<int32_t>(off_[n + 1] - off_[n]);
    if (n >= g_.first_crossing) return order_crossing(n, d, k);
    if (n < na_ && g_.a_in_b[n].kind == Where::Face) return order_ring(A_, n, true, d, k, tmp);
    if (n >= na_ && g_.b_in_a[b_of_node_[n]].kind == Where::Face) return order_ring(B_, b_of_node_[n], false, d, k, tmp);
    return order_exact(n, d, k);
  }

  int32_t order_crossing(int32_t n, Dir* d, int32_t k) const {
    if (k != 4) throw Error("overlay: crossing node " + std::to_string(n) + " has " + std::to_string(k) + " edges");
    const int32_t c = n - g_.first_crossing;
    const auto [ea, eb] = g_.crossing_edges[c];
    const int32_t next_a = g_.chain_a[g_.chain_a_offset[ea] + g_.crossing_at[c][0] + 1];
    const int32_t next_b = g_.chain_b[g_.chain_b_offset[eb] + g_.crossing_at[c][1] + 1];
    Dir fa, ba, fb, bb;
    for (int32_t i = 0; i < 4; ++i) {
      if (d[i].ea >= 0)
        (d[i].nbr == next_a ? fa : ba) = d[i];
      else
        (d[i].nbr == next_b ? fb : bb) = d[i];
    }
    const bool q_left = orient_sphere((*A_.S)[A_.ends[ea][0]], (*A_.S)[A_.ends[ea][1]], (*B_.S)[B_.ends[eb][1]]) > 0;
    d[0] = fa, d[1] = q_left ? fb : bb, d[2] = ba, d[3] = q_left ? bb : fb;
    return 4;
  }

  // Vertex v of M inside a face of the other embedding: only M's edges meet here, in M's ring order.
  int32_t order_ring(const ArcMesh& M, int32_t v, bool source, Dir* d, int32_t k, std::vector<Dir>& tmp) const {
    tmp.assign(d, d + k);
    const int32_t h0 = M.out[v];
    int32_t h = h0, m = 0;
    do {
      const int32_t e = M.edge[h];
      for (const Dir& t : tmp)
        if ((source ? t.ea : t.eb) == e && m < k) d[m++] = t;
      h = M.ccw(h);
    } while (h != h0);
    if (m != k) throw Error("overlay: the ring of an input vertex and its chains disagree");
    return k;
  }

  // An input vertex on an edge or at a vertex of the other embedding: exact angular sort.
  int32_t order_exact(int32_t n, Dir* d, int32_t k) const {
    const Vec3* x = point(n);
    const Vec3* w = nullptr;
    for (int32_t i = 1; i < k && !w; ++i)
      if (orient_sphere(*x, *d[0].far, *d[i].far) != 0) w = d[i].far;
    if (!w) throw Error("overlay: every edge at node " + std::to_string(n) + " is collinear");
    const AroundPoint cmp{x, d[0].far, w};
    std::sort(d, d + k, cmp);
    int32_t m = 0;
    for (int32_t i = 0; i < k; ++i) {
      if (m > 0 && !cmp(d[m - 1], d[i])) {  // the same direction as the previous one: a shared arc
        if (d[m - 1].nbr != d[i].nbr)
          throw Error("overlay: node " + std::to_string(n) + ": two collinear edges end at different nodes");
        if (d[m - 1].ea < 0) d[m - 1].ea = d[i].ea;
        if (d[m - 1].eb < 0) d[m - 1].eb = d[i].eb;
        continue;
      }
      d[m++] = d[i];
    }
    return m;
  }

  // twin_ and next_ of node n's slots.
  void link(int32_t n) {
    for (int64_t s = off_[n]; s < off_[n] + deg_[n]; ++s) {
      node_of_[s] = n;
      const int32_t m = dir_[s].nbr;
      for (int64_t t = off_[m]; t < off_[m] + deg_[m]; ++t)
        if (dir_[t].nbr == n) {
          twin_[s] = t;
          next_[s] = off_[m] + (t - off_[m] + deg_[m] - 1) % deg_[m];
        }
      if (twin_[s] < 0) throw Error("overlay: edge " + std::to_string(n) + " -> " + std::to_string(m) + " has no twin");
    }
  }

  // The slots of the cell left of slot s0 into cyc; true when s0 is its lowest slot (its owner).
  bool cell(int64_t s0, std::vector<int64_t>& cyc) const {
    cyc.clear();
    if (node_of_[s0] < 0) return false;  // a slot freed by a merged shared arc
    int64_t s = s0;
    do {
      if (s < s0) return false;
      cyc.push_back(s);
      s = next_[s];
      if (cyc.size() > 100000) throw Error("overlay: a cell does not close");
    } while (s != s0);
    return true;
  }

  // 4 sqrt(3) area / sum of squared edges of the chord triangle: 1 equilateral, 0 degenerate.
  double shape(int32_t a, int32_t b, int32_t c) const {
    const Vec3 &p = S_[a], &q = S_[b], &r = S_[c];
    const double e2 = (q - p).squaredNorm() + (r - q).squaredNorm() + (p - r).squaredNorm();
    return e2 > 0 ? 3.4641016151377544 * (q - p).cross(r - p).norm() / e2 : 0.0;
  }

  void triangulate(const std::vector<int64_t>& cyc, std::vector<int32_t>& poly, std::vector<uint8_t>& corner,
                   Tri* out) const {
    const int32_t m = static_cast<int32_t>(cyc.size());
    poly.resize(m);
    corner.resize(m);
    int32_t corners = 0;
    for (int32_t i = 0; i < m; ++i) {
      const Dir& to = dir_[cyc[i]];
      const Dir& back = dir_[twin_[cyc[(i + m - 1) % m]]];  // from this vertex back along the incoming edge
      bool flat = (to.ea >= 0 && to.ea == back.ea) || (to.eb >= 0 && to.eb == back.eb);
      poly[i] = node_of_[cyc[i]];
      const Vec3* x = point(poly[i]);
      if (!flat && x) flat = orient_sphere(*x, *back.far, *to.far) == 0;
      corner[i] = !flat;
      corners += !flat;
    }
    if (corners < 3) throw Error("overlay: a cell has " + std::to_string(corners) + " corners");
    for (int32_t k = m; k > 3; --k) {
      int32_t best = -1;
      double best_shape = -1.0;
      for (int32_t i = 0; i < k; ++i) {
        if (!corner[i]) continue;
        const double q = shape(poly[(i + k - 1) % k], poly[i], poly[(i + 1) % k]);
        if (q > best_shape) best_shape = q, best = i;
      }
      const int32_t p = (best + k - 1) % k, q = (best + 1) % k;
      *out++ = {poly[p], poly[best], poly[q]};
      corner[p] = corner[q] = 1;  // they now turn onto the new diagonal
      poly.erase(poly.begin() + best);
      corner.erase(corner.begin() + best);
    }
    *out = {poly[0], poly[1], poly[2]};
  }

  const OverlayGraph& g_;
  const ArcMesh &A_, &B_;
  const std::vector<Vec3>& S_;
  int32_t na_ = 0;
  std::vector<int32_t> b_of_node_;
  std::vector<int64_t> off_;
  std::vector<Dir> dir_;
  std::vector<int32_t> deg_, node_of_;
  std::vector<int64_t> twin_, next_;
};

}  // namespace

std::vector<Tri> overlay_cells(const OverlayGraph& g, const std::vector<Vec3>& S, const Exec& exec) {
  return Cells(g, S).run(exec);
}

}  // namespace mm
