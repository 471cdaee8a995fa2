// The local smoothing of the in-between frames where they intersect themselves
// (engine/morph/untangle.hpp): a vertex driven through the far side of a sphere in the middle frames is
// pulled back at every sample time, the ends are untouched and the correction eases in, clean frames get
// no round, and the serial and parallel paths agree bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/check/surface_defects.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/morph/untangle.hpp"

using namespace mm;

namespace {

const Exec kSerial{true, 0}, kParallel{false, 0};
const std::vector<double> kSamples = {1 / 32., 1 / 16., 1 / 8., 2 / 8., 3 / 8., 4 / 8., 5 / 8., 6 / 8., 7 / 8.,
                                      15 / 16., 31 / 32.};

// A unit icosphere whose vertex 0 goes, in the middle frames, through the centre and out beyond the far
// side (to -1.6 times where it was at t = 1/2), and back: its faces cut through the far side's.
struct Pierced {
  TriMesh sphere = make_icosphere(3);
  std::vector<Vec3> at(double t) const {
    std::vector<Vec3> X = sphere.V;
    X[0] *= 1.0 - 2.6 * std::sin(std::numbers::pi * t);
    return X;
  }
  Untangle::Frames frames() const {
    return [this](const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) {
      out.resize(t.size());
      for (size_t k = 0; k < t.size(); ++k) out[k] = at(t[k]);
    };
  }
};

TEST(Untangle, VertexDrivenThroughTheFarSideIsPulledBackAtEverySampleTime) {
  const Pierced p;
  ASSERT_GT(count_self_intersections(p.at(0.5), p.sphere.F, kParallel), 0);
  const Untangle u(p.sphere.V, p.sphere.V, p.sphere.F, p.frames(), kParallel);
  EXPECT_GT(u.report().pairs_before, 0);
  EXPECT_EQ(u.report().pairs_after, 0);
  EXPECT_GE(u.report().rounds, 1);
  for (double t : kSamples) {
    std::vector<Vec3> X = p.at(t);
    u.apply(t, X);
    EXPECT_EQ(count_self_intersections(X, p.sphere.F, kParallel), 0) << "t = " << t;
  }
}

TEST(Untangle, EndsAreUntouchedAndTheCorrectionEasesIn) {
  const Pierced p;
  const Untangle u(p.sphere.V, p.sphere.V, p.sphere.F, p.frames(), kParallel);
  ASSERT_GE(u.report().rounds, 1);
  for (double t : {0.0, 1.0}) {
    std::vector<Vec3> X = p.at(t);
    u.apply(t, X);
    EXPECT_EQ(X, p.at(t));
  }
  // The correction's largest move at time t, against its full size in the middle.
  auto moved = [&](double t) {
    std::vector<Vec3> X = p.at(t);
    const std::vector<Vec3> before = X;
    u.apply(t, X);
    double d = 0.0;
    for (size_t i = 0; i < X.size(); ++i) d = std::max(d, (X[i] - before[i]).norm());
    return d;
  };
  EXPECT_GT(moved(0.5), 0.1);
  EXPECT_LT(moved(1e-3), 1e-3);  // s(t) ~ 3 (t / tau)^2 and the frame itself barely moved there
  EXPECT_LT(moved(1.0 - 1e-3), 1e-3);
}

TEST(Untangle, CleanFramesGetNoRoundAndStayBitwise) {
  const TriMesh s = make_icosphere(3);
  const Untangle::Frames frames = [&](const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) {
    out.resize(t.size());
    for (size_t k = 0; k < t.size(); ++k) {
      out[k] = s.V;
      for (Vec3& x : out[k]) x *= 1.0 + t[k];  // a growing sphere: never intersects itself
    }
  };
  const Untangle u(s.V, s.V, s.F, frames, kParallel);
  EXPECT_EQ(u.report().rounds, 0);
  EXPECT_EQ(u.report().pairs_before, 0);
  std::vector<Vec3> X = s.V;
  u.apply(0.5, X);
  EXPECT_EQ(X, s.V);
}

TEST(Untangle, SerialEqualsParallelBitwise) {
  const Pierced p;
  const Untangle a(p.sphere.V, p.sphere.V, p.sphere.F, p.frames(), kSerial),
      b(p.sphere.V, p.sphere.V, p.sphere.F, p.frames(), kParallel);
  EXPECT_EQ(a.report().rounds, b.report().rounds);
  EXPECT_EQ(a.report().vertices, b.report().vertices);
  for (double t : {0.1, 0.5, 0.77}) {
    std::vector<Vec3> X = p.at(t), Y = p.at(t);
    a.apply(t, X);
    b.apply(t, Y);
    EXPECT_EQ(X, Y) << "t = " << t;
  }
}

}  // namespace
