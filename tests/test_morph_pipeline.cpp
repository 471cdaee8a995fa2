// The complete morph (paper 3.1-3.6) on generated inputs: output folder contents, exactness at t = 1,
// approximation at t = 0, feature coincidence, topology modes, atomic output, determinism, and the
// serial-vs-parallel comparison.
#include <gtest/gtest.h>

#include <unistd.h>

#include <tuple>

#include "engine/check/hausdorff.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/morph/compare.hpp"
#include "engine/morph/morph.hpp"
#include "tests/morph_fixtures.hpp"

using namespace mm;
namespace fs = std::filesystem;

namespace {

MorphOptions small_options() {
  MorphOptions o;
  o.frames = 5;
  o.error_samples = 20000;
  return o;
}

// The source: a bumpy icosphere written to a file; the target: the generated U capsule.
struct Inputs {
  fs::path dir = test::temp_dir("morph");
  std::string source = (dir / "blob.obj").string();
  std::string target = "gen:u-capsule:10";
  Inputs() {
    TriMesh m = make_icosphere(3);
    for (Vec3& p : m.V) p *= 1.0 + 0.2 * std::sin(3 * p.x()) * std::cos(2 * p.y());
    write_mesh(source, m);
  }
};

}  // namespace

TEST(Morph, WritesAWholeMorph) {
  Inputs in;
  const fs::path out = in.dir / "out";
  const nlohmann::json r = morph_files(in.source, in.target, small_options(), Exec{}, out);
  for (const char* f : {"meta_source.obj", "meta_target.obj", "sphere_source.obj", "sphere_target.obj", "report.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.obj", i);
    EXPECT_TRUE(fs::is_regular_file(out / "frames" / name)) << name;
  }
  const TriMesh src = read_mesh(in.source), tgt = make_shape("u-capsule", 10);
  const TriMesh m0 = read_mesh((out / "meta_source.obj").string());
  const TriMesh m1 = read_mesh((out / "meta_target.obj").string());
  const TriMesh f0 = read_mesh((out / "frames/frame_0000.obj").string());
  const TriMesh f4 = read_mesh((out / "frames/frame_0004.obj").string());
  EXPECT_EQ(m0.F, m1.F);
  // Frames hold float-rounded positions (Precision::Single, the default); meta_*.obj every bit.
  ASSERT_EQ(f0.V.size(), m0.V.size());
  for (size_t i = 0; i < f0.V.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(static_cast<float>(f0.V[i][k]), static_cast<float>(m0.V[i][k])) << i;
      ASSERT_EQ(static_cast<float>(f4.V[i][k]), static_cast<float>(m1.V[i][k])) << i;
    }
  HausdorffOptions h;
  h.samples = 20000;
  // The default morph mesh (the simplified overlay) is within its tolerance (0.2% at the attached points)
  // of both inputs; between them the bound is the shared-pair tier's 0.5%.
  EXPECT_LT(hausdorff_relative(tgt, m1, h, Exec{}), 0.005);
  EXPECT_LT(hausdorff_relative(src, m0, h, Exec{}), 0.005);
  // The sphere outputs keep the inputs' own vertex order and faces.
  const TriMesh s0 = read_mesh((out / "sphere_source.obj").string());
  EXPECT_EQ(s0.F, src.F);
  EXPECT_TRUE(validate_sphere_embedding(s0.V, s0.F, Exec{}).ok());
  EXPECT_LE(r["morph"]["vertices"].get<int64_t>(), 1.2 * static_cast<double>(src.num_vertices() + tgt.num_vertices()));
}

TEST(Morph, FeaturesCoincideAfterTheWarp) {
  Inputs in;
  const fs::path feats = in.dir / "features.json";
  // Extremes along x of each side: the first, and the last vertex, as index pairs.
  test::write_text(feats, R"({"pairs": [{"name": "a", "source": 0, "target": 0},
                                        {"name": "b", "source": 100, "target": 200},
                                        {"name": "c", "source": 400, "target": 50}]})");
  MorphOptions o = small_options();
  o.features = feats.string();
  o.frames = 0;
  const MorphComputation c = compute_morph(in.source, in.target, o, Exec{});
  ASSERT_EQ(c.pairs.size(), 3u);
  for (const FeaturePair& p : c.pairs) EXPECT_LE((c.src.sphere.S[p.source] - c.tgt.sphere.S[p.target]).norm(), 1e-9);
  EXPECT_TRUE(c.warped_src.ok()) << c.warped_src.summary();
  EXPECT_TRUE(c.warped_tgt.ok()) << c.warped_tgt.summary();
}

TEST(Morph, SourceTopologyKeepsTheSourceMesh) {
  Inputs in;
  MorphOptions o = small_options();
  o.topology = Topology::Source;
  const MorphComputation c = compute_morph(in.source, in.target, o, Exec{});
  const TriMesh src = read_mesh(in.source);
  EXPECT_EQ(c.start.V, src.V);
  EXPECT_EQ(c.start.F, src.F);
  HausdorffOptions h;
  h.samples = 0;
  // Every mapped vertex lies on the target surface.
  EXPECT_LT(hausdorff_one_sided(TriMesh{c.end, c.start.F}, make_shape("u-capsule", 10), h, Exec{}).max, 1e-9);
}

// --topology overlay is both inputs exactly; --topology pseudo (the paper's) is the target at t = 1 and
// approximates the source at t = 0.
TEST(Morph, OverlayIsBothInputsAndPseudoIsTheTargetAtTOne) {
  Inputs in;
  const TriMesh src = read_mesh(in.source), tgt = make_shape("u-capsule", 10);
  HausdorffOptions h;
  h.samples = 20000;
  for (const auto& [topology, at_start, at_end] : {std::tuple{Topology::Overlay, 1e-9, 1e-9}, std::tuple{Topology::Pseudo, 0.1, 1e-6}}) {
    MorphOptions o = small_options();
    o.topology = topology;
    const MorphComputation c = compute_morph(in.source, in.target, o, Exec{});
    EXPECT_LT(hausdorff_relative(src, c.start, h, Exec{}), at_start) << to_string(topology);
    EXPECT_LT(hausdorff_relative(tgt, TriMesh{c.end, c.start.F}, h, Exec{}), at_end) << to_string(topology);
  }
}

TEST(Morph, FailedRunLeavesNothing) {
  Inputs in;
  const fs::path bad = in.dir / "open.obj";
  test::write_open_mesh(bad);
  const fs::path out = in.dir / "never";
  EXPECT_THROW(morph_files(in.source, bad.string(), small_options(), Exec{}, out), InputError);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(in.dir))
    EXPECT_EQ(e.path().filename().string().find(".never.tmp"), std::string::npos) << e.path();
}

TEST(Morph, MemoryLimitRefusesTheDefaultMorphMeshAfterReadingAndWritesNothing) {
  Inputs in;
  MorphOptions opt = small_options();
  opt.memory_limit_gb = 1e-6;
  std::vector<std::string> stages;
  const fs::path out = in.dir / "never";
  try {
    morph_files(in.source, in.target, opt, Exec{}, out, [&](const std::string& s) { stages.push_back(s); });
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--memory-limit"), std::string::npos) << what;
    EXPECT_NE(what.find("--topology pseudo"), std::string::npos) << what;
    EXPECT_NE(what.find(in.source), std::string::npos) << what;
  }
  EXPECT_EQ(stages, std::vector<std::string>{"read"});
  EXPECT_FALSE(fs::exists(out));
  opt.topology = Topology::Source;  // the limit is the default morph mesh's only
  EXPECT_NO_THROW(morph_files(in.source, in.target, opt, Exec{}, in.dir / "source-topology"));
}

TEST(Morph, TwoBadInputsNameTheSourceOnBothPaths) {
  Inputs in;
  const fs::path bad_source = in.dir / "open_source.obj", bad_target = in.dir / "open_target.obj";
  test::write_open_mesh(bad_source);
  test::write_open_mesh(bad_target);
  for (bool serial : {true, false}) {
    try {
      compute_morph(bad_source.string(), bad_target.string(), small_options(), Exec{serial, 0});
      FAIL() << "open inputs accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("open_source.obj"), std::string::npos) << e.what();
    }
  }
}

TEST(Morph, ParallelResultDoesNotDependOnThreadCount) {
  Inputs in;
  const MorphComputation a = compute_morph(in.source, in.target, small_options(), Exec{false, 1});
  const MorphComputation b = compute_morph(in.source, in.target, small_options(), Exec{false, 2});
  EXPECT_EQ(a.start.F, b.start.F);
  EXPECT_EQ(a.start.V, b.start.V);
  EXPECT_EQ(a.end, b.end);
  EXPECT_EQ(a.src.sphere.S, b.src.sphere.S);
  EXPECT_EQ(a.tgt.sphere.S, b.tgt.sphere.S);
}

TEST(Morph, SerialPathGivesAValidMorphToo) {
  Inputs in;
  const MorphComputation c = compute_morph(in.source, in.target, small_options(), Exec{true, 0});
  EXPECT_TRUE(c.warped_src.ok());
  EXPECT_TRUE(c.warped_tgt.ok());
  EXPECT_GT(c.start.num_faces(), 0);
}

// The policy reaches every stage: a serial morph (flattening included) starts no parallel region, and a
// parallel one does (so the count can tell).
TEST(Morph, SerialRunStartsNoParallelRegion) {
  Inputs in;
  const int64_t before = parallel_regions().load();
  compute_morph(in.source, in.target, small_options(), Exec{true, 0});
  EXPECT_EQ(parallel_regions().load(), before);
  compute_morph(in.source, in.target, small_options(), Exec{false, 2});
  EXPECT_GT(parallel_regions().load(), before);
}

// `metamorph compare`: its serial run reaches the serial flattening (a different move order, so a different
// move count on these inputs), and its parallel runs agree bit for bit.
TEST(Compare, SerialRunUsesTheSerialFlatteningAndParallelRunsAgree) {
  Inputs in;
  const CompareResult r = compare_paths(in.source, in.target, small_options(), 2);
  ASSERT_EQ(r.runs.size(), 3u);
  const RunSummary &serial = r.runs[0], &one = r.runs[1], &two = r.runs[2];
  EXPECT_NE(serial.target_flatten_moves, one.target_flatten_moves);  // the capsule needs moves; the blob none
  EXPECT_EQ(one.source_flatten_moves, two.source_flatten_moves);
  EXPECT_EQ(one.target_flatten_moves, two.target_flatten_moves);
  EXPECT_TRUE(r.thread_invariant);
  EXPECT_TRUE(r.all_valid);
}

// A pair without features takes, of the PCA frames' rotation and the correspondence's, the one whose
// frames at t = 1/4, 1/2 and 3/4 have fewer self-intersecting face pairs (the built-in pair, where the
// two differ: the PCA frames' has fewer there).
TEST(Morph, PairWithoutFeaturesTakesTheRotationWhoseFramesIntersectLess) {
  const std::string spot = std::string(MM_SOURCE_DIR) + "/tests/data/models/spot.obj";
  const MorphComputation c = compute_morph(spot, "gen:octopus", MorphOptions{}, Exec{});
  auto crossings = [&](const PosePath& p) {
    const FramePath path(c.start.V, c.end, c.start.F, Interpolation::Rigid, p, Exec{});
    std::vector<std::vector<Vec3>> X;
    path.frames({0.25, 0.5, 0.75}, X);
    int64_t n = 0;
    for (const std::vector<Vec3>& x : X) n += count_self_intersections(x, c.start.F, Exec{});
    return n;
  };
  const PosePath pca = make_pose_path(c.src.pose, c.tgt.pose, {}, {});
  const int64_t by_pca = crossings(pca), by_fit = crossings(fit_common_rotation(pca, c.start.V, c.end, c.start.F));
  ASSERT_NE(by_pca, by_fit);
  EXPECT_EQ(crossings(pose_path(c, Interpolation::Rigid, Exec{})), std::min(by_pca, by_fit));
}
