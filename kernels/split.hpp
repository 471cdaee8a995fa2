// Paper 3.3.3: position of a re-inserted vertex in a vertex split on the sphere.
// Invariant: a returned position r makes every new face around r, (r, k, y_1), (r, y_m, y_m+1),
// (r, y_j, k), strictly positive under the exact orient_sphere. That alone keeps a valid embedding
// valid (proof in split.cpp).
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

enum class SplitPlacement { Grid, Kernel, Bisector, None };

// Reused buffers (no allocation per split once grown).
struct SplitScratch {
  std::vector<Vec3> P;             // k, y_1, ..., y_j
  std::vector<double> poly, tmp;   // kernel polygon while clipping
};

// Places r for the split of k with ring y[0..j) (CCW; positions S[k], S[y_m] on the unit sphere).
// First the paper's candidates: the points of 3 levels of 1-to-4 subdivision of the fan triangles
// (k, y_m, y_m+1) projected to the sphere, choosing the valid one maximizing the minimum angle of r's
// new faces (angles of the chord triangles). If none is valid: points of the kernel of the star polygon
// computed by half-plane clipping in the gnomonic projection at k; then points along directions inside
// the angle of the star polygon at k, at halving distances from k. Returns None when all fail.
SplitPlacement place_split_vertex(const std::vector<Vec3>& S, int32_t k, const int32_t* y, int32_t j,
                                  SplitScratch& scratch, Vec3& r);

// Best position x of vertex v inside its own star (closed CCW ring[0..d), valid embedding): S[v] or a
// point of the same candidate grid over v's fan triangles, maximizing the minimum angle of v's faces among
// positions keeping every face (x, a_m, a_m+1) strictly positive (exact). Returns that quality (squared
// sine of the smallest angle). Local repair of slivers that leave a split no representable position.
double best_star_position(const std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d,
                          SplitScratch& scratch, Vec3& x);

// Exact test of the invariant above for a position r.
bool split_position_valid(const Vec3& r, const std::vector<Vec3>& P);

}  // namespace mm
