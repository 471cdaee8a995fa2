// Paper 3.5 pipeline; see metamesh.hpp.
#include "engine/metamesh/metamesh.hpp"

#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/timer.hpp"
#include "engine/metamesh/map_to_surface.hpp"
#include "engine/metamesh/refine.hpp"
#include "kernels/locate.hpp"

namespace mm {

std::string MetameshReport::to_json() const {
  std::ostringstream s;
  s.precision(6);
  s << "{\"vertices\": " << vertices << ", \"faces\": " << faces << ", \"source_vertices\": " << source_vertices
    << ", \"target_vertices\": " << target_vertices << ", \"red_splits\": " << red_splits
    << ", \"green_splits\": " << green_splits << ", \"refused_splits\": " << refused_splits
    << ", \"walked_points\": " << walked_points << ", \"depth\": " << depth << ", \"faces_over\": " << faces_over
    << ", \"seconds_locate\": " << seconds_locate << ", \"seconds_refine\": " << seconds_refine
    << ", \"seconds_map\": " << seconds_map << ", \"seconds_total\": " << seconds_total << "}";
  return s.str();
}

Metamesh build_metamesh(const TriMesh& source3d, const std::vector<Vec3>& S_src, const TriMesh& target3d,
                        const std::vector<Vec3>& S_tgt, const MetameshOptions& opt) {
  if (S_src.size() != source3d.V.size())
    throw Error("build_metamesh: " + std::to_string(S_src.size()) + " sphere positions for a source of " +
                std::to_string(source3d.V.size()) + " vertices");
  if (S_tgt.size() != target3d.V.size())
    throw Error("build_metamesh: " + std::to_string(S_tgt.size()) + " sphere positions for a target of " +
                std::to_string(target3d.V.size()) + " vertices");
  const Timer total;
  Metamesh M;
  MetameshReport& r = M.report;
  r.source_vertices = source3d.num_vertices();
  r.target_vertices = target3d.num_vertices();

  Timer t;
  const SphereLocator source_locator(S_src, source3d.F);  // validates the source embedding up front
  std::vector<int32_t> loc(S_src.size());
  std::vector<int32_t> twin;
  {
    const SphereLocator target_locator(S_tgt, target3d.F);
    std::vector<Location> where;
    locate(target_locator, S_src, where, opt.exec);
    for (size_t i = 0; i < where.size(); ++i) loc[i] = where[i].face;
    twin = target_locator.twins();
  }
  r.seconds_locate = t.seconds();

  t.reset();
  M.S = S_tgt;
  M.F = target3d.F;
  M.target_pos = target3d.V;
  const RefineStats st = refine_to_separate(M.S, M.target_pos, M.F, twin, S_src, loc, opt.max_depth, opt.exec);
  r.red_splits = st.red_splits;
  r.green_splits = st.green_splits;
  r.refused_splits = st.refused_splits;
  r.walked_points = st.walked_points;
  r.depth = st.levels;
  r.faces_over = st.faces_over;
  r.seconds_refine = t.seconds();

  t.reset();
  M.source_pos = map_to_surface(M.S, source_locator, source3d, opt.exec);
  r.seconds_map = t.seconds();

  r.vertices = static_cast<int64_t>(M.S.size());
  r.faces = static_cast<int64_t>(M.F.size());
  r.seconds_total = total.seconds();
  return M;
}

}  // namespace mm
