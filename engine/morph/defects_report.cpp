// Surface defects of a morph (defects_report.hpp).
#include "engine/morph/defects_report.hpp"

#include "engine/check/surface_defects.hpp"

namespace mm {
namespace {

// known >= 0: the self-intersecting pairs, counted before.
nlohmann::json counts(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec, int64_t known = -1) {
  const int64_t pairs = known >= 0 ? known : count_self_intersections(V, F, exec);
  return {{"folded_edges", count_folded_edges(V, F, exec)}, {"self_intersecting_pairs", pairs}};
}

}  // namespace

nlohmann::json morph_defects_json(const TriMesh& source, const TriMesh& target, const std::vector<Tri>& faces,
                                  const FramePositions& at, const Exec& exec, std::array<int64_t, 2> known) {
  nlohmann::json morph = nlohmann::json::array();
  std::vector<Vec3> V;
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    at(t, V);
    nlohmann::json c = counts(V, faces, exec);
    c["t"] = t;
    morph.push_back(c);
  }
  return {{"dot_threshold", kFoldDotThreshold},
          {"source", counts(source.V, source.F, exec, known[0])},
          {"target", counts(target.V, target.F, exec, known[1])},
          {"morph", morph}};
}

}  // namespace mm
