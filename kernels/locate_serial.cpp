// Paper 3.5 point location: the Embree scene, the exact confirmation and walk for one query, and the
// serial reference loop. See kernels/locate.hpp for the invariant (lowest-index containing face).
#include <embree3/rtcore.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "kernels/locate.hpp"
#include "kernels/predicates.hpp"

namespace mm {

SphereLocator::SphereLocator(const std::vector<Vec3>& S, const std::vector<Tri>& F) : S_(S), F_(F) {
  const int32_t nv = static_cast<int32_t>(S.size());
  if (F.empty()) throw Error("SphereLocator: the mesh has no faces");
  for (size_t f = 0; f < F.size(); ++f)
    for (int i = 0; i < 3; ++i)
      if (F[f][i] < 0 || F[f][i] >= nv)
        throw Error("SphereLocator: face " + std::to_string(f) + " has vertex index " +
                    std::to_string(F[f][i]) + " out of range [0, " + std::to_string(nv) + ")");
  const Halfedges he = build_halfedges(F_, nv);
  for (size_t h = 0; h < he.twin.size(); ++h)
    if (he.twin[h] < 0)
      throw Error("SphereLocator: the mesh is open (edge of face " + std::to_string(h / 3) + ")");
  const SphereValidity valid = validate_sphere_embedding(S_, F_, Exec{true, 0});  // a precondition: serial
  if (!valid.ok()) throw Error("SphereLocator: invalid spherical embedding: " + valid.summary());
  twin_ = he.twin;

  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw Error("SphereLocator: cannot create the Embree device");
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), S_.size()));
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(uint32_t), F_.size()));
  for (size_t v = 0; v < S_.size(); ++v)
    for (int k = 0; k < 3; ++k) vb[3 * v + k] = static_cast<float>(S_[v][k]);
  for (size_t f = 0; f < F_.size(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<uint32_t>(F_[f][k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  device_ = device;
  scene_ = scene;
}

SphereLocator::~SphereLocator() {
  rtcReleaseScene(static_cast<RTCScene>(scene_));
  rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

int32_t SphereLocator::embree_face(const Vec3& q) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = rh.ray.org_y = rh.ray.org_z = 0.0f;
  rh.ray.dir_x = static_cast<float>(q[0]);
  rh.ray.dir_y = static_cast<float>(q[1]);
  rh.ray.dir_z = static_cast<float>(q[2]);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(static_cast<RTCScene>(scene_), &ctx, &rh);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : static_cast<int32_t>(rh.hit.primID);
}

void SphereLocator::embree_faces8(const Vec3* const* q, int n, int32_t* faces) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(32) RTCRayHit8 rh;
  alignas(32) int valid[8];
  for (int k = 0; k < 8; ++k) {
    const Vec3& d = *q[k < n ? k : 0];
    valid[k] = k < n ? -1 : 0;
    rh.ray.org_x[k] = rh.ray.org_y[k] = rh.ray.org_z[k] = 0.0f;
    rh.ray.dir_x[k] = static_cast<float>(d[0]);
    rh.ray.dir_y[k] = static_cast<float>(d[1]);
    rh.ray.dir_z[k] = static_cast<float>(d[2]);
    rh.ray.tnear[k] = 0.0f;
    rh.ray.tfar[k] = std::numeric_limits<float>::infinity();
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = 0;
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(valid, static_cast<RTCScene>(scene_), &ctx, &rh);
  for (int k = 0; k < n; ++k)
    faces[k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? -1 : static_cast<int32_t>(rh.hit.primID[k]);
}

namespace {

// The exact sign of det[q, a, b] (= orient_sphere(q, a, b)) and its double value d, which is also the
// unnormalized barycentric weight of the corner opposite edge (a, b). Same filter as kernels/predicates.cpp
// with a more conservative bound; the exact predicate decides whatever the filter cannot.
inline int signed_det(const Vec3& q, const Vec3& a, const Vec3& b, double& d) {
  const double m1 = a[1] * b[2], m2 = a[2] * b[1];
  const double m3 = a[2] * b[0], m4 = a[0] * b[2];
  const double m5 = a[0] * b[1], m6 = a[1] * b[0];
  d = q[0] * (m1 - m2) + q[1] * (m3 - m4) + q[2] * (m5 - m6);
  const double perm = std::abs(q[0]) * (std::abs(m1) + std::abs(m2)) +
                      std::abs(q[1]) * (std::abs(m3) + std::abs(m4)) +
                      std::abs(q[2]) * (std::abs(m5) + std::abs(m6));
  const double bound = 4e-15 * perm;
  if (d > bound) return 1;
  if (-d > bound) return -1;
  return orient_sphere(q, a, b);
}

}  // namespace

// Signs s[i] and weights d[i] of edge i of face f (corner (i+2)%3); true when q is in the closed face.
bool SphereLocator::edge_tests(const Vec3& q, int32_t f, int s[3], double d[3]) const {
  const Tri& t = F_[f];
  for (int i = 0; i < 3; ++i) s[i] = signed_det(q, S_[t[i]], S_[t[(i + 1) % 3]], d[i]);
  return s[0] >= 0 && s[1] >= 0 && s[2] >= 0;
}

// Visibility walk: leave through a violated edge, trying the edges in an order that rotates with the
// step so that the walk cannot cycle for long on a non-Delaunay mesh. -1 when the budget runs out.
int32_t SphereLocator::walk(const Vec3& q, int32_t f, int s[3], double d[3]) const {
  const int64_t budget = 64 + 4 * static_cast<int64_t>(std::sqrt(static_cast<double>(F_.size())));
  for (int64_t step = 0; step < budget; ++step) {
    if (edge_tests(q, f, s, d)) return f;
    int exit = 0;
    for (int k = 0; k < 3; ++k) {
      const int i = static_cast<int>((step + k) % 3);
      if (s[i] < 0) {
        exit = i;
        break;
      }
    }
    f = twin_[3 * f + exit] / 3;
  }
  return -1;
}

// f contains q (closed), s its edge signs; returns the lowest-indexed face containing q: f itself when q
// is inside, the lower of the two faces of the edge q lies on, or the lowest face around the vertex q is at.
int32_t SphereLocator::lowest_containing(int32_t f, const int s[3]) const {
  int zero[3], nz = 0;
  for (int i = 0; i < 3; ++i)
    if (s[i] == 0) zero[nz++] = i;
  if (nz == 0) return f;
  if (nz == 1) return std::min(f, twin_[3 * f + zero[0]] / 3);
  // Two zero edges meet at the vertex q is at: edges i-1 and i share corner i.
  const int corner = (zero[0] == 0 && zero[1] == 2) ? 0 : zero[1];
  const int32_t h0 = 3 * f + corner;  // outgoing from the vertex
  int32_t best = f, h = h0;
  do {
    best = std::min(best, h / 3);
    h = twin_[Halfedges::prev(h)];
  } while (h != h0);
  return best;
}

Location SphereLocator::locate_one(const Vec3& q) const { return confirm(q, embree_face(q)); }

void SphereLocator::locate_block(const Vec3* q, const uint32_t* order, size_t n, Location* out) const {
  int32_t hit[8];
  const Vec3* packet[8];
  for (size_t i = 0; i < n; i += 8) {
    const int m = static_cast<int>(std::min<size_t>(8, n - i));
    for (int k = 0; k < m; ++k) packet[k] = q + order[i + k];
    embree_faces8(packet, m, hit);
    for (int k = 0; k < m; ++k) out[order[i + k]] = confirm(*packet[k], hit[k]);
  }
}

// The Embree hit is only where the walk starts: the answer is the same whatever it was.
Location SphereLocator::confirm(const Vec3& q, int32_t hit) const {
  int s[3];
  double d[3];
  int32_t f = walk(q, hit < 0 ? 0 : hit, s, d);
  if (f < 0) {  // backstop: the first face that contains q is already the lowest one
    const auto nf = static_cast<int32_t>(F_.size());
    for (f = 0; f < nf && !edge_tests(q, f, s, d); ++f) {
    }
    if (f == nf) throw Error("SphereLocator: no face contains the query (the embedding does not cover the sphere)");
  }
  Location loc;
  loc.face = lowest_containing(f, s);
  if (loc.face != f) edge_tests(q, loc.face, s, d);
  // Corner (i+2)%3 weighs det[q, v_i, v_{i+1}]: the ray meets the chord plane in sum_k d_k v_k / sum d.
  double sum = 0.0;
  int positive = -1;
  for (int i = 0; i < 3; ++i) {
    const int k = (i + 2) % 3;
    loc.b[k] = s[i] == 0 ? 0.0 : std::max(d[i], 0.0);
    sum += loc.b[k];
    if (s[i] > 0 && positive < 0) positive = k;
  }
  if (sum > 0.0) {
    for (double& x : loc.b) x /= sum;
  } else {  // the positive weights rounded to 0 (not all signs are 0 on a non-degenerate face)
    loc.b[positive] = 1.0;
  }
  return loc;
}

void locate_serial(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out) {
  assert(queries.size() < (size_t(1) << 32) && "query indices are 32-bit");
  thread_local std::vector<uint32_t> order;  // reused across calls: fresh pages cost more than the sort
  coherent_order(queries, order, Exec{true, 0});
  out.resize(queries.size());
  loc.locate_block(queries.data(), order.data(), order.size(), out.data());
}

}  // namespace mm
