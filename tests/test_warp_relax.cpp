// relax_pinned (engine/warp/relax_pinned.hpp): the relaxation after the warp keeps a valid embedding
// valid, leaves the pinned vertices where they are, lowers the area distortion of a squeezed embedding,
// and gives the same result on the serial and the parallel path.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/core/sphere_embedding.hpp"
#include "engine/sphere/distortion.hpp"
#include "engine/warp/align.hpp"
#include "engine/warp/relax_pinned.hpp"
#include "tests/test_warp_shapes.hpp"

using namespace mm;

TEST(RelaxPinned, LowersDistortionKeepsValidityAndPins) {
  const TriMesh m = warp_test::icosphere(4);
  // A Moebius zoom of 9x around +z: valid, areas off by up to e^+-4.4 of their 3D share.
  std::vector<Vec3> S = m.V;
  for (Vec3& p : S) p = snap_to_sphere(moebius_map(Vec3(0, 0, 0.8), p));
  ASSERT_TRUE(validate_sphere_embedding(S, m.F, Exec{}).ok());
  const std::vector<int32_t> pinned = {0, 7, 100, 1000};
  const std::vector<Vec3> before = S;
  const double d0 = sphere_distortion(m.V, S, m.F, Exec{}).area_log_mean;
  std::vector<Vec3> serial = S;
  const int64_t moves = relax_pinned(S, m.V, m.F, pinned, 10, Exec{false, 0});
  relax_pinned(serial, m.V, m.F, pinned, 10, Exec{true, 1});
  EXPECT_GT(moves, 0);
  EXPECT_TRUE(validate_sphere_embedding(S, m.F, Exec{}).ok());
  for (int32_t v : pinned) EXPECT_EQ(S[v], before[v]) << v;
  const double d1 = sphere_distortion(m.V, S, m.F, Exec{}).area_log_mean;
  EXPECT_LT(d1, 0.95 * d0) << d0 << " -> " << d1;  // measured 2.79 -> 2.52: a global zoom relaxes slowly
  EXPECT_EQ(std::memcmp(S.data(), serial.data(), S.size() * sizeof(Vec3)), 0);
  // No sweeps, no change.
  std::vector<Vec3> same = before;
  EXPECT_EQ(relax_pinned(same, m.V, m.F, pinned, 0, Exec{}), 0);
  EXPECT_EQ(same, before);
}
