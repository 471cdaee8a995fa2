// Paper 3.4 on real models (extended tier: skipped without MM_SHARED_MODELS): the shared feature pairs
// through the real sphere stage (read, prepare, PCA pose, sphere_map), then the warp, in both directions.
// Checks: the warp never fails, both embeddings stay valid, every pair meets (< 1e-9, in fact exactly).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "engine/check/prepare_input.hpp"
#include "engine/core/sphere_embedding.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"
#include "engine/warp/warp.hpp"

using namespace mm;

namespace {

struct Side {
  MorphInput in;
  std::vector<Vec3> S;
};

Side load(const std::string& file) {
  Side s;
  s.in = prepare_input(read_mesh(std::string(MM_SHARED_MODELS) + "/" + file), file);
  TriMesh n = s.in.mesh;
  apply_pose(pca_pose(n.V, n.F), n.V);
  s.S = sphere_map(n, SphereOptions{}, Exec{}).S;
  return s;
}

void warp_pair(const std::string& a, const std::string& b, const std::string& pairs_file, bool reverse) {
  if (!std::filesystem::exists(MM_SHARED_MODELS)) GTEST_SKIP() << "no shared models";
  Side src = load(reverse ? b : a), tgt = load(reverse ? a : b);
  const Side& fa = reverse ? tgt : src;  // the pair file's source side
  const Side& fb = reverse ? src : tgt;
  std::vector<std::string> warnings;
  std::vector<FeaturePair> pairs =
      read_features(std::string(MM_SHARED_MODELS) + "/pairs/" + pairs_file,
                    FeatureSide{"source", &fa.in.mesh.V, &fa.in.from_file},
                    FeatureSide{"target", &fb.in.mesh.V, &fb.in.from_file}, warnings);
  ASSERT_GT(pairs.size(), 2u);
  if (reverse)
    for (FeaturePair& p : pairs) std::swap(p.source, p.target);
  const WarpReport rep = warp_embeddings(src.S, src.in.mesh.F, tgt.S, tgt.in.mesh.F, pairs, WarpOptions{}, Exec{});
  const SphereValidity vs = validate_sphere_embedding(src.S, src.in.mesh.F, Exec{}),
                       vt = validate_sphere_embedding(tgt.S, tgt.in.mesh.F, Exec{});
  EXPECT_TRUE(vs.ok()) << vs.summary();
  EXPECT_TRUE(vt.ok()) << vt.summary();
  for (const FeaturePair& p : pairs) EXPECT_LT((src.S[p.source] - tgt.S[p.target]).norm(), 1e-9) << p.name;
  EXPECT_EQ(rep.source.max_control_residual, 0.0);
  EXPECT_EQ(rep.target.max_control_residual, 0.0);
}

}  // namespace

TEST(WarpModels, SpotCow) { warp_pair("spot.obj", "cow.off", "spot-cow.json", false); }
TEST(WarpModels, CowSpot) { warp_pair("spot.obj", "cow.off", "spot-cow.json", true); }
