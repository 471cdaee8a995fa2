// Closest point on a triangle mesh: Ericson's Voronoi-region test in double, Embree BVH for culling.
// See closest_point.hpp for the exactness invariant.
#include "engine/check/closest_point.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace mm {
namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

// Zero-area triangle: the closest of its three edges.
Vec3 closest_on_flat(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 best = closest_on_segment(p, a, b);
  for (const Vec3& q : {closest_on_segment(p, b, c), closest_on_segment(p, c, a)})
    if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
  return best;
}

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return d1 - d3 > 0 ? Vec3(a + (d1 / (d1 - d3)) * ab) : closest_on_flat(p, a, b, c);
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return d2 - d6 > 0 ? Vec3(a + (d2 / (d2 - d6)) * ac) : closest_on_flat(p, a, b, c);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? Vec3(b + ((d4 - d3) / den) * (c - b)) : closest_on_flat(p, a, b, c);
  }
  const double den = va + vb + vc;
  if (!(den > 0)) return closest_on_flat(p, a, b, c);
  return a + (vb / den) * ab + (vc / den) * ac;
}

float round_down(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float round_up(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

void triangle_bounds(const RTCBoundsFunctionArguments* args) {
  MM_TSAN_ACQUIRE(args->geometryUserPtr);  // Embree's build threads: the hand-over is inside Embree
  const ClosestPointBvh& m = *static_cast<const ClosestPointBvh*>(args->geometryUserPtr);
  const Tri& t = m.F()[args->primID];
  const Vec3 &a = m.V()[t[0]], &b = m.V()[t[1]], &c = m.V()[t[2]];
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  RTCBounds* o = args->bounds_o;
  o->lower_x = round_down(lo[0]), o->lower_y = round_down(lo[1]), o->lower_z = round_down(lo[2]);
  o->upper_x = round_up(hi[0]), o->upper_y = round_up(hi[1]), o->upper_z = round_up(hi[2]);
  MM_TSAN_RELEASE(args->geometryUserPtr);  // and back to the thread that committed the scene
}

struct Query {
  const ClosestPointBvh* mesh;
  Vec3 p;
  double rounding;  // |p - float(p)|
  double bound2;    // faces farther than this (squared) are ignored: nodes culled by the first radius
                    // are not visited again, so a hit beyond it need not be the closest
  ClosestHit hit;
};

// Radius that keeps every box within distance d of p: pads for the float query point and float tests.
float safe_radius(double d, double rounding) { return round_up((d + rounding) * (1.0 + 1e-5) + 1e-30); }

bool visit_triangle(RTCPointQueryFunctionArguments* args) {
  Query& q = *static_cast<Query*>(args->userPtr);
  const Tri& t = q.mesh->F()[args->primID];
  const auto& V = q.mesh->V();
  Vec3 x;
  const double d2 = point_triangle_distance2(q.p, V[t[0]], V[t[1]], V[t[2]], &x);
  const int32_t f = static_cast<int32_t>(args->primID);
  if (d2 > q.bound2) return false;
  // Ties go to the lower face index, so the hit does not depend on the traversal order.
  if (q.hit.face < 0 || d2 < q.hit.distance2 || (d2 == q.hit.distance2 && f < q.hit.face)) {
    const bool shrink = q.hit.face < 0 || d2 < q.hit.distance2;
    q.hit = {d2, f, x};
    if (shrink) {
      args->query->radius = safe_radius(std::sqrt(d2), q.rounding);
      return true;
    }
  }
  return false;
}

}  // namespace

double point_triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* closest) {
  const Vec3 x = closest_on_triangle(p, a, b, c);
  if (closest) *closest = x;
  return (x - p).squaredNorm();
}

ClosestPointBvh::ClosestPointBvh(const std::vector<Vec3>& V, const std::vector<Tri>& F, bool fast_build)
    : V_(&V), F_(&F) {
  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw Error("closest-point BVH: cannot create an Embree device");
  device_ = device;
  RTCScene scene = rtcNewScene(device);
  scene_ = scene;
  rtcSetSceneBuildQuality(scene, fast_build ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(F.size()));
  rtcSetGeometryUserData(geom, this);
  rtcSetGeometryBoundsFunction(geom, triangle_bounds, nullptr);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  MM_TSAN_RELEASE(this);  // see triangle_bounds
  rtcCommitScene(scene);
  MM_TSAN_ACQUIRE(this);
  const RTCError err = rtcGetDeviceError(device);
  if (err != RTC_ERROR_NONE) {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
    throw Error("closest-point BVH: Embree error " + std::to_string(static_cast<int>(err)));
  }
}

ClosestPointBvh::~ClosestPointBvh() {
  rtcReleaseScene(static_cast<RTCScene>(scene_));
  rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

ClosestHit ClosestPointBvh::closest(const Vec3& p, double bound) const {
  const double pad = bound * (1.0 + 1e-12);
  Query q{this, p, 0.0, std::isfinite(bound) ? pad * pad : std::numeric_limits<double>::infinity(), {}};
  RTCPointQuery pq;
  pq.x = static_cast<float>(p[0]);
  pq.y = static_cast<float>(p[1]);
  pq.z = static_cast<float>(p[2]);
  pq.time = 0.0f;
  const double dx = p[0] - pq.x, dy = p[1] - pq.y, dz = p[2] - pq.z;
  q.rounding = std::sqrt(dx * dx + dy * dy + dz * dz);
  pq.radius = std::isfinite(bound) ? safe_radius(bound, q.rounding) : std::numeric_limits<float>::infinity();
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(static_cast<RTCScene>(scene_), &pq, &ctx, visit_triangle, &q);
  if (q.hit.face < 0 && std::isfinite(bound) && !F_->empty()) return closest(p);  // the bound was too small
  return q.hit;
}

}  // namespace mm
