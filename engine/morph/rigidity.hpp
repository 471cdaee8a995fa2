// How far an in-between shape is from a piecewise rigid motion of the t = 0 shape (Alexa, Cohen-Or & Levin
// 2000, "As-rigid-as-possible shape interpolation", sec. 3: the energy that interpolation minimizes). Per
// face, J is the 3x3 map from the t = 0 triangle to the frame's triangle, with the normals scaled to
// n / sqrt|n| (as engine/morph/rigid_path.hpp builds it), and R the rotation nearest to J; the error is
// ||J - R|| (Frobenius). From J's singular values s1 >= s2 >= s3: sqrt((s1 - 1)^2 + (s2 - 1)^2 + (s3 - 1)^2),
// with s3 taken negative where the face is turned inside out (det J < 0, the nearest rotation then keeps a
// reflection out). 0 for a rigid motion, 2 for a mirror image.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct RigidityError {
  double mean = 0.0;   // weighted by the faces' t = 0 areas
  double max = 0.0;
  int64_t faces = 0;   // faces measured: those of non-zero area at t = 0 and in the frame
};

// P0: positions at t = 0; P: the frame's positions (same faces F). Exact same result on both paths.
RigidityError rigidity_error(const std::vector<Vec3>& P0, const std::vector<Vec3>& P, const std::vector<Tri>& F,
                             const Exec& exec);

}  // namespace mm
