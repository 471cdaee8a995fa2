// Paper 3.4: the feature-pair file. Indices in file order and [x, y, z] snapped to the nearest vertex;
// every refusal names the file, the pair and the problem. Extended tier: the shared pairs/ files against
// the real meshes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/warp/features.hpp"
#include "test_warp_shapes.hpp"

using namespace mm;

namespace {

const std::string kData = std::string(MM_TEST_DATA) + "/warp/";

struct Sides {
  std::vector<Vec3> P, Q;  // source: icosphere level 1 (42); target: level 2 stretched (162)
  FeatureSide src{"source", &P, nullptr}, tgt{"target", &Q, nullptr};
  Sides() {
    P = warp_test::icosphere(1).V;
    Q = warp_test::icosphere(2).V;
    for (Vec3& q : Q) q[0] *= 1.5;
  }
};

int32_t brute_nearest(const std::vector<Vec3>& P, const Vec3& q) {
  int32_t best = 0;
  for (int32_t i = 1; i < static_cast<int32_t>(P.size()); ++i)
    if ((P[i] - q).squaredNorm() < (P[best] - q).squaredNorm()) best = i;
  return best;
}

// The message of the InputError that parsing `text` throws ("" if none).
std::string error_of(const std::string& text, const Sides& s) {
  std::vector<std::string> w;
  try {
    parse_features(text, "f.json", s.src, s.tgt, w);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

}  // namespace

TEST(Features, IndicesAndSnappedPositions) {
  const Sides s;
  std::vector<std::string> w;
  const std::vector<FeaturePair> p = read_features(kData + "pairs_ok.json", s.src, s.tgt, w);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].name, "top");
  EXPECT_EQ(p[0].source, 0);
  EXPECT_EQ(p[0].target, 3);
  EXPECT_EQ(p[1].name, "by_position");
  EXPECT_EQ(p[1].source, brute_nearest(s.P, Vec3(0, 0, -1.02)));
  EXPECT_EQ(p[1].target, 7);
  EXPECT_EQ(p[2].name, "pair 2");  // default name
  EXPECT_EQ(p[2].target, brute_nearest(s.Q, Vec3(1.2, 0.1, 0.0)));
  EXPECT_TRUE(w.empty());
  // Random points snap to the brute-force nearest vertex.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  for (int k = 0; k < 50; ++k) {
    const Vec3 q(u(rng), u(rng), u(rng));
    nlohmann::json j = {{"pairs", {{{"source", 0}, {"target", {q[0], q[1], q[2]}}}}}};
    EXPECT_EQ(parse_features(j.dump(), "r.json", s.src, s.tgt, w)[0].target, brute_nearest(s.Q, q));
  }
}

TEST(Features, FileIndicesGoThroughTheMap) {
  Sides s;
  std::vector<int32_t> from_file(43);  // the file had 43 vertices; vertex 10 was dropped
  for (int32_t i = 0; i < 43; ++i) from_file[i] = i < 10 ? i : (i == 10 ? -1 : i - 1);
  s.src.from_file = &from_file;
  std::vector<std::string> w;
  EXPECT_EQ(parse_features(R"({"pairs": [{"source": 11, "target": 0}]})", "m.json", s.src, s.tgt, w)[0].source, 10);
  EXPECT_HAS(error_of(R"({"pairs": [{"name": "eye", "source": 10, "target": 0}]})", s),
             "f.json: pair 0 (\"eye\"): source vertex 10 is not used by any face (dropped");
  EXPECT_HAS(error_of(R"({"pairs": [{"name": "eye", "source": 43, "target": 0}]})", s),
             "source index 43 out of range [0, 42]");
}

TEST(Features, FileErrors) {
  const Sides s;
  std::vector<std::string> w;
  auto file_error = [&](const std::string& name) -> std::string {
    try {
      read_features(kData + name, s.src, s.tgt, w);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string m = file_error("malformed.json");
  EXPECT_HAS(m, "malformed.json: malformed JSON at byte ");
  EXPECT_HAS(m, "parse error");
  {  // the byte position points into the offending token: the second "source", after a missing comma
    std::ifstream in(kData + "malformed.json");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t token = text.find("\"source\": 1");
    const size_t at = m.find("at byte ") + 8;
    ASSERT_NE(token, std::string::npos);
    const size_t byte = std::stoul(m.substr(at));
    EXPECT_GE(byte, token);
    EXPECT_LE(byte, token + 8);
  }
  EXPECT_HAS(file_error("missing_pairs.json"), "missing_pairs.json: missing \"pairs\"");
  m = file_error("out_of_range.json");
  EXPECT_HAS(m, "out_of_range.json: pair 1 (\"ear\"): target index 100000 out of range [0, 161]");
  m = file_error("duplicate.json");
  EXPECT_HAS(m, "duplicate.json: pair 1 (\"b\"): source vertex 4 (internal) is already used by pair 0 (\"a\")");
  m = file_error("bad_type.json");
  EXPECT_HAS(m, "bad_type.json: pair 0 (\"a\"): source must be a vertex index");
  EXPECT_HAS(m, "got \"4\"");
  try {
    read_features(kData + "no_such_file.json", s.src, s.tgt, w);
    FAIL() << "expected ReadError";
  } catch (const InputError&) {
    FAIL() << "an unreadable file is a ReadError";
  } catch (const ReadError& e) {
    EXPECT_HAS(std::string(e.what()), "no_such_file.json: cannot open");
  }
}

TEST(Features, TypeAndValueErrors) {
  const Sides s;
  EXPECT_HAS(error_of("[1, 2]", s), "f.json: top level must be an object");
  EXPECT_HAS(error_of(R"({"pairs": {"a": 1}})", s), "\"pairs\" must be an array, got object");
  EXPECT_HAS(error_of(R"({"pairs": [3]})", s), "f.json: pair 0: must be an object, got 3");
  EXPECT_HAS(error_of(R"({"pairs": [{"name": 5, "source": 0, "target": 0}]})", s), "\"name\" must be a string");
  EXPECT_HAS(error_of(R"({"pairs": [{"name": "n", "source": 0}]})", s), "pair 0 (\"n\"): missing \"target\"");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": -1, "target": 0}]})", s), "source index -1 out of range [0, 41]");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 1.5, "target": 0}]})", s), "source must be a vertex index");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": [1, 2], "target": 0}]})", s), "or [x, y, z] (3 numbers)");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 0, "target": [1, "a", 2]}]})", s), "target must be");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 0, "target": [1e400, 0, 0]}]})", s), "f.json: invalid JSON");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 18446744073709551615, "target": 0}]})", s),
             "source index 18446744073709551615 out of range [0, 41]");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 99999999999999999999, "target": 0}]})", s), "got 1e+20");
  // Two positions that snap to one vertex are a duplicate too.
  EXPECT_HAS(error_of(R"({"pairs": [{"name": "p", "source": [0, 0, 1], "target": 0},
                                    {"name": "q", "source": [0, 0.01, 1], "target": 1}]})", s),
             "pair 1 (\"q\"): source vertex");
  EXPECT_HAS(error_of(R"({"pairs": [{"source": 0, "target": 7}, {"source": 1, "target": 7}]})", s),
             "target vertex 7 (internal) is already used by pair 0");
}

TEST(Features, CloseFeaturesWarn) {
  Sides s;
  s.P[1] = s.P[0] + Vec3(1e-3, 0, 0);  // 0.05% of the diagonal
  std::vector<std::string> w;
  parse_features(R"({"pairs": [{"name": "a", "source": 0, "target": 0}, {"name": "b", "source": 1, "target": 1},
                               {"name": "c", "source": 2, "target": 2}]})", "c.json", s.src, s.tgt, w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_HAS(w[0], "source features of pair 0 (\"a\") and pair 1 (\"b\")");
}

TEST(Features, SharedPairsAgainstRealMeshes) {
  const std::filesystem::path dir = std::filesystem::path(MM_SHARED_MODELS) / "pairs";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no shared models at " << MM_SHARED_MODELS;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(entry.path()));
    const TriMesh a = read_mesh((dir.parent_path() / j["source"].get<std::string>()).string());
    const TriMesh b = read_mesh((dir.parent_path() / j["target"].get<std::string>()).string());
    FeatureSide src{"source", &a.V, nullptr}, tgt{"target", &b.V, nullptr};
    std::vector<std::string> w;
    const std::vector<FeaturePair> p = read_features(entry.path().string(), src, tgt, w);
    ASSERT_EQ(p.size(), j["pairs"].size()) << entry.path();
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p[i].name, j["pairs"][i]["name"].get<std::string>());
      EXPECT_EQ(p[i].source, j["pairs"][i]["source"].get<int32_t>());
      EXPECT_EQ(p[i].target, j["pairs"][i]["target"].get<int32_t>());
    }
    EXPECT_TRUE(w.empty()) << w.front();  // the landmarks are far apart
    ++files;
  }
  EXPECT_GE(files, 3);
}
