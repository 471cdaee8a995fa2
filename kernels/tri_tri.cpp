// Exact closed triangle / segment intersection tests from orient3d and a projected orient2d (see
// tri_tri.hpp). The 3D cases:
// - a segment against a triangle: the endpoints' sides of the triangle's plane; if it crosses or touches
//   the plane at one point, the signs of the segment's line against the three edges (Pluecker) decide;
//   if it lies in the plane, the 2D test;
// - two triangles, not coplanar: they meet iff an edge of one meets the other (the ends of their common
//   segment on the planes' line lie on an edge of one of them); coplanar: iff a corner of one lies in the
//   other or two edges meet.
#include "kernels/tri_tri.hpp"

#include <algorithm>
#include <cmath>

#include "kernels/predicates.hpp"

namespace mm {
namespace {

// The two coordinates a plane is projected on.
struct Plane2 {
  int i, j;
};

// Sign of the orientation of (a, b, c) projected on (P.i, P.j), +1 counter-clockwise (exact).
inline int orient2(const Vec3& a, const Vec3& b, const Vec3& c, Plane2 P) {
  return orient2d(a[P.i], a[P.j], b[P.i], b[P.j], c[P.i], c[P.j]);
}

// The projection of CGAL's coplanar_orientation for the plane of (a, b, c), not collinear: the first of
// xy, yz, xz in which the triangle is not collinear (so it is one-to-one on the plane).
Plane2 projection(const Vec3& a, const Vec3& b, const Vec3& c) {
  if (orient2(a, b, c, {0, 1}) != 0) return {0, 1};
  if (orient2(a, b, c, {1, 2}) != 0) return {1, 2};
  return {0, 2};
}

// p, collinear with a != b in the plane, lies on the closed segment [a, b].
bool between2(const Vec3& a, const Vec3& b, const Vec3& p, Plane2 P) {
  for (int k : {P.i, P.j})
    if (p[k] < std::min(a[k], b[k]) || p[k] > std::max(a[k], b[k])) return false;
  return true;
}

// Closed segments [p, q] and [r, s] of one plane meet (p != q, r != s).
bool segments_meet2(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s, Plane2 P) {
  const int o1 = orient2(p, q, r, P), o2 = orient2(p, q, s, P);
  const int o3 = orient2(r, s, p, P), o4 = orient2(r, s, q, P);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && between2(p, q, r, P)) || (o2 == 0 && between2(p, q, s, P)) ||
         (o3 == 0 && between2(r, s, p, P)) || (o4 == 0 && between2(r, s, q, P));
}

// A triangle of the plane, with its orientation sign in the projection.
struct Tri2 {
  const Vec3 *a, *b, *c;
  Plane2 P;
  int sign;

  // In CGAL's projection of its plane (the triangle not collinear).
  Tri2(const Vec3& a_, const Vec3& b_, const Vec3& c_) : Tri2(a_, b_, c_, projection(a_, b_, c_)) {}
  // In any projection. If the triangle projects to a segment or a point (sign 0), contains() is always
  // true: a projection proves only that two sets are apart, so the answer stays on the safe side.
  Tri2(const Vec3& a_, const Vec3& b_, const Vec3& c_, Plane2 P_) : a(&a_), b(&b_), c(&c_), P(P_) {
    sign = orient2(a_, b_, c_, P);
  }
  bool contains(const Vec3& p) const {  // closed
    return orient2(*a, *b, p, P) * sign >= 0 && orient2(*b, *c, p, P) * sign >= 0 &&
           orient2(*c, *a, p, P) * sign >= 0;
  }
  // The n points lie strictly outside one edge's line: apart (a quick sufficient test).
  bool beyond_an_edge(const Vec3* const* p, int n) const {
    if (sign == 0) return false;
    const Vec3* v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      int i = 0;
      while (i < n && orient2(*v[k], *v[(k + 1) % 3], *p[i], P) * sign < 0) ++i;
      if (i == n) return true;
    }
    return false;
  }
  bool meets_segment(const Vec3& p, const Vec3& q) const {
    const Vec3* pq[2] = {&p, &q};
    if (beyond_an_edge(pq, 2)) return false;
    return contains(p) || contains(q) || segments_meet2(p, q, *a, *b, P) || segments_meet2(p, q, *b, *c, P) ||
           segments_meet2(p, q, *c, *a, P);
  }
  // The closed triangles of one plane meet.
  bool meets(const Tri2& o) const {
    const Vec3 *mine[3] = {a, b, c}, *theirs[3] = {o.a, o.b, o.c};
    if (beyond_an_edge(theirs, 3) || o.beyond_an_edge(mine, 3)) return false;
    for (int k = 0; k < 3; ++k)
      if (meets_segment(*theirs[k], *theirs[(k + 1) % 3]) || o.contains(*mine[k])) return true;
    return false;
  }
};

// orient3d(a, b, c, p) for many p: the minors of b - a and c - a once, then per point the determinant
// det[a - p, b - a, c - a] (equal to orient3d's) as a dot product, with the forward error bound of a
// determinant of rounded differences (as orient3d's filter: Shewchuk's (7 + 56u) u times the permanent,
// taken as 2e-15); undecided signs go to orient3d_exact.
class PlaneSide {
 public:
  PlaneSide(const Vec3& a, const Vec3& b, const Vec3& c) : a_(a), b_(b), c_(c) {
    const Vec3 u = b - a, w = c - a;
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const double m1 = u[i] * w[j], m2 = u[j] * w[i];
      n_[k] = m1 - m2;
      np_[k] = std::abs(m1) + std::abs(m2);
    }
  }
  static constexpr int kUndecided = 2;

  // +1 or -1 when the filter is sure, else kUndecided (never 0).
  int filtered(const Vec3& p) const {
    const Vec3 e = a_ - p;
    const double det = e[0] * n_[0] + e[1] * n_[1] + e[2] * n_[2];
    const double bound = 2.0e-15 * (std::abs(e[0]) * np_[0] + std::abs(e[1]) * np_[1] + std::abs(e[2]) * np_[2]);
    if (det > bound) return 1;
    if (-det > bound) return -1;
    return kUndecided;
  }
  int exact(const Vec3& p) const { return orient3d_exact(a_, b_, c_, p); }
  // The drop-axis projection of the largest normal component (for the projected shortcut).
  Plane2 dominant() const {
    const int k = std::abs(n_[0]) >= std::abs(n_[1]) ? (std::abs(n_[0]) >= std::abs(n_[2]) ? 0 : 2)
                                                     : (std::abs(n_[1]) >= std::abs(n_[2]) ? 1 : 2);
    return {(k + 1) % 3, (k + 2) % 3};
  }

 private:
  const Vec3 &a_, &b_, &c_;
  double n_[3], np_[3];
};

// All three signs decided and equal.
bool same_strict_sign(const int (&d)[3]) {
  return (d[0] == 1 && d[1] == 1 && d[2] == 1) || (d[0] == -1 && d[1] == -1 && d[2] == -1);
}

bool any_undecided(const int (&d)[3]) {
  return d[0] == PlaneSide::kUndecided || d[1] == PlaneSide::kUndecided || d[2] == PlaneSide::kUndecided;
}

void decide(const PlaneSide& side, const Vec3* const (&p)[3], int (&d)[3]) {
  for (int k = 0; k < 3; ++k)
    if (d[k] == PlaneSide::kUndecided) d[k] = side.exact(*p[k]);
}

// Triangle (a, b, c) against segment [p, q], given sp, sq = orient3d(a, b, c, p), orient3d(a, b, c, q).
bool segment_meets(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, const Vec3& q, int sp, int sq) {
  if (sp == sq && sp != 0) return false;  // both strictly on one side of the plane
  if (sp == 0 && sq == 0) return Tri2(a, b, c).meets_segment(p, q);
  // The line pq meets the plane at one point of the segment: inside the closed triangle iff the line
  // passes no edge on the wrong side.
  const int s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
  return !((s1 > 0 || s2 > 0 || s3 > 0) && (s1 < 0 || s2 < 0 || s3 < 0));
}

int index_in(const Tri& t, int32_t v) { return t[0] == v ? 0 : t[1] == v ? 1 : t[2] == v ? 2 : -1; }

}  // namespace

bool collinear(const Vec3& a, const Vec3& b, const Vec3& c) {
  return orient2(a, b, c, {0, 1}) == 0 && orient2(a, b, c, {1, 2}) == 0 && orient2(a, b, c, {0, 2}) == 0;
}

bool triangle_segment_intersect(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, const Vec3& q) {
  // Disjoint bounding boxes first (exact comparisons): most segments near a triangle miss its box.
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  if ((p.cwiseMax(q).array() < lo.array()).any() || (p.cwiseMin(q).array() > hi.array()).any()) return false;
  const PlaneSide side(a, b, c);
  int sp = side.filtered(p), sq = side.filtered(q);
  if (sp == sq && sp != PlaneSide::kUndecided) return false;  // strictly on one side
  if (sp == PlaneSide::kUndecided || sq == PlaneSide::kUndecided) {
    // Nearly in the plane: apart in a projection means apart, without exact arithmetic.
    if (!Tri2(a, b, c, side.dominant()).meets_segment(p, q)) return false;
    if (sp == PlaneSide::kUndecided) sp = side.exact(p);
    if (sq == PlaneSide::kUndecided) sq = side.exact(q);
  }
  return segment_meets(a, b, c, p, q, sp, sq);
}

bool triangles_intersect(const Vec3 (&t)[3], const Vec3 (&u)[3]) {
  int d[3], e[3];
  const PlaneSide side_t(t[0], t[1], t[2]);
  for (int k = 0; k < 3; ++k) d[k] = side_t.filtered(u[k]);
  if (same_strict_sign(d)) return false;
  const PlaneSide side_u(u[0], u[1], u[2]);
  for (int k = 0; k < 3; ++k) e[k] = side_u.filtered(t[k]);
  if (same_strict_sign(e)) return false;
  if (any_undecided(d) || any_undecided(e)) {
    // Nearly coplanar: apart in a projection means apart, without exact arithmetic.
    const Plane2 P = side_t.dominant();
    if (!Tri2(t[0], t[1], t[2], P).meets(Tri2(u[0], u[1], u[2], P))) return false;
    decide(side_t, {&u[0], &u[1], &u[2]}, d);
    decide(side_u, {&t[0], &t[1], &t[2]}, e);
    if (same_strict_sign(d) || same_strict_sign(e)) return false;
  }
  if (d[0] == 0 && d[1] == 0 && d[2] == 0) return Tri2(t[0], t[1], t[2]).meets(Tri2(u[0], u[1], u[2]));  // coplanar
  for (int k = 0; k < 3; ++k) {
    const int l = (k + 1) % 3;
    if (segment_meets(t[0], t[1], t[2], u[k], u[l], d[k], d[l])) return true;
    if (segment_meets(u[0], u[1], u[2], t[k], t[l], e[k], e[l])) return true;
  }
  return false;
}

bool faces_intersect(const Vec3* V, const Tri& f, const Tri& g) {
  const int at[3] = {index_in(g, f[0]), index_in(g, f[1]), index_in(g, f[2])};  // f's corners in g
  const int shared = (at[0] >= 0) + (at[1] >= 0) + (at[2] >= 0);
  if (shared >= 2) {  // a shared edge: only a flat fold counts
    int k = 0;
    while (at[k] < 0 || at[(k + 1) % 3] < 0) ++k;
    const Vec3 &p = V[f[k]], &q = V[f[(k + 1) % 3]], &r = V[f[(k + 2) % 3]];
    const Vec3& s = V[g[3 - at[k] - at[(k + 1) % 3]]];
    const Plane2 P = projection(p, q, r);  // the far corners' sides first: they settle most pairs
    return orient2(p, q, r, P) * orient2(p, q, s, P) > 0 && orient3d(p, q, r, s) == 0;
  }
  if (shared == 1) {  // a shared vertex: the opposite edges against the other face
    const int i = at[0] >= 0 ? 0 : (at[1] >= 0 ? 1 : 2), j = at[i];
    const Vec3 &f1 = V[f[(i + 1) % 3]], &f2 = V[f[(i + 2) % 3]], &g1 = V[g[(j + 1) % 3]], &g2 = V[g[(j + 2) % 3]];
    return triangle_segment_intersect(V[f[0]], V[f[1]], V[f[2]], g1, g2) ||
           triangle_segment_intersect(V[g[0]], V[g[1]], V[g[2]], f1, f2);
  }
  const Vec3 t[3] = {V[f[0]], V[f[1]], V[f[2]]}, u[3] = {V[g[0]], V[g[1]], V[g[2]]};
  return triangles_intersect(t, u);
}

}  // namespace mm
