// Polygonization of an implicit surface by marching tetrahedra on a regular grid (Doi & Koide 1991;
// Kuhn / Freudenthal 6-tetrahedra split of every cube, so neighbouring cubes share their face diagonals).
// Invariant: the output is the zero set of the piecewise-linear interpolant of the sampled function, so
// it is a closed, edge- and vertex-manifold surface oriented from the negative (inside) to the positive
// side, whatever the function; edge crossings are kept at least 2% of an edge away from grid points, so
// no face is degenerate. Topology (components, genus) is that of the sampled function: callers check it.
#pragma once
#include <functional>

#include "engine/core/mesh.hpp"

namespace mm {

struct Implicit {
  std::function<double(const Vec3&)> value;  // < 0 inside, > 0 outside
  Vec3 lo, hi;                               // a box containing every point where value <= 0
  double lipschitz = 1.0;                    // |value(p) - value(q)| <= lipschitz * |p - q|
};

// Samples `fn` on a grid with `res` cells along the longest side of [lo, hi] (plus a two-cell margin)
// and returns the triangles of its zero set, all components, vertices welded. Blocks of 8^3 cells whose
// centre value proves (by the Lipschitz bound) that they hold no crossing are not sampled.
TriMesh polygonize(const Implicit& fn, int res);

}  // namespace mm
