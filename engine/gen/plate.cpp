// Thin plate: the boundary of a tensor-product grid on a box, mapped onto a box with rounded edges
// (the offset surface at distance r of a flat inner rectangle), p = c + r (q - c) / |q - c| with c the
// point of the inner box nearest to q. Grid lines in the rounded bands are placed at equal angles.
// Invariant: the grid boundary is a closed genus-0 quad mesh and the map is a bijection from the outer
// box onto the rounded box (central projection within each feature region), so the result is closed,
// genus 0 and outward oriented.
#include <cmath>
#include <string>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/topology.hpp"

namespace mm {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Grid coordinates along one axis: `bands` segments at equal angles over each rounded band of width r
// (tan spacing) and `flat` equal segments over [-inner, inner] (flat = 0: the single point 0).
std::vector<double> axis_coords(double inner, double r, int flat, int bands) {
  std::vector<double> x;
  for (int i = bands; i > 0; --i) x.push_back(-inner - r * std::tan(0.25 * kPi * i / bands));
  for (int i = 0; i <= flat; ++i) x.push_back(-inner + 2.0 * inner * i / std::max(flat, 1));
  for (int i = 1; i <= bands; ++i) x.push_back(inner + r * std::tan(0.25 * kPi * i / bands));
  return x;
}

}  // namespace

TriMesh make_thin_plate(int res) {
  if (res < 2 || res > 8192)
    throw OptionError("make_thin_plate: resolution " + std::to_string(res) + " is outside 2..8192");
  const double r = 0.01;
  const Vec3 inner(0.49, 0.49, 0.0);
  const int bands = std::max(1, (res + 20) / 40);
  const std::vector<double> c[3] = {axis_coords(inner[0], r, res, bands), axis_coords(inner[1], r, res, bands),
                                    axis_coords(inner[2], r, 0, bands)};
  const int64_t n[3] = {int64_t(c[0].size()), int64_t(c[1].size()), int64_t(c[2].size())};
  TriMesh mesh;
  std::unordered_map<int64_t, int32_t> id;
  auto vertex = [&](int64_t i, int64_t j, int64_t k) {
    const auto [it, fresh] = id.try_emplace(i + n[0] * (j + n[1] * k), int32_t(mesh.V.size()));
    if (fresh) {
      const Vec3 q(c[0][i], c[1][j], c[2][k]);
      const Vec3 p = q.cwiseMax(-inner).cwiseMin(inner);
      mesh.V.push_back(p + r * (q - p).normalized());
    }
    return it->second;
  };
  // Faces of the box: fixed axis a at its low or high end, grid axes (u, v) with e_u x e_v outward.
  const int faces[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}, {1, 0, 2}, {2, 0, 1}, {2, 1, 0}};
  for (int f = 0; f < 6; ++f) {
    const int a = faces[f][0], u = faces[f][1], v = faces[f][2];
    const int64_t fixed = f % 2 == 0 ? n[a] - 1 : 0;
    for (int64_t iu = 0; iu + 1 < n[u]; ++iu)
      for (int64_t iv = 0; iv + 1 < n[v]; ++iv) {
        int32_t q[4];
        const int64_t du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
        for (int k = 0; k < 4; ++k) {
          int64_t ijk[3];
          ijk[a] = fixed;
          ijk[u] = iu + du[k];
          ijk[v] = iv + dv[k];
          q[k] = vertex(ijk[0], ijk[1], ijk[2]);
        }
        if ((mesh.V[q[0]] - mesh.V[q[2]]).squaredNorm() <= (mesh.V[q[1]] - mesh.V[q[3]]).squaredNorm()) {
          mesh.F.push_back({q[0], q[1], q[2]});
          mesh.F.push_back({q[0], q[2], q[3]});
        } else {
          mesh.F.push_back({q[0], q[1], q[3]});
          mesh.F.push_back({q[1], q[2], q[3]});
        }
      }
  }
  require_closed_genus0(mesh, "make_thin_plate(" + std::to_string(res) + ")");
  return mesh;
}

}  // namespace mm
