// Swept test shapes: the U-bent capsule and the helical tube (sweep.hpp), plus the icosphere.
// Invariant: curves are unit speed, radius of curvature > tube radius, and distinct parts of each curve
// stay more than two tube radii apart, so the sweeps are embedded; results are checked closed genus 0.
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/gen/sweep.hpp"
#include "engine/gen/topology.hpp"

namespace mm {

namespace {
constexpr double kPi = 3.14159265358979323846;

void require_around(int res, const char* name) {
  if (res < 6 || res > 4096)
    throw OptionError(std::string(name) + ": resolution " + std::to_string(res) + " is outside 6..4096");
}
}  // namespace

TriMesh make_icosahedron() {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  TriMesh mesh;
  mesh.V = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
            {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  mesh.F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
            {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
            {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  return mesh;
}

TriMesh make_icosphere(int levels) {
  if (levels < 0 || levels > 9)
    throw OptionError("make_icosphere: " + std::to_string(levels) + " levels, expected 0..9");
  TriMesh mesh = make_icosahedron();
  for (Vec3& p : mesh.V) p.normalize();
  for (int l = 0; l < levels; ++l) {
    mesh = subdivide_midpoint(mesh);
    for (Vec3& p : mesh.V) p.normalize();
  }
  return mesh;
}

TriMesh make_u_capsule(int res) {
  require_around(res, "make_u_capsule");
  // Arm along -x at y = -0.25, half circle of radius 0.25 about the origin, arm back along +x.
  const double arm = 3.0, bend = 0.25, half = kPi * bend, length = 2.0 * arm + half;
  auto curve = [=](double s) -> Vec3 {
    if (s <= arm) return {arm - s, -bend, 0.0};
    if (s <= arm + half) {
      const double a = (s - arm) / bend;  // angle from -y, through -x, to +y
      return {-bend * std::sin(a), -bend * std::cos(a), 0.0};
    }
    return {s - arm - half, bend, 0.0};
  };
  TriMesh mesh = sweep_capsule(curve, length, 0.2, res);
  require_closed_genus0(mesh, "make_u_capsule(" + std::to_string(res) + ")");
  return mesh;
}

TriMesh make_spiral_tube(int res, double turns) {
  require_around(res, "make_spiral_tube");
  if (!(turns >= 0.5 && turns <= 64.0))
    throw OptionError("make_spiral_tube: " + std::to_string(turns) + " turns, expected 0.5..64");
  const double pitch = 0.6, c = pitch / (2.0 * kPi), speed = std::sqrt(1.0 + c * c);
  auto curve = [=](double s) -> Vec3 {
    const double a = s / speed;
    return {std::cos(a), std::sin(a), c * a};
  };
  TriMesh mesh = sweep_capsule(curve, 2.0 * kPi * turns * speed, 0.2, res);
  require_closed_genus0(mesh, "make_spiral_tube(" + std::to_string(res) + ")");
  return mesh;
}

}  // namespace mm
