#include "engine/gltf/write_glb.hpp"

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"

namespace mm {
namespace {

constexpr int32_t kMaxAutoKeys = 65;

using Float3 = std::array<float, 3>;

// Area-weighted vertex normals of (V, F); a vertex whose faces have no area gets +z.
void vertex_normals(const std::vector<Vec3>& V, const std::vector<Tri>& F, std::vector<Vec3>& N) {
  N.assign(V.size(), Vec3::Zero());
  for (const Tri& f : F) {
    const Vec3 n = (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]);
    for (int32_t v : f) N[v] += n;
  }
  for (Vec3& n : N) {
    const double len = n.norm();
    n = len > 0 ? Vec3(n / len) : Vec3::UnitZ();
  }
}

// The binary chunk and the accessors over it, each in its own 4-byte aligned buffer view.
class Builder {
 public:
  tinygltf::Model model;

  Builder() { model.buffers.emplace_back(); }

  int view(const void* data, size_t bytes, int target, size_t stride) {
    std::vector<unsigned char>& buf = model.buffers[0].data;
    buf.resize((buf.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.byteStride = stride;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size()) - 1;
  }

  int accessor(int view, int component, bool normalized, size_t count, int type, std::vector<double> lo,
               std::vector<double> hi) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component;
    a.normalized = normalized;
    a.count = count;
    a.type = type;
    a.minValues = std::move(lo);
    a.maxValues = std::move(hi);
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
  }

  // VEC3 vertex attribute of float triples.
  int floats(const std::vector<Float3>& x, bool bounds) {
    std::vector<double> lo, hi;
    if (bounds) bounds3(x, lo, hi);
    const int v = view(x.data(), x.size() * sizeof(Float3), TINYGLTF_TARGET_ARRAY_BUFFER, 0);
    return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, false, x.size(), TINYGLTF_TYPE_VEC3, lo, hi);
  }

  // VEC3 vertex attribute of normalized signed integers (T = int16_t or int8_t), each element padded to
  // 4-byte alignment (KHR_mesh_quantization).
  template <class T>
  int snorm(const std::vector<Float3>& x, bool bounds) {
    constexpr size_t stride = sizeof(T) == 2 ? 8 : 4;
    constexpr int bits = 8 * sizeof(T);
    std::vector<T> q(x.size() * stride / sizeof(T), 0);
    std::vector<std::array<T, 3>> qv(x.size());
    for (size_t i = 0; i < x.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        qv[i][k] = T(meshopt_quantizeSnorm(x[i][k], bits));
        q[i * stride / sizeof(T) + k] = qv[i][k];
      }
    std::vector<double> lo, hi;
    if (bounds) bounds3(qv, lo, hi);
    const int v = view(q.data(), q.size() * sizeof(T), TINYGLTF_TARGET_ARRAY_BUFFER, stride);
    const int component = sizeof(T) == 2 ? TINYGLTF_COMPONENT_TYPE_SHORT : TINYGLTF_COMPONENT_TYPE_BYTE;
    return accessor(v, component, true, x.size(), TINYGLTF_TYPE_VEC3, lo, hi);
  }

  int scalars(const std::vector<float>& x, bool bounds) {
    std::vector<double> lo, hi;
    if (bounds) {
      lo = {*std::min_element(x.begin(), x.end())};
      hi = {*std::max_element(x.begin(), x.end())};
    }
    const int v = view(x.data(), x.size() * sizeof(float), 0, 0);
    return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, false, x.size(), TINYGLTF_TYPE_SCALAR, lo, hi);
  }

  int indices(const std::vector<Tri>& F, size_t vertices) {
    std::vector<double> lo{0}, hi{double(vertices) - 1};
    if (vertices <= 65535) {
      std::vector<uint16_t> idx;
      idx.reserve(3 * F.size());
      for (const Tri& f : F)
        for (int32_t v : f) idx.push_back(uint16_t(v));
      const int v = view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
      return accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, false, idx.size(), TINYGLTF_TYPE_SCALAR, {}, {});
    }
    const int v = view(F.data(), F.size() * sizeof(Tri), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    return accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false, 3 * F.size(), TINYGLTF_TYPE_SCALAR, {}, {});
  }

 private:
  template <class T>
  static void bounds3(const std::vector<std::array<T, 3>>& x, std::vector<double>& lo, std::vector<double>& hi) {
    lo.assign(3, x.empty() ? 0.0 : double(x[0][0]));
    hi = lo;
    for (int k = 0; k < 3; ++k) {
      lo[k] = hi[k] = x.empty() ? 0.0 : double(x[0][k]);
      for (const auto& p : x) {
        lo[k] = std::min(lo[k], double(p[k]));
        hi[k] = std::max(hi[k], double(p[k]));
      }
    }
  }
};

// (x - c) / s rounded to float, per vertex.
std::vector<Float3> to_floats(const std::vector<Vec3>& x, const Vec3& c, double s) {
  std::vector<Float3> out(x.size());
  for (size_t i = 0; i < x.size(); ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = float((x[i][k] - c[k]) / s);
  return out;
}

std::vector<Float3> differences(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double s) {
  std::vector<Float3> out(a.size());
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) out[i][k] = float((a[i][k] - b[i][k]) / s);
  return out;
}

double max_abs(const std::vector<Float3>& x) {
  double m = 0;
  for (const Float3& p : x)
    for (float v : p) m = std::max(m, double(std::fabs(v)));
  return m;
}

tinygltf::Value string_array(const std::vector<std::string>& names) {
  tinygltf::Value::Array a;
  for (const std::string& n : names) a.emplace_back(n);
  return tinygltf::Value(a);
}

}  // namespace

nlohmann::json GlbReport::to_json() const {
  return {{"keys", keys},
          {"targets", targets},
          {"bytes", bytes},
          {"key_error_relative", key_error_relative},
          {"seconds", seconds}};
}

GlbCompression parse_glb_compression(const std::string& s) {
  if (s == "none") return GlbCompression::None;
  if (s == "quantize") return GlbCompression::Quantize;
  throw OptionError("unknown glb compression '" + s + "' (none or quantize)");
}

const char* to_string(GlbCompression c) { return c == GlbCompression::None ? "none" : "quantize"; }

// Positions at the times T, side by side on the parallel path.
std::vector<std::vector<Vec3>> evaluate(const PositionsAt& at, const std::vector<double>& T, const Exec& exec) {
  std::vector<std::vector<Vec3>> P(T.size());
  mm::for_range(exec, size_t(0), T.size(), 1, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) at(T[i], P[i]);
  });
  return P;
}

Eigen::AlignedBox3d bounds(const std::vector<Vec3>& V) {
  Eigen::AlignedBox3d b;
  for (const Vec3& p : V) b.extend(p);
  return b;
}

// Largest distance between the chord of keys a and b and the exact positions m halfway between.
double chord_error(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const std::vector<Vec3>& m, double diag) {
  double e = 0;
  for (size_t i = 0; i < m.size(); ++i) e = std::max(e, (0.5 * (a[i] + b[i]) - m[i]).norm());
  return e / std::max(diag, 1e-300);
}

GlbReport write_glb(const std::string& path, const std::vector<Tri>& F, const PositionsAt& at, bool linear,
                    const GlbOptions& opt, const Exec& exec) {
  if (opt.keys != 0 && opt.keys < 2) throw OptionError("--glb-keys must be 0 (auto) or at least 2");
  if (!(opt.duration > 0) || !std::isfinite(opt.duration)) throw OptionError("--duration must be positive");
  if (!(opt.key_error > 0)) throw OptionError("--glb-key-error must be positive");
  Timer timer;
  GlbReport rep;

  // The key frames. A linear path: its two ends. Fixed K: K keys evenly spaced, checked halfway between.
  // Auto: from the two ends, every interval whose chord is farther than opt.key_error from the exact
  // path halfway is split there (its midpoint becomes a key), the worst first while under kMaxAutoKeys,
  // until none is: keys are denser where the path bends, and the file holds no more targets than that
  // needs.
  std::vector<double> T = {0.0, 1.0};
  if (!linear && opt.keys > 2) {
    T.resize(opt.keys);
    for (int32_t k = 0; k < opt.keys; ++k) T[k] = double(k) / double(opt.keys - 1);
  }
  std::vector<std::vector<Vec3>> P = evaluate(at, T, exec);
  const double diag = std::max(bounds(P.front()).diagonal().norm(), bounds(P.back()).diagonal().norm());
  // Per interval: its chord error (-1: not measured yet) and the exact positions at its midpoint.
  std::vector<double> err(T.size() - 1, -1.0);
  std::vector<std::vector<Vec3>> M(T.size() - 1);
  while (!linear) {
    std::vector<size_t> todo;
    std::vector<double> mid;
    for (size_t k = 0; k < err.size(); ++k)
      if (err[k] < 0) todo.push_back(k), mid.push_back(0.5 * (T[k] + T[k + 1]));
    std::vector<std::vector<Vec3>> Mt = evaluate(at, mid, exec);
    for (size_t j = 0; j < todo.size(); ++j) {
      const size_t k = todo[j];
      M[k] = std::move(Mt[j]);
      err[k] = chord_error(P[k], P[k + 1], M[k], diag);
    }
    rep.key_error_relative = *std::max_element(err.begin(), err.end());
    if (opt.keys != 0 || rep.key_error_relative <= opt.key_error || int32_t(T.size()) >= kMaxAutoKeys) break;
    std::vector<size_t> over;  // worst first (ties: earlier first)
    for (size_t k = 0; k < err.size(); ++k)
      if (err[k] > opt.key_error) over.push_back(k);
    std::stable_sort(over.begin(), over.end(), [&](size_t a, size_t b) { return err[a] > err[b]; });
    over.resize(std::min(over.size(), size_t(kMaxAutoKeys) - T.size()));
    std::vector<uint8_t> split(err.size(), 0);
    for (size_t k : over) split[k] = 1;
    std::vector<double> T2, err2;
    std::vector<std::vector<Vec3>> P2, M2;
    for (size_t k = 0; k < T.size(); ++k) {
      T2.push_back(T[k]);
      P2.push_back(std::move(P[k]));
      if (k + 1 == T.size()) break;
      if (split[k]) {
        T2.push_back(0.5 * (T[k] + T[k + 1]));
        P2.push_back(std::move(M[k]));
        err2.insert(err2.end(), {-1.0, -1.0});
        M2.resize(M2.size() + 2);
      } else {
        err2.push_back(err[k]);
        M2.push_back(std::move(M[k]));
      }
    }
    T = std::move(T2), P = std::move(P2), err = std::move(err2), M = std::move(M2);
  }
  const int32_t K = int32_t(T.size());
  rep.keys = K;
  rep.targets = K - 1;
  std::vector<std::vector<Vec3>> N(K);
  mm::for_range(exec, int32_t(0), K, 1, [&](int32_t lo, int32_t hi) {
    for (int32_t k = lo; k < hi; ++k) vertex_normals(P[k], F, N[k]);
  });
  const size_t n = P[0].size();

  // The quantization frame: positions and position deltas all within [-1, 1] after (x - c) / s.
  const bool quantize = opt.compression == GlbCompression::Quantize;
  Vec3 c = Vec3::Zero();
  double s = 1.0;
  if (quantize) {
    Eigen::AlignedBox3d all;
    for (const auto& V : P) all.extend(bounds(V));
    c = all.center();
    s = 0.5 * all.sizes().maxCoeff();
    for (int32_t k = 1; k < K; ++k)
      for (size_t i = 0; i < n; ++i) s = std::max(s, (P[k][i] - P[0][i]).cwiseAbs().maxCoeff());
    if (!(s > 0)) s = 1.0;
  }

  Builder b;
  // The binary chunk, allocated once: indices, then per key positions and normals (float at most), padded.
  b.model.buffers[0].data.reserve(12 * F.size() + size_t(K) * (24 * n + 8) + 8 * size_t(K) * K + 64);
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = 0;
  prim.indices = b.indices(F, n);
  auto positions = [&](const std::vector<Float3>& x) { return quantize ? b.snorm<int16_t>(x, true) : b.floats(x, true); };
  // Normals and their deltas: 8-bit when quantizing and every component fits [-1, 1], else float.
  auto normals = [&](const std::vector<Float3>& x, bool bounds) {
    return quantize && max_abs(x) <= 1.0 ? b.snorm<int8_t>(x, bounds) : b.floats(x, bounds);
  };
  prim.attributes["POSITION"] = positions(to_floats(P[0], c, s));
  prim.attributes["NORMAL"] = normals(to_floats(N[0], Vec3::Zero(), 1.0), false);
  std::vector<std::string> names;
  for (int32_t k = 1; k < K; ++k) {
    std::map<std::string, int> target;
    target["POSITION"] = positions(differences(P[k], P[0], s));
    target["NORMAL"] = normals(differences(N[k], N[0], 1.0), false);
    prim.targets.push_back(target);
    char name[48];
    std::snprintf(name, sizeof name, "t=%.4g", T[k]);
    names.push_back(name);
  }

  tinygltf::Mesh mesh;
  mesh.name = "morph";
  mesh.primitives.push_back(prim);
  mesh.weights.assign(K - 1, 0.0);
  tinygltf::Value::Object extras;
  extras["targetNames"] = string_array(names);
  mesh.extras = tinygltf::Value(extras);
  b.model.meshes.push_back(mesh);

  tinygltf::Material mat;
  mat.name = "morph";
  mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.8, 0.8, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.6;
  b.model.materials.push_back(mat);

  tinygltf::Node node;
  node.name = "morph";
  node.mesh = 0;
  if (quantize) {
    node.translation = {c.x(), c.y(), c.z()};
    node.scale = {s, s, s};
  }
  b.model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  b.model.scenes.push_back(scene);
  b.model.defaultScene = 0;

  // Key k at k / (K - 1) of the duration: target k at weight 1, every other at 0.
  std::vector<float> times(K), weights(size_t(K) * (K - 1), 0.0f);
  for (int32_t k = 0; k < K; ++k) {
    times[k] = float(T[k] * opt.duration);
    if (k > 0) weights[size_t(k) * (K - 1) + (k - 1)] = 1.0f;
  }
  tinygltf::AnimationSampler sampler;
  sampler.input = b.scalars(times, true);
  sampler.output = b.scalars(weights, false);
  sampler.interpolation = "LINEAR";
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  tinygltf::Animation anim;
  anim.name = "morph";
  anim.samplers.push_back(sampler);
  anim.channels.push_back(channel);
  b.model.animations.push_back(anim);

  b.model.asset.version = "2.0";
  b.model.asset.generator = "metamorph";
  if (quantize) {
    b.model.extensionsUsed.push_back("KHR_mesh_quantization");
    b.model.extensionsRequired.push_back("KHR_mesh_quantization");
  }

  // Straight into the file (no copy of the tens of MB in between), renamed when complete.
  const std::filesystem::path tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&b.model, f, false, true) || !f.flush()) {
      f.close();
      std::filesystem::remove(tmp);
      throw Error(path + ": glTF write failed");
    }
  }
  std::filesystem::rename(tmp, path);
  rep.bytes = int64_t(std::filesystem::file_size(path));
  rep.seconds = timer.seconds();
  return rep;
}

}  // namespace mm
