// The glb writer read back with tinygltf: the base is the morph at t = 0, the last target at weight 1
// gives t = 1 to float precision, the animation blends consecutive key frames, the reported key error is
// the one the file has, and quantized files stay within their quantization step.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gltf/write_glb.hpp"

namespace fs = std::filesystem;
using namespace mm;

namespace {

// An icosphere that turns by up to 90 degrees about z and stretches along x: a non-linear path.
struct Turning {
  TriMesh mesh = make_shape("icosphere", 0);
  void operator()(double t, std::vector<Vec3>& out) const {
    out.resize(mesh.V.size());
    const Eigen::Matrix3d R = Eigen::AngleAxisd(t * M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
    for (size_t i = 0; i < mesh.V.size(); ++i)
      out[i] = R * Vec3(mesh.V[i].x() * (1 + t), mesh.V[i].y(), mesh.V[i].z()) + Vec3(3 * t, 0, 0);
  }
};

tinygltf::Model load(const std::string& path) {
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, path)) << err;
  return m;
}

// Accessor a as doubles (normalized integers decoded as glTF says), count x components.
std::vector<double> read(const tinygltf::Model& m, int a) {
  const tinygltf::Accessor& acc = m.accessors[a];
  const tinygltf::BufferView& v = m.bufferViews[acc.bufferView];
  const int comps = acc.type == TINYGLTF_TYPE_SCALAR ? 1 : 3;
  const int size = tinygltf::GetComponentSizeInBytes(acc.componentType);
  const size_t stride = v.byteStride ? v.byteStride : size_t(comps * size);
  const unsigned char* base = m.buffers[v.buffer].data.data() + v.byteOffset + acc.byteOffset;
  std::vector<double> out;
  for (size_t i = 0; i < acc.count; ++i)
    for (int k = 0; k < comps; ++k) {
      const unsigned char* p = base + i * stride + k * size;
      double x = 0;
      switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: x = *reinterpret_cast<const float*>(p); break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: x = std::max(*reinterpret_cast<const int16_t*>(p) / 32767.0, -1.0); break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: x = std::max(*reinterpret_cast<const int8_t*>(p) / 127.0, -1.0); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: x = *reinterpret_cast<const uint16_t*>(p); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: x = *reinterpret_cast<const uint32_t*>(p); break;
        default: ADD_FAILURE() << "unexpected component type " << acc.componentType;
      }
      out.push_back(x);
    }
  return out;
}

// Positions the file gives at weights w, in world coordinates (the node's scale and translation applied).
std::vector<Vec3> positions(const tinygltf::Model& m, const std::vector<double>& w) {
  const tinygltf::Primitive& p = m.meshes[0].primitives[0];
  const std::vector<double> base = read(m, p.attributes.at("POSITION"));
  std::vector<double> x = base;
  for (size_t k = 0; k < w.size(); ++k) {
    if (w[k] == 0) continue;
    const std::vector<double> d = read(m, p.targets[k].at("POSITION"));
    for (size_t i = 0; i < x.size(); ++i) x[i] += w[k] * d[i];
  }
  const tinygltf::Node& n = m.nodes[0];
  const double s = n.scale.empty() ? 1.0 : n.scale[0];
  const Vec3 c = n.translation.empty() ? Vec3::Zero() : Vec3(n.translation[0], n.translation[1], n.translation[2]);
  std::vector<Vec3> out(x.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = s * Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]) + c;
  return out;
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

struct GltfWrite : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("mm-test-gltf-" + std::to_string(::getpid()));
  Turning path;
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const char* name) { return (dir / name).string(); }
  std::vector<Vec3> at(double t) const {
    std::vector<Vec3> V;
    path(t, V);
    return V;
  }
};

TEST_F(GltfWrite, BaseIsTimeZeroAndLastTargetAtWeightOneIsTimeOneToFloatPrecision) {
  GlbOptions opt;
  opt.keys = 5;
  const GlbReport r = write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{});
  EXPECT_EQ(r.keys, 5);
  EXPECT_EQ(r.targets, 4);
  EXPECT_EQ(r.bytes, int64_t(fs::file_size(file("a.glb"))));
  const tinygltf::Model m = load(file("a.glb"));
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.meshes[0].primitives[0].targets.size(), 4u);
  const double eps = 4e-7 * 6;  // a few float ulps of coordinates up to about 6
  EXPECT_LT(max_distance(positions(m, {0, 0, 0, 0}), at(0.0)), eps);
  EXPECT_LT(max_distance(positions(m, {0, 0, 0, 1}), at(1.0)), eps);
  EXPECT_LT(max_distance(positions(m, {0, 1, 0, 0}), at(0.5)), eps);
  // Indices are the faces, in order.
  const std::vector<double> idx = read(m, m.meshes[0].primitives[0].indices);
  ASSERT_EQ(idx.size(), 3 * path.mesh.F.size());
  for (size_t f = 0; f < path.mesh.F.size(); ++f)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(idx[3 * f + k], path.mesh.F[f][k]);
}

TEST_F(GltfWrite, AnimationBlendsConsecutiveKeysOverTheDuration) {
  GlbOptions opt;
  opt.keys = 4;
  opt.duration = 3.0;
  write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{});
  const tinygltf::Model m = load(file("a.glb"));
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::AnimationSampler& s = m.animations[0].samplers[0];
  EXPECT_EQ(m.animations[0].channels[0].target_path, "weights");
  const std::vector<double> times = read(m, s.input), w = read(m, s.output);
  ASSERT_EQ(times.size(), 4u);
  ASSERT_EQ(w.size(), 4u * 3u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(times[k], 3.0 * k / 3.0, 1e-6);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(w[k * 3 + j], k > 0 && j == k - 1 ? 1.0 : 0.0) << k << " " << j;
  }
}

TEST_F(GltfWrite, ReportedKeyErrorIsTheFilesErrorHalfwayBetweenKeys) {
  GlbOptions opt;
  opt.keys = 3;
  const GlbReport r = write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{});
  const tinygltf::Model m = load(file("a.glb"));
  const double diag = std::max(bbox_diagonal(at(0)), bbox_diagonal(at(1)));
  const double e = std::max(max_distance(positions(m, {0.5, 0}), at(0.25)),
                            max_distance(positions(m, {0.5, 0.5}), at(0.75))) / diag;
  EXPECT_GT(r.key_error_relative, 0.0);
  EXPECT_NEAR(r.key_error_relative, e, 1e-5);
  // More keys, less error.
  opt.keys = 9;
  EXPECT_LT(write_glb(file("b.glb"), path.mesh.F, path, false, opt, Exec{}).key_error_relative,
            r.key_error_relative / 10);
}

TEST_F(GltfWrite, AutoKeysAreWithinTheToleranceWithNoMoreThanTheEvenLevelThatIs) {
  GlbOptions opt;  // keys = 0: auto
  opt.key_error = 0.003;
  const GlbReport r = write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{});
  EXPECT_LE(r.key_error_relative, opt.key_error);
  ASSERT_GT(r.keys, 2);
  // The fewest evenly spaced 2^j + 1 keys within the tolerance: at least as many.
  int32_t even = 3;
  for (; even <= 65; even = 2 * even - 1) {
    opt.keys = even;
    if (write_glb(file("b.glb"), path.mesh.F, path, false, opt, Exec{}).key_error_relative <= 0.003) break;
  }
  EXPECT_LE(r.keys, even);
}

// A path that bends only near its start (a vertex swept along a quarter circle over t in [0, 0.1], then
// still): the keys gather there, fewer than evenly spaced ones need.
TEST_F(GltfWrite, AutoKeysGatherWhereThePathBends) {
  const std::vector<Vec3> P0 = at(0);
  const PositionsAt bend = [&](double t, std::vector<Vec3>& out) {
    out = P0;
    const double a = 0.5 * M_PI * std::min(t / 0.1, 1.0);
    out[0] += Vec3(std::cos(a) - 1.0, std::sin(a), 0.0);
  };
  GlbOptions opt;
  opt.key_error = 0.002;
  const GlbReport r = write_glb(file("a.glb"), path.mesh.F, bend, false, opt, Exec{});
  EXPECT_LE(r.key_error_relative, opt.key_error);
  opt.keys = 2 * (r.keys - 1) + 1;  // twice as many intervals, evenly spaced: still over the tolerance
  EXPECT_GT(write_glb(file("b.glb"), path.mesh.F, bend, false, opt, Exec{}).key_error_relative, 0.002);
}

TEST_F(GltfWrite, LinearPathIsOneTargetAndExact) {
  const std::vector<Vec3> P0 = at(0), P1 = at(1);
  const PositionsAt lin = [&](double t, std::vector<Vec3>& out) {
    out.resize(P0.size());
    for (size_t i = 0; i < P0.size(); ++i) out[i] = P0[i] + t * (P1[i] - P0[i]);
  };
  const GlbReport r = write_glb(file("a.glb"), path.mesh.F, lin, true, GlbOptions{}, Exec{});
  EXPECT_EQ(r.targets, 1);
  EXPECT_EQ(r.key_error_relative, 0.0);
  const tinygltf::Model m = load(file("a.glb"));
  EXPECT_LT(max_distance(positions(m, {1.0}), P1), 4e-7 * 6);
}

TEST_F(GltfWrite, QuantizedFileIsSmallerAndWithinItsStep) {
  GlbOptions opt;
  opt.keys = 5;
  const GlbReport plain = write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{});
  opt.compression = GlbCompression::Quantize;
  const GlbReport q = write_glb(file("q.glb"), path.mesh.F, path, false, opt, Exec{});
  EXPECT_LT(q.bytes, plain.bytes * 7 / 10);  // positions 8 bytes instead of 12, base normals 4 instead of 12
  const tinygltf::Model m = load(file("q.glb"));
  ASSERT_EQ(m.extensionsRequired, std::vector<std::string>{"KHR_mesh_quantization"});
  const double step = m.nodes[0].scale[0] / 32767.0;
  // Base and delta each round by half a step per coordinate.
  EXPECT_LT(max_distance(positions(m, {0, 0, 0, 0}), at(0.0)), std::sqrt(3.0) * step);
  EXPECT_LT(max_distance(positions(m, {0, 0, 0, 1}), at(1.0)), 2 * std::sqrt(3.0) * step);
}

TEST_F(GltfWrite, SerialAndParallelFilesAreIdentical) {
  GlbOptions opt;
  opt.keys = 6;
  write_glb(file("s.glb"), path.mesh.F, path, false, opt, Exec{.serial = true});
  write_glb(file("p.glb"), path.mesh.F, path, false, opt, Exec{});
  std::ifstream a(file("s.glb"), std::ios::binary), b(file("p.glb"), std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
}

TEST_F(GltfWrite, FewerThanTwoKeysOrNoDurationIsRefusedAndWritesNothing) {
  GlbOptions opt;
  opt.keys = 1;
  EXPECT_THROW(write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{}), OptionError);
  opt.keys = 3;
  opt.duration = 0;
  EXPECT_THROW(write_glb(file("a.glb"), path.mesh.F, path, false, opt, Exec{}), OptionError);
  EXPECT_FALSE(fs::exists(file("a.glb")));
}

}  // namespace
