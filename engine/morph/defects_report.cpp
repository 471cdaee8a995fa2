// Surface defects of a morph (defects_report.hpp).
#include "engine/morph/defects_report.hpp"

#include "engine/check/surface_defects.hpp"

namespace mm {
namespace {

nlohmann::json counts(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  const SurfaceDefects d = surface_defects(V, F, exec);
  return {{"folded_edges", d.folded_edges}, {"self_intersecting_pairs", d.self_intersecting_pairs}};
}

}  // namespace

nlohmann::json morph_defects_json(const TriMesh& source, const TriMesh& target, const std::vector<Tri>& faces,
                                  const FramePositions& at, const Exec& exec) {
  nlohmann::json morph = nlohmann::json::array();
  std::vector<Vec3> V;
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    at(t, V);
    nlohmann::json c = counts(V, faces, exec);
    c["t"] = t;
    morph.push_back(c);
  }
  return {{"dot_threshold", kFoldDotThreshold},
          {"source", counts(source.V, source.F, exec)},
          {"target", counts(target.V, target.F, exec)},
          {"morph", morph}};
}

}  // namespace mm
