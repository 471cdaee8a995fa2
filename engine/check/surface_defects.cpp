// Surface defects (surface_defects.hpp): the checks at the boundary, then the kernels.
#include "engine/check/surface_defects.hpp"

#include <string>

#include "engine/core/error.hpp"
#include "kernels/defects.hpp"

namespace mm {
namespace {

void check_faces(const std::vector<Vec3>& V, const std::vector<Tri>& F, bool finite) {
  const auto n = static_cast<int64_t>(V.size());
  for (size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = F[f][k];
      if (v < 0 || v >= n)
        throw Error("surface defects: face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                    ", out of range [0, " + std::to_string(n) + ")");
      if (finite && !V[v].allFinite())
        throw Error("surface defects: vertex " + std::to_string(v) + " of face " + std::to_string(f) +
                    " is not finite");
    }
}

}  // namespace

int64_t count_folded_edges(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                           double dot_threshold) {
  check_faces(V, F, false);
  return folded_edges(V, F, dot_threshold, exec);
}

int64_t count_self_intersections(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec,
                                 std::vector<std::pair<int32_t, int32_t>>* pairs) {
  check_faces(V, F, true);
  return self_intersections(V, F, exec, pairs);
}

SurfaceDefects surface_defects(const std::vector<Vec3>& V, const std::vector<Tri>& F, const Exec& exec) {
  return {count_folded_edges(V, F, exec), count_self_intersections(V, F, exec)};
}

}  // namespace mm
