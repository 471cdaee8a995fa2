// Distortion of a spherical parameterization (see distortion.hpp for the measures).
#include "engine/sphere/distortion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/parallel.hpp"
#include "engine/core/sphere_embedding.hpp"

namespace mm {
namespace {

inline double angle_between(const Vec3& u, const Vec3& w) { return std::atan2(u.cross(w).norm(), u.dot(w)); }

// Angle at a of the spherical triangle (a, b, c): between the tangents of the arcs a-b and a-c.
inline double sphere_corner(const Vec3& a, const Vec3& b, const Vec3& c) {
  return angle_between(b - b.dot(a) * a, c - c.dot(a) * a);
}

}  // namespace

SphereDistortion sphere_distortion(const std::vector<Vec3>& V, const std::vector<Vec3>& S,
                                   const std::vector<Tri>& F, const Exec& exec) {
  const size_t nf = F.size();
  std::vector<double> area3(nf), area_s(nf), angle(nf);
  auto body = [&](size_t lo, size_t hi) {
    for (size_t f = lo; f < hi; ++f) {
      const Tri& t = F[f];
      area3[f] = 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
      area_s[f] = spherical_triangle_area(S[t[0]], S[t[1]], S[t[2]]);
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) {
        const int32_t a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        sum += std::abs(sphere_corner(S[a], S[b], S[c]) - angle_between(V[b] - V[a], V[c] - V[a]));
      }
      angle[f] = sum;
    }
  };
  mm::for_range(exec, size_t{0}, nf, 4096, body);

  SphereDistortion d;
  if (nf == 0) return d;
  double total = 0.0, angle_sum = 0.0;
  for (size_t f = 0; f < nf; ++f) {
    total += area3[f];
    angle_sum += angle[f];
  }
  std::vector<double>& err = area_s;  // reused: per-face |log ratio|
  for (size_t f = 0; f < nf; ++f) {
    const double ratio = (area_s[f] / (4.0 * std::numbers::pi)) / (area3[f] / total);
    err[f] = std::abs(std::log(std::clamp(ratio, 1e-300, 1e300)));
  }
  double sum = 0.0;
  for (size_t f = 0; f < nf; ++f) {
    sum += err[f];
    d.area_log_max = std::max(d.area_log_max, err[f]);
  }
  d.area_log_mean = sum / double(nf);
  const size_t q = std::min(nf - 1, static_cast<size_t>(std::ceil(0.95 * double(nf))) - 1);
  std::nth_element(err.begin(), err.begin() + q, err.end());
  d.area_log_p95 = err[q];
  d.angle_mean = angle_sum / (3.0 * double(nf));
  return d;
}

}  // namespace mm
