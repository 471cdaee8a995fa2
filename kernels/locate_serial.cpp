// Paper 3.5 point location: the Embree scene, the exact confirmation and walk for one query, and the
// serial reference loop. See kernels/locate.hpp for the invariant (lowest-index containing face).
#include <embree3/rtcore.h>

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
  const SphereValidity valid = validate_sphere_embedding(S_, F_);
  if (!valid.ok()) throw Error("SphereLocator: invalid spherical embedding: " + valid.summary());
  twin_ = he.twin;

  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw Error("SphereLocator: cannot create the Embree device");
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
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

// Visibility walk: leave through a violated edge, trying the edges in an order that rotates with the
// step so that the walk cannot cycle for long on a non-Delaunay mesh. -1 when the budget runs out.
int32_t SphereLocator::walk(const Vec3& q, int32_t f) const {
  const int64_t budget = 64 + 4 * static_cast<int64_t>(std::sqrt(static_cast<double>(F_.size())));
  for (int64_t step = 0; step < budget; ++step) {
    const Tri& t = F_[f];
    int exit = -1;
    for (int k = 0; k < 3 && exit < 0; ++k) {
      const int i = static_cast<int>((step + k) % 3);
      if (orient_sphere(q, S_[t[i]], S_[t[(i + 1) % 3]]) < 0) exit = i;
    }
    if (exit < 0) return f;
    f = twin_[3 * f + exit] / 3;
  }
  return -1;
}

// f contains q (closed); returns the lowest-indexed face containing q: f itself when q is inside, the
// lower of the two faces of the edge q lies on, or the lowest face around the vertex q is at.
int32_t SphereLocator::lowest_containing(const Vec3& q, int32_t f) const {
  const Tri& t = F_[f];
  int zero[3], nz = 0;
  for (int i = 0; i < 3; ++i)
    if (orient_sphere(q, S_[t[i]], S_[t[(i + 1) % 3]]) == 0) zero[nz++] = i;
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

Location SphereLocator::locate_one(const Vec3& q) const {
  int32_t f = embree_face(q);
  f = walk(q, f < 0 ? 0 : f);
  if (f < 0) {  // backstop: the first face that contains q is already the lowest one
    for (f = 0; f < static_cast<int32_t>(F_.size()); ++f) {
      const Tri& t = F_[f];
      if (orient_sphere(q, S_[t[0]], S_[t[1]]) >= 0 && orient_sphere(q, S_[t[1]], S_[t[2]]) >= 0 &&
          orient_sphere(q, S_[t[2]], S_[t[0]]) >= 0)
        break;
    }
  }
  Location loc;
  loc.face = lowest_containing(q, f);
  const Tri& t = F_[loc.face];
  // Corner (i+2)%3 weighs det[q, v_i, v_{i+1}]: the ray meets the chord plane in sum_k d_k v_k / sum d.
  double sum = 0.0;
  int positive = -1;
  for (int i = 0; i < 3; ++i) {
    const Vec3 &a = S_[t[i]], &b = S_[t[(i + 1) % 3]];
    const int k = (i + 2) % 3;
    const int s = orient_sphere(q, a, b);
    loc.b[k] = s == 0 ? 0.0 : std::max(q.dot(a.cross(b)), 0.0);
    sum += loc.b[k];
    if (s > 0 && positive < 0) positive = k;
  }
  if (sum > 0.0) {
    for (double& x : loc.b) x /= sum;
  } else {  // the positive weights rounded to 0 (not all signs are 0 on a non-degenerate face)
    loc.b[positive] = 1.0;
  }
  return loc;
}

void locate_serial(const SphereLocator& loc, const std::vector<Vec3>& queries, std::vector<Location>& out) {
  out.resize(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) out[i] = loc.locate_one(queries[i]);
}

}  // namespace mm
