// Capsule sweep, see sweep.hpp.
#include "engine/gen/sweep.hpp"

#include <algorithm>
#include <cmath>


namespace mm {

TriMesh sweep_capsule(const std::function<Vec3(double)>& curve, double length, double radius, int around) {
  constexpr double kPi = 3.14159265358979323846;
  const int n = around;
  const int m = std::max(2, static_cast<int>(std::ceil(length / (2.0 * kPi * radius / n))));
  const int nc = std::max(2, n / 4);
  // Curve samples with tangents (central differences) and rotation-minimizing normals.
  std::vector<Vec3> x(m + 1), t(m + 1), nrm(m + 1);
  const double ds = length / m, eps = 1e-4 * ds;
  for (int i = 0; i <= m; ++i) {
    x[i] = curve(i * ds);
    const double a = std::max(0.0, i * ds - eps), b = std::min(length, i * ds + eps);
    t[i] = (curve(b) - curve(a)).normalized();
  }
  nrm[0] = t[0].unitOrthogonal();
  for (int i = 0; i < m; ++i) {
    const Vec3 v1 = x[i + 1] - x[i];
    const double c1 = v1.squaredNorm();
    const Vec3 rl = nrm[i] - (2.0 / c1) * v1.dot(nrm[i]) * v1, tl = t[i] - (2.0 / c1) * v1.dot(t[i]) * v1;
    const Vec3 v2 = t[i + 1] - tl;
    const double c2 = v2.squaredNorm();
    nrm[i + 1] = (c2 > 1e-300 ? Vec3(rl - (2.0 / c2) * v2.dot(rl) * v2) : rl).normalized();
  }
  // Rings: start cap (pole side first), tube, end cap; each ring is (centre, radius, frame index).
  TriMesh mesh;
  auto ring = [&](const Vec3& c, double r, int f) {
    const Vec3 b = t[f].cross(nrm[f]);
    for (int j = 0; j < n; ++j) {
      const double a = 2.0 * kPi * j / n;
      mesh.V.push_back(c + r * (std::cos(a) * nrm[f] + std::sin(a) * b));
    }
  };
  mesh.V.push_back(x[0] - radius * t[0]);
  for (int k = 1; k < nc; ++k) {
    const double phi = 0.5 * kPi * k / nc;
    ring(x[0] - radius * std::cos(phi) * t[0], radius * std::sin(phi), 0);
  }
  for (int i = 0; i <= m; ++i) ring(x[i], radius, i);
  for (int k = nc - 1; k >= 1; --k) {
    const double phi = 0.5 * kPi * k / nc;
    ring(x[m] + radius * std::cos(phi) * t[m], radius * std::sin(phi), m);
  }
  mesh.V.push_back(x[m] + radius * t[m]);
  // Faces: walking from the start pole, rings run counter-clockwise about the tangent, so quads
  // (A_j, A_j+1, B_j+1, B_j) between ring A and the next ring B face outward.
  const int rings = 2 * (nc - 1) + m + 1, last = static_cast<int>(mesh.V.size()) - 1;
  for (int j = 0; j < n; ++j) mesh.F.push_back({0, 1 + (j + 1) % n, 1 + j});
  for (int q = 0; q + 1 < rings; ++q) {
    const int a = 1 + q * n, b = a + n;
    for (int j = 0; j < n; ++j) {
      const int j1 = (j + 1) % n;
      mesh.F.push_back({a + j, a + j1, b + j1});
      mesh.F.push_back({a + j, b + j1, b + j});
    }
  }
  const int z = 1 + (rings - 1) * n;
  for (int j = 0; j < n; ++j) mesh.F.push_back({last, z + j, z + (j + 1) % n});
  return mesh;
}

}  // namespace mm
