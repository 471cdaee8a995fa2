// Paper 3.4: feature-pair file reader (see features.hpp). Invariant: returns only kept, distinct vertex
// indices per side; every refusal names the file, the pair and the problem.
#include "engine/warp/features.hpp"

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/check/vertex_kdtree.hpp"
#include "engine/core/error.hpp"

namespace mm {

namespace {

// One side of the file being resolved: the input's vertices and a lazily built KD-tree over them.
struct Resolver {
  const FeatureSide& side;
  const std::string& file;
  std::unique_ptr<VertexKdTree> tree;

  Resolver(const FeatureSide& s, const std::string& f) : side(s), file(f) {}

  [[noreturn]] void fail(size_t i, const std::string& name, const std::string& what) const {
    std::ostringstream s;
    s << file << ": pair " << i << " (\"" << name << "\"): " << side.name << " " << what;
    throw InputError(s.str());
  }

  int32_t resolve(const nlohmann::json& v, size_t i, const std::string& name) {
    const int64_t n_file = side.from_file ? static_cast<int64_t>(side.from_file->size())
                                          : static_cast<int64_t>(side.positions->size());
    if (v.is_number_integer()) {
      const bool neg = v.is_number_unsigned() ? false : v.get<int64_t>() < 0;
      const bool big = v.is_number_unsigned() ? v.get<uint64_t>() >= static_cast<uint64_t>(n_file)
                                              : v.get<int64_t>() >= n_file;
      if (neg || big)
        fail(i, name, "index " + v.dump() + " out of range [0, " + std::to_string(n_file - 1) + "]");
      const int64_t k = v.get<int64_t>();
      const int32_t internal = side.from_file ? (*side.from_file)[k] : static_cast<int32_t>(k);
      if (internal < 0)
        fail(i, name, "vertex " + std::to_string(k) + " is not used by any face (dropped from the mesh)");
      return internal;
    }
    if (v.is_array() && v.size() == 3 && v[0].is_number() && v[1].is_number() && v[2].is_number()) {
      const Vec3 q(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
      if (!q.allFinite()) fail(i, name, "coordinates " + v.dump() + " are not finite");
      if (side.positions->empty()) fail(i, name, "mesh has no vertices to snap " + v.dump() + " to");
      if (!tree) tree = std::make_unique<VertexKdTree>(*side.positions);
      return static_cast<int32_t>(tree->nearest(q));
    }
    fail(i, name, "must be a vertex index (non-negative integer) or [x, y, z] (3 numbers), got " + v.dump());
  }
};

}  // namespace

std::vector<FeaturePair> parse_features(std::string_view text, const std::string& file,
                                        const FeatureSide& src, const FeatureSide& tgt,
                                        std::vector<std::string>& warnings) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file + ": malformed JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw InputError(file + ": invalid JSON: " + e.what());
  }
  if (!doc.is_object()) throw InputError(file + ": top level must be an object with a \"pairs\" array");
  if (!doc.contains("pairs")) throw InputError(file + ": missing \"pairs\" (an array of feature pairs)");
  const nlohmann::json& arr = doc["pairs"];
  if (!arr.is_array()) throw InputError(file + ": \"pairs\" must be an array, got " + std::string(arr.type_name()));

  Resolver rs(src, file), rt(tgt, file);
  std::vector<FeaturePair> out;
  for (size_t i = 0; i < arr.size(); ++i) {
    const nlohmann::json& e = arr[i];
    const std::string pos = file + ": pair " + std::to_string(i);
    if (!e.is_object()) throw InputError(pos + ": must be an object, got " + e.dump());
    FeaturePair p;
    p.name = "pair " + std::to_string(i);
    if (e.contains("name")) {
      if (!e["name"].is_string()) throw InputError(pos + ": \"name\" must be a string, got " + e["name"].dump());
      p.name = e["name"].get<std::string>();
    }
    for (const char* key : {"source", "target"})
      if (!e.contains(key)) throw InputError(pos + " (\"" + p.name + "\"): missing \"" + key + "\"");
    p.source = rs.resolve(e["source"], i, p.name);
    p.target = rt.resolve(e["target"], i, p.name);
    for (size_t j = 0; j < out.size(); ++j) {
      if (out[j].source == p.source)
        rs.fail(i, p.name, "vertex " + std::to_string(p.source) + " (internal) is already used by pair " +
                               std::to_string(j) + " (\"" + out[j].name + "\")");
      if (out[j].target == p.target)
        rt.fail(i, p.name, "vertex " + std::to_string(p.target) + " (internal) is already used by pair " +
                               std::to_string(j) + " (\"" + out[j].name + "\")");
    }
    out.push_back(p);
  }

  for (const FeatureSide* side : {&src, &tgt}) {
    const double limit = 0.01 * bbox_diagonal(*side->positions);
    for (size_t i = 0; i < out.size(); ++i)
      for (size_t j = i + 1; j < out.size(); ++j) {
        const int32_t a = side == &src ? out[i].source : out[i].target;
        const int32_t b = side == &src ? out[j].source : out[j].target;
        const double d = ((*side->positions)[a] - (*side->positions)[b]).norm();
        if (d < limit) {
          std::ostringstream s;
          s << file << ": " << side->name << " features of pair " << i << " (\"" << out[i].name << "\") and pair "
            << j << " (\"" << out[j].name << "\") are " << d << " apart, under 1% of the bounding-box diagonal ("
            << limit << "): both can be honoured only by a strong compression between them";
          warnings.push_back(s.str());
        }
      }
  }
  return out;
}

std::vector<FeaturePair> read_features(const std::string& path, const FeatureSide& src,
                                       const FeatureSide& tgt, std::vector<std::string>& warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path + ": cannot open feature file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ReadError(path + ": read error");
  return parse_features(ss.str(), path, src, tgt, warnings);
}

}  // namespace mm
