// Paper 3.5, eq. (6): a point of the sphere is carried onto a mesh's 3D surface through the mesh's
// spherical embedding: locate it in the spherical mesh (kernels/locate.hpp) and interpolate the face's 3D
// corners with the barycentrics, p = alpha p_i + beta p_j + gamma p_k. Used for the source positions of the
// metamesh and for the --topology output modes (each vertex of one input mapped onto the other's surface).
// Invariant: out[i] lies on the 3D face whose spherical triangle contains S_query[i]; deterministic and
// bitwise equal for any Exec.
#pragma once
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "kernels/locate.hpp"

namespace mm {

// S_mesh: the spherical embedding of mesh3d (one unit vector per vertex). Throws mm::Error when the sizes
// differ or (S_mesh, mesh3d.F) is not a valid spherical mesh.
std::vector<Vec3> map_to_surface(const std::vector<Vec3>& S_query, const std::vector<Vec3>& S_mesh,
                                 const TriMesh& mesh3d, const Exec& exec);

// The same with a locator already built over (S_mesh, mesh3d.F); when `faces` is given, faces[i] receives
// the face of mesh3d that out[i] lies on.
std::vector<Vec3> map_to_surface(const std::vector<Vec3>& S_query, const SphereLocator& locator,
                                 const TriMesh& mesh3d, const Exec& exec, std::vector<int32_t>* faces = nullptr);

}  // namespace mm
