#include "engine/core/sphere_embedding.hpp"

#include <tbb/blocked_range.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "engine/core/parallel.hpp"
#include "kernels/predicates.hpp"

namespace mm {

double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double det = a.dot(b.cross(c));
  const double den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
  return 2.0 * std::atan2(det, den);
}

std::string SphereValidity::summary() const {
  std::ostringstream s;
  s << flipped << " flipped, " << degenerate << " degenerate, " << off_sphere
    << " off the sphere, degree " << degree;
  if (first_bad_face >= 0) s << " (first bad face " << first_bad_face << ")";
  return s.str();
}

SphereValidity validate_sphere_embedding(const std::vector<Vec3>& S, const std::vector<Tri>& F,
                                         const Exec& exec) {
  const size_t nf = F.size();
  std::vector<int8_t> sign(nf);
  std::vector<double> area(nf);
  auto body = [&](size_t lo, size_t hi) {
    for (size_t f = lo; f < hi; ++f) {
      const Vec3 &a = S[F[f][0]], &b = S[F[f][1]], &c = S[F[f][2]];
      sign[f] = static_cast<int8_t>(orient_sphere(a, b, c));
      area[f] = spherical_triangle_area(a, b, c);
    }
  };
  mm::for_range(exec, size_t{0}, nf, 4096, body);

  SphereValidity v;
  double sum = 0.0;  // summed in face order: the same bits on every path
  for (size_t f = 0; f < nf; ++f) {
    sum += area[f];
    if (sign[f] <= 0) {
      (sign[f] < 0 ? v.flipped : v.degenerate)++;
      if (v.first_bad_face < 0) v.first_bad_face = static_cast<int32_t>(f);
    }
  }
  for (const Vec3& p : S)
    if (!(std::abs(p.norm() - 1.0) <= 1e-12)) ++v.off_sphere;
  v.degree = sum / (4.0 * std::numbers::pi);
  return v;
}

bool all_faces_positive(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Exec& exec) {
  auto body = [&](size_t lo, size_t hi) {
    for (size_t f = lo; f < hi; ++f)
      if (orient_sphere(S[F[f][0]], S[F[f][1]], S[F[f][2]]) <= 0) return false;
    return true;
  };
  if (exec.serial) return body(0, F.size());
  return mm::parallel_reduce(
      exec, tbb::blocked_range<size_t>(0, F.size(), 4096), true,
      [&](const tbb::blocked_range<size_t>& r, bool ok) { return ok && body(r.begin(), r.end()); },
      [](bool a, bool b) { return a && b; });
}

}  // namespace mm
