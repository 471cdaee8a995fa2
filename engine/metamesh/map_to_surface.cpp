// Paper 3.5, eq. (6); see map_to_surface.hpp.
#include "engine/metamesh/map_to_surface.hpp"

#include <string>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"

namespace mm {

std::vector<Vec3> map_to_surface(const std::vector<Vec3>& S_query, const SphereLocator& locator,
                                 const TriMesh& mesh3d, const Exec& exec, std::vector<int32_t>* faces) {
  if (locator.sphere().size() != mesh3d.V.size() || locator.faces() != mesh3d.F)
    throw Error("map_to_surface: the locator was not built over this mesh's faces");
  std::vector<Location> where;
  locate(locator, S_query, where, exec);
  std::vector<Vec3> out(S_query.size());
  auto body = [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const Tri& t = mesh3d.F[where[i].face];
      const double* b = where[i].b;
      out[i] = b[0] * mesh3d.V[t[0]] + b[1] * mesh3d.V[t[1]] + b[2] * mesh3d.V[t[2]];
    }
  };
  mm::for_range(exec, size_t{0}, out.size(), 4096, body);
  if (faces) {
    faces->resize(where.size());
    for (size_t i = 0; i < where.size(); ++i) (*faces)[i] = where[i].face;
  }
  return out;
}

std::vector<Vec3> map_to_surface(const std::vector<Vec3>& S_query, const std::vector<Vec3>& S_mesh,
                                 const TriMesh& mesh3d, const Exec& exec) {
  if (S_mesh.size() != mesh3d.V.size())
    throw Error("map_to_surface: " + std::to_string(S_mesh.size()) + " sphere positions for a mesh of " +
                std::to_string(mesh3d.V.size()) + " vertices");
  const SphereLocator locator(S_mesh, mesh3d.F);
  return map_to_surface(S_query, locator, mesh3d, exec);
}

}  // namespace mm
