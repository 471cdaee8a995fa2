// Each input simplified on its sphere before the overlay; see simplify_on_sphere.hpp.
#include "engine/metamesh/simplify_on_sphere.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "engine/check/closest_point.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/error.hpp"
#include "engine/metamesh/intersection_zone.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "kernels/locate.hpp"

namespace mm {

Overlay overlay_of_itself(const TriMesh& mesh, const std::vector<Vec3>& S) {
  Overlay self;
  self.F = mesh.F;
  self.S = S;
  self.source_pos = mesh.V;  // one-ended: the target end is not read, and is the source end on return
  self.source_vertex.resize(mesh.V.size());
  std::iota(self.source_vertex.begin(), self.source_vertex.end(), 0);
  self.target_vertex = self.source_vertex;
  return self;
}

SphereSimplified simplify_on_sphere(const TriMesh& mesh, const std::vector<Vec3>& S, double tolerance,
                                    const std::vector<int32_t>& pinned, const Exec& exec) {
  if (S.size() != mesh.V.size())
    throw Error("simplify_on_sphere: " + std::to_string(S.size()) + " sphere positions for a mesh of " +
                std::to_string(mesh.V.size()) + " vertices");
  const int32_t n = static_cast<int32_t>(mesh.V.size());
  SphereSimplified r;
  std::vector<std::pair<int32_t, int32_t>> pairs;
  r.input_self_intersections = count_self_intersections(mesh.V, mesh.F, exec, &pairs);
  const IntersectionZone zone(mesh.V, mesh.F, pairs);
  Overlay self;
  // First run: a clean input unchecked, one that intersects itself checked only near where it does.
  // Second run, if the first's result intersects itself elsewhere: checked everywhere.
  for (bool everywhere = false;; everywhere = true) {
    ++r.runs;
    self = overlay_of_itself(mesh, S);
    TwoEndedOptions opt;
    opt.tolerance = tolerance;
    opt.one_ended = true;
    opt.check_intersections[0] = everywhere || !zone.empty();
    if (!everywhere) opt.check_near[0] = zone.boxes();
    opt.pinned = pinned;
    r.report = simplify_two_ended(self, opt, exec);
    r.checked_per_collapse = opt.check_intersections[0];
    r.checked_near_only = !everywhere && !zone.empty();
    if (everywhere) break;
    std::vector<std::pair<int32_t, int32_t>> left;
    count_self_intersections(self.source_pos, self.F, exec, &left);
    if (zone.holds(self.source_pos, self.F, left)) break;
  }
  r.mesh.V = std::move(self.source_pos);
  r.mesh.F = std::move(self.F);
  r.S = std::move(self.S);
  r.input = std::move(self.source_vertex);
  r.kept.assign(n, -1);
  for (int32_t v = 0; v < static_cast<int32_t>(r.input.size()); ++v) r.kept[r.input[v]] = v;
  return r;
}

namespace {

// Barycentric weights of q, a point of triangle (a, b, c) that is not degenerate.
Vec3 barycentric(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, d = q - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = d.dot(e0), d21 = d.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  const double v = std::clamp((d11 * d20 - d01 * d21) / den, 0.0, 1.0), w = std::clamp((d00 * d21 - d01 * d20) / den, 0.0, 1.0 - v);
  return {1.0 - v - w, v, w};
}

}  // namespace

// A removed vertex x lies within the tolerance of the face T of `a` that holds it on the sphere, but not
// of every piece of T in the overlay (its sphere position and its 3D position need not agree on where in
// T it is). So it is carried at the sphere point of its closest point on T (the same barycentrics on T's
// chord triangle, projected centrally): the overlay piece holding that point is then, at a's end, within
// x's distance to T.
std::vector<TwoEndedPoint> removed_points(const SphereSimplified& a, const TriMesh& a_input,
                                          const std::vector<Vec3>& S_a, const SphereSimplified& b,
                                          bool a_is_source, const Exec& exec) {
  std::vector<Vec3> s;
  std::vector<int32_t> removed;
  const size_t count = a.kept.size() - a.input.size();  // sized at once: doubling would hold two copies
  s.reserve(count), removed.reserve(count);
  for (int32_t x = 0; x < static_cast<int32_t>(a.kept.size()); ++x)
    if (a.kept[x] < 0) removed.push_back(x), s.push_back(S_a[x]);
  {
    const SphereLocator own(a.S, a.mesh.F);
    std::vector<Location> at;
    locate(own, s, at, exec);
    for (size_t i = 0; i < removed.size(); ++i) {
      const Tri& t = a.mesh.F[at[i].face];
      const Vec3 &p0 = a.mesh.V[t[0]], &p1 = a.mesh.V[t[1]], &p2 = a.mesh.V[t[2]];
      if (!((p1 - p0).cross(p2 - p0).squaredNorm() > 0)) continue;  // keeps its own sphere position
      Vec3 q;
      point_triangle_distance2(a_input.V[removed[i]], p0, p1, p2, &q);
      const Vec3 w = barycentric(q, p0, p1, p2);
      s[i] = (w[0] * a.S[t[0]] + w[1] * a.S[t[1]] + w[2] * a.S[t[2]]).normalized();
    }
  }
  const std::vector<Vec3> on_b = map_to_surface(s, b.S, b.mesh, exec);
  const int own = a_is_source ? 0 : 1;
  std::vector<TwoEndedPoint> out(removed.size());
  for (size_t i = 0; i < removed.size(); ++i) {
    out[i].s = s[i];
    out[i].p[own] = a_input.V[removed[i]];
    out[i].p[1 - own] = on_b[i];
  }
  return out;
}

}  // namespace mm
