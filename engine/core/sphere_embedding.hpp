// Validity of a spherical embedding: every face (a, b, c) on the unit sphere must have det[a b c] > 0
// (exact predicate: counter-clockwise, not flipped, not degenerate) and the signed spherical areas must
// sum to 4 pi (degree 1). All faces positive and degree 1 make the map a bijection onto the sphere.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct SphereValidity {
  int64_t flipped = 0;     // faces with det < 0
  int64_t degenerate = 0;  // faces with det == 0 (exactly)
  int64_t off_sphere = 0;  // vertices with | |p| - 1 | > 1e-12
  double degree = 0.0;     // sum of signed spherical areas / (4 pi)
  int32_t first_bad_face = -1;

  bool ok() const {
    return flipped == 0 && degenerate == 0 && off_sphere == 0 && degree > 0.999999 && degree < 1.000001;
  }
  std::string summary() const;
};

// Signed area of the spherical triangle (a, b, c), unit vectors (Van Oosterom and Strackee 1983).
double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c);

// Checks S (positions on the unit sphere, one per vertex) with faces F. Deterministic for any Exec.
SphereValidity validate_sphere_embedding(const std::vector<Vec3>& S, const std::vector<Tri>& F,
                                         const Exec& exec);

// True when every face of F is strictly positive on S under the exact orient_sphere: the sign part of
// validate_sphere_embedding, without the areas and the degree, for the per-step checks of iterative
// stages that validate the whole embedding once at their end. Deterministic for any Exec.
bool all_faces_positive(const std::vector<Vec3>& S, const std::vector<Tri>& F, const Exec& exec);

}  // namespace mm
