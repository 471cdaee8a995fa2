// Branching test shapes as implicit functions (smooth unions of tapering tubes, spheres and a rounded
// box; Quilez-style distance bounds), polygonized by marching tetrahedra (polygonize.hpp) and refined on the surface (refine.hpp).
// Invariant: each value function is Lipschitz with the constant handed to the polygonizer, tubes are never
// thinner than 0.75 grid cells (so they are sampled, not broken), neighbouring features stay apart by
// several cells at the minimum resolution, and the result is checked closed, genus 0, one component.
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/gen/polygonize.hpp"
#include "engine/gen/refine.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/topology.hpp"

namespace mm {

namespace {

constexpr int kChunk = 8;  // segments per bounding box of a tube
constexpr double kPi = 3.14159265358979323846;

// A tapering tube along a polyline: min over its segments of (distance to segment - lerped radius).
struct Tube {
  std::vector<Vec3> p;
  std::vector<double> r;
  std::vector<Vec3> lo, hi;  // per chunk of segments: box of the end balls
  Vec3 box_lo = Vec3::Constant(1e300), box_hi = Vec3::Constant(-1e300);  // of all the chunks
};

Tube make_tube(std::vector<Vec3> p, std::vector<double> r, double rmin) {
  Tube t{std::move(p), std::move(r), {}, {}};
  for (double& x : t.r) x = std::max(x, rmin);
  const size_t nseg = t.p.size() - 1;
  for (size_t s = 0; s < nseg; s += kChunk) {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (size_t i = s; i <= std::min(s + kChunk, nseg); ++i) {
      lo = lo.cwiseMin(t.p[i] - Vec3::Constant(t.r[i]));
      hi = hi.cwiseMax(t.p[i] + Vec3::Constant(t.r[i]));
    }
    t.lo.push_back(lo);
    t.hi.push_back(hi);
    t.box_lo = t.box_lo.cwiseMin(lo);
    t.box_hi = t.box_hi.cwiseMax(hi);
  }
  return t;
}

double lipschitz_of(const Tube& t) {
  double L = 1.0;
  for (size_t i = 0; i + 1 < t.p.size(); ++i)
    L = std::max(L, 1.0 + std::abs(t.r[i + 1] - t.r[i]) / (t.p[i + 1] - t.p[i]).norm());
  return L;
}

// Outside the box [lo, hi] at a distance whose square is d2, with best above every value there.
bool beyond(double d2, double best) { return d2 > 0.0 && (best <= 0.0 || d2 > best * best * (1.0 + 1e-12)); }

// min(limit, tube value at q); the tube, and then chunks, whose box is farther than the running minimum
// are skipped (every segment's balls lie in its chunk box, so outside the box the value is at least the
// box distance), and so are segments whose value cannot be below it, found without the root. The tests
// compare squares with a relative margin of 1e-12, so that they skip only what comparing the distances
// themselves skips: the result is the same bits as evaluating everything.
double tube_value(const Tube& t, const Vec3& q, double limit) {
  double best = limit;
  if (beyond((t.box_lo - q).cwiseMax(q - t.box_hi).cwiseMax(0.0).squaredNorm(), best)) return best;
  const size_t nseg = t.p.size() - 1;
  for (size_t c = 0; c < t.lo.size(); ++c) {
    if (beyond((t.lo[c] - q).cwiseMax(q - t.hi[c]).cwiseMax(0.0).squaredNorm(), best)) continue;
    for (size_t s = c * kChunk; s < std::min((c + 1) * kChunk, nseg); ++s) {
      const Vec3 ab = t.p[s + 1] - t.p[s];
      const double u = std::clamp((q - t.p[s]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double r = t.r[s] + u * (t.r[s + 1] - t.r[s]), e2 = (q - t.p[s] - u * ab).squaredNorm();
      // The value is sqrt(e2) - r >= -r: below best only if best + r > 0 and e2 < (best + r)^2.
      if (best + r <= 0.0 || e2 > (best + r) * (best + r) * (1.0 + 1e-12)) continue;
      best = std::min(best, std::sqrt(e2) - r);
    }
  }
  return best;
}

// Polynomial smooth minimum (blend width k); Lipschitz if a and b are.
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * k * h * h;
}

// value = blend of a base function and tubes; a tube is evaluated only where it can change the blend.
struct Blend {
  std::function<double(const Vec3&)> base;
  Vec3 base_lo, base_hi;
  std::vector<Tube> tubes;
  double k;

  double operator()(const Vec3& q) const {
    double v = base(q);
    for (const Tube& t : tubes) {
      const double limit = v + k, tv = tube_value(t, q, limit);
      if (tv < limit) v = smin(v, tv, k);
    }
    return v;
  }
  Implicit implicit() const {
    Implicit fn{*this, base_lo, base_hi, 1.0};
    for (const Tube& t : tubes) {
      fn.lipschitz = std::max(fn.lipschitz, lipschitz_of(t));
      for (size_t c = 0; c < t.lo.size(); ++c) {
        fn.lo = fn.lo.cwiseMin(t.lo[c]);
        fn.hi = fn.hi.cwiseMax(t.hi[c]);
      }
    }
    fn.lo -= Vec3::Constant(k);
    fn.hi += Vec3::Constant(k);
    return fn;
  }
};

TriMesh polygonize_checked(const Blend& blend, int res, const std::string& what) {
  const Implicit fn = blend.implicit();
  TriMesh mesh = keep_largest_component(polygonize(fn, res));
  refine_on_surface(mesh, fn, 3);
  require_closed_genus0(mesh, what);
  return mesh;
}

void require_res(int res, int min_res, const char* name) {
  if (res < min_res)
    throw OptionError(std::string(name) + ": resolution " + std::to_string(res) + " is below " +
                     std::to_string(min_res));
}

double round_box(const Vec3& q, const Vec3& half, double r) {
  const Vec3 d = q.cwiseAbs() - half;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0) - r;
}

// A finger: a chain of segments from `start` along `dir`, each joint bending by `bend` radians about
// `axis`, radius tapering from r0 to r1.
Tube finger(Vec3 start, Vec3 dir, const Vec3& axis, const std::vector<double>& len, double bend, double r0,
            double r1, double rmin) {
  std::vector<Vec3> p{start};
  std::vector<double> r{r0};
  const Eigen::AngleAxisd rot(bend, axis);
  for (size_t i = 0; i < len.size(); ++i) {
    p.push_back(p.back() + len[i] * dir);
    r.push_back(r0 + (r1 - r0) * double(i + 1) / double(len.size()));
    dir = rot * dir;
  }
  return make_tube(std::move(p), std::move(r), rmin);
}

}  // namespace

TriMesh make_hand(int res) {
  require_res(res, 48, "make_hand");
  const double rmin = 0.75 * 2.9 / res;  // 2.9 ~ longest side of the hand's box
  Blend b;
  const Vec3 half(0.42, 0.5, 0.08);
  b.base = [half](const Vec3& q) { return round_box(q, half, 0.1); };
  b.base_lo = -half - Vec3::Constant(0.1);
  b.base_hi = half + Vec3::Constant(0.1);
  b.k = 0.06;
  const double xs[4] = {-0.33, -0.11, 0.11, 0.33}, deg[4] = {-15.0, -5.0, 5.0, 15.0};
  const double scale[4] = {0.85, 1.0, 1.05, 0.95};
  for (int i = 0; i < 4; ++i) {
    const double a = deg[i] * kPi / 180.0;
    const Vec3 dir(std::sin(a), std::cos(a), 0.0), axis(std::cos(a), -std::sin(a), 0.0);
    const double s = scale[i];
    b.tubes.push_back(finger(Vec3(xs[i], 0.4, 0.0), dir, axis, {0.55 * s, 0.42 * s, 0.33 * s}, 0.2,
                             0.09, 0.072, rmin));
  }
  const double a = 55.0 * kPi / 180.0;
  b.tubes.push_back(finger(Vec3(0.3, -0.2, 0.0), Vec3(std::sin(a), std::cos(a), 0.0),
                           Vec3(std::cos(a), -std::sin(a), 0.0), {0.5, 0.38, 0.3}, 0.25, 0.11, 0.085,
                           rmin));
  return polygonize_checked(b, res, "make_hand(" + std::to_string(res) + ")");
}

TriMesh make_octopus(int res) {
  require_res(res, 64, "make_octopus");
  const double rmin = 0.75 * 4.3 / res;
  Blend b;
  b.base = [](const Vec3& q) {
    return smin((q - Vec3(0, 0, 0.35)).norm() - 0.75, (q - Vec3(0, 0, -0.1)).norm() - 0.6, 0.2);
  };
  b.base_lo = Vec3(-0.75, -0.75, -0.7);
  b.base_hi = Vec3(0.75, 0.75, 1.1);
  b.k = 0.08;
  // Each tentacle lies in a vertical plane: out and down, then curling up and back (tangent turns 5 rad).
  const int n = 48;
  const double length = 2.6, ds = length / n;
  for (int i = 0; i < 8; ++i) {
    const double th = 2.0 * kPi * (i + 0.5) / 8.0;
    const Vec3 u(std::cos(th), std::sin(th), 0.0), z(0, 0, 1);
    std::vector<Vec3> p{0.3 * u - 0.3 * z};
    std::vector<double> r{0.15};
    for (int j = 0; j < n; ++j) {
      const double s = (j + 0.5) * ds, phi = -0.6 + 5.0 * std::pow(s / length, 2.2);
      p.push_back(p.back() + ds * (std::cos(phi) * u + std::sin(phi) * z));
      r.push_back(0.15 + (0.045 - 0.15) * (j + 1) / n);
    }
    b.tubes.push_back(make_tube(std::move(p), std::move(r), rmin));
  }
  return polygonize_checked(b, res, "make_octopus(" + std::to_string(res) + ")");
}

TriMesh make_spiky_blob(int res, int spikes) {
  require_res(res, 48, "make_spiky_blob");
  if (spikes < 1 || spikes > 400)
    throw OptionError("make_spiky_blob: " + std::to_string(spikes) + " spikes, expected 1..400");
  const double rmin = 0.75 * 4.6 / res;
  Blend b;
  b.base = [](const Vec3& q) { return q.norm() - 1.0; };
  b.base_lo = Vec3::Constant(-1.0);
  b.base_hi = Vec3::Constant(1.0);
  b.k = 0.08;
  // Fibonacci directions; base radius a fifth of the spacing, tapering to a thin tip at distance 2.2.
  const double spacing = std::sqrt(4.0 * kPi / spikes), rb = std::min(0.2, 0.2 * spacing), rt = 0.03;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < spikes; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / spikes, s = std::sqrt(1.0 - z * z), a = golden * i;
    const Vec3 d(s * std::cos(a), s * std::sin(a), z);
    b.tubes.push_back(make_tube({0.6 * d, 2.2 * d}, {rb + (rb - rt) * 0.4 / 1.2, rt}, rmin));
  }
  return polygonize_checked(b, res, "make_spiky_blob(" + std::to_string(res) + ")");
}

}  // namespace mm
