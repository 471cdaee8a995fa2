// Ray-cast renderer (not from the paper: a viewing aid for its Fig. 9-12 style morph strips).
// Invariant: pixel (x, y) depends only on the mesh, the frame box and the options: one primary ray,
// closest hit from Embree (watertight ROBUST traversal), shading in double. Rows are independent, so the
// serial loop and the TBB row loop write the same bytes.
#include "engine/render/render.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace mm {
namespace {

constexpr uint8_t kBackground[3] = {kBackgroundGrey, kBackgroundGrey, kBackgroundGrey};
const Vec3 kFront(0.72, 0.78, 0.88);  // outside of a face
const Vec3 kBack(0.90, 0.30, 0.22);   // inside of a face: visible only through a fold or a flipped face
const Vec3 kWire(0.12, 0.14, 0.18);

// Ray generator for a view of a box: orthographic rays share a direction, perspective rays an origin.
struct Camera {
  Vec3 right, up, forward;  // forward points from the camera into the scene
  Vec3 center;              // of the frame box
  double half_h = 1.0;      // ortho: half the view height; perspective: tan(fov_y / 2)
  double aspect = 1.0;
  double distance = 1.0;    // from the eye (perspective) or ray origins (ortho) to the centre
  bool perspective = false;

  void ray(int32_t x, int32_t y, int32_t w, int32_t h, Vec3& org, Vec3& dir) const {
    const double sx = (2.0 * (x + 0.5) / w - 1.0) * half_h * aspect;
    const double sy = (1.0 - 2.0 * (y + 0.5) / h) * half_h;
    if (perspective) {
      org = center - distance * forward;
      dir = (forward + sx * right + sy * up).normalized();
    } else {
      org = center - distance * forward + sx * right + sy * up;
      dir = forward;
    }
  }
};

Camera make_camera(const Box& box, const RenderOptions& opt) {
  Camera c;
  const Vec3 eye_dir = opt.view == View::front ? Vec3(0, 0, 1)  // from the centre towards the eye
                       : opt.view == View::side  ? Vec3(1, 0, 0)
                       : opt.view == View::top   ? Vec3(0, 1, 0)
                                                 : Vec3(1, 1, 1).normalized();
  const Vec3 up_hint = opt.view == View::top ? Vec3(0, 0, -1) : Vec3(0, 1, 0);
  c.forward = -eye_dir;
  c.right = c.forward.cross(up_hint).normalized();
  c.up = c.right.cross(c.forward);
  c.center = 0.5 * (box.lo + box.hi);
  c.aspect = static_cast<double>(opt.width) / opt.height;
  c.perspective = opt.perspective;
  const double radius = std::max(0.5 * (box.hi - box.lo).norm(), 1e-12);
  if (opt.perspective) {
    c.half_h = std::tan(0.5 * 30.0 * M_PI / 180.0);
    const double half_min = std::atan(c.half_h * std::min(1.0, c.aspect));
    c.distance = 1.05 * radius / std::sin(half_min);
    return c;
  }
  double hx = 0, hy = 0;  // half extents of the projected box corners
  for (int i = 0; i < 8; ++i) {
    const Vec3 p(i & 1 ? box.hi[0] : box.lo[0], i & 2 ? box.hi[1] : box.lo[1], i & 4 ? box.hi[2] : box.lo[2]);
    hx = std::max(hx, std::abs((p - c.center).dot(c.right)));
    hy = std::max(hy, std::abs((p - c.center).dot(c.up)));
  }
  c.half_h = 1.05 * std::max({hy, hx / c.aspect, 1e-12 * radius});
  c.distance = 2.0 * radius;
  return c;
}

void check_mesh(const TriMesh& mesh) {
  if (mesh.F.empty()) throw InputError("render: the mesh has no faces");
  const int32_t nv = mesh.num_vertices();
  for (size_t f = 0; f < mesh.F.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F[f][k] < 0 || mesh.F[f][k] >= nv)
        throw InputError("render: face " + std::to_string(f) + " has vertex index " +
                         std::to_string(mesh.F[f][k]) + " out of range [0, " + std::to_string(nv) + ")");
  for (size_t v = 0; v < mesh.V.size(); ++v)
    if (!mesh.V[v].allFinite()) throw InputError("render: vertex " + std::to_string(v) + " is not finite");
}

// Area-weighted vertex normals (unnormalized face normals summed), unit length or zero.
std::vector<Vec3> vertex_normals(const TriMesh& mesh) {
  std::vector<Vec3> N(mesh.V.size(), Vec3::Zero());
  for (const Tri& t : mesh.F) {
    const Vec3 n = (mesh.V[t[1]] - mesh.V[t[0]]).cross(mesh.V[t[2]] - mesh.V[t[0]]);
    for (int k = 0; k < 3; ++k) N[t[k]] += n;
  }
  for (Vec3& n : N)
    if (n.squaredNorm() > 0) n.normalize();
  return N;
}

// Embree scene of the mesh, vertices shifted by `origin` so the float copy keeps precision.
struct Scene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Scene(const TriMesh& mesh, const Vec3& origin) {
    device = rtcNewDevice(nullptr);
    if (!device) throw Error("render: cannot create an Embree device");
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), mesh.V.size()));
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), mesh.F.size()));
    if (vb && ib) {
      for (size_t i = 0; i < mesh.V.size(); ++i)
        for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.V[i][k] - origin[k]);
      for (size_t f = 0; f < mesh.F.size(); ++f)
        for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<uint32_t>(mesh.F[f][k]);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    const RTCError err = rtcGetDeviceError(device);
    if (err != RTC_ERROR_NONE) {
      release();
      throw Error("render: Embree error " + std::to_string(static_cast<int>(err)) + " building the scene");
    }
  }
  ~Scene() { release(); }
  void release() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
    scene = nullptr;
    device = nullptr;
  }
};

struct Renderer {
  const TriMesh& mesh;
  const std::vector<Vec3>& normals;  // per vertex; empty for flat shading
  const RenderOptions& opt;
  const Camera& cam;
  RTCScene scene;
  Vec3 light_key, light_fill;  // unit, towards the lights
  Image* out;

  void row(int32_t y) const {
    RTCIntersectContext ctx;
    Vec3 org, dir;
    uint8_t* px = out->rgb.data() + 3 * static_cast<size_t>(y) * opt.width;
    for (int32_t x = 0; x < opt.width; ++x, px += 3) {
      cam.ray(x, y, opt.width, opt.height, org, dir);
      const Vec3 o = org - cam.center;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh{};
      rh.ray.org_x = static_cast<float>(o[0]);
      rh.ray.org_y = static_cast<float>(o[1]);
      rh.ray.org_z = static_cast<float>(o[2]);
      rh.ray.dir_x = static_cast<float>(dir[0]);
      rh.ray.dir_y = static_cast<float>(dir[1]);
      rh.ray.dir_z = static_cast<float>(dir[2]);
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        std::copy(kBackground, kBackground + 3, px);
        continue;
      }
      shade(rh.hit.primID, rh.hit.u, rh.hit.v, dir, px);
    }
  }

  void shade(uint32_t f, double u, double v, const Vec3& dir, uint8_t* px) const {
    const Tri& t = mesh.F[f];
    const double w = 1.0 - u - v;
    Vec3 ng = (mesh.V[t[1]] - mesh.V[t[0]]).cross(mesh.V[t[2]] - mesh.V[t[0]]);
    const bool back = ng.dot(dir) > 0;
    Vec3 n = normals.empty() ? ng : Vec3(w * normals[t[0]] + u * normals[t[1]] + v * normals[t[2]]);
    if (n.squaredNorm() == 0) n = ng;
    if (n.squaredNorm() > 0) n.normalize();
    if (n.dot(dir) > 0) n = -n;  // light the side that faces the viewer
    Vec3 color;
    if (opt.wireframe && std::min({w, u, v}) < opt.wire_width) {
      color = kWire;
    } else {
      const double light = 0.18 + 0.72 * std::max(0.0, n.dot(light_key)) + 0.28 * std::max(0.0, n.dot(light_fill));
      color = light * (back ? kBack : kFront);
    }
    for (int k = 0; k < 3; ++k) {
      const double c = std::pow(std::clamp(color[k], 0.0, 1.0), 1.0 / 2.2);  // display gamma
      px[k] = static_cast<uint8_t>(std::lround(255.0 * c));
    }
  }
};

Image render_in_arena(const TriMesh& mesh, const Box& frame, const RenderOptions& opt, const Exec& exec) {
  if (opt.width <= 0 || opt.height <= 0)
    throw OptionError("render: image size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                     " is not positive");
  check_mesh(mesh);
  if (!frame.lo.allFinite() || !frame.hi.allFinite()) throw InputError("render: the frame box is not finite");
  const Camera cam = make_camera(frame, opt);
  const Scene scene(mesh, cam.center);
  const std::vector<Vec3> normals = opt.smooth ? vertex_normals(mesh) : std::vector<Vec3>{};
  Image img;
  img.width = opt.width;
  img.height = opt.height;
  img.rgb.assign(3 * static_cast<size_t>(opt.width) * opt.height, 0);
  const Renderer r{mesh, normals, opt, cam, scene.scene,
                   (-cam.forward + 0.6 * cam.up - 0.5 * cam.right).normalized(),
                   (-0.4 * cam.forward + 0.8 * cam.right - 0.3 * cam.up).normalized(), &img};
  mm::for_range(exec, int32_t{0}, opt.height, 1, [&](int32_t lo, int32_t hi) {
    for (int32_t y = lo; y < hi; ++y) r.row(y);
  });
  return img;
}

}  // namespace

Box mesh_box(const TriMesh& mesh) {
  if (mesh.F.empty()) throw InputError("render: the mesh has no faces");
  Box b{Vec3::Constant(std::numeric_limits<double>::infinity()),
        Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (const Tri& t : mesh.F)
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= mesh.num_vertices()) continue;  // reported by render_image
      b.lo = b.lo.cwiseMin(mesh.V[t[k]]);
      b.hi = b.hi.cwiseMax(mesh.V[t[k]]);
    }
  return b;
}

Box box_union(const Box& a, const Box& b) { return {a.lo.cwiseMin(b.lo), a.hi.cwiseMax(b.hi)}; }

Image render_image(const TriMesh& mesh, const Box& frame, const RenderOptions& opt, const Exec& exec) {
  return with_threads(exec, [&] { return render_in_arena(mesh, frame, opt, exec); });  // Embree's build too
}

}  // namespace mm
