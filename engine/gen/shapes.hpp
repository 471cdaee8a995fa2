// Generated test shapes: closed, genus-0, 2-manifold, outward-oriented (positive volume) triangle meshes,
// deterministic, with a resolution parameter (a few hundred faces for tests, ~1M for benchmarks). Most are
// far from star-shaped, to stress the spherical parameterization (paper section 3.2 asks for a valid
// embedding of any genus-0 mesh).
//
// Construction: the icosphere by subdivision; the tubes (U capsule, spiral) and the plate by explicit
// sweeps / box maps (genus 0 by construction); the branching shapes (hand, octopus, spiky blob) as implicit
// functions polygonized with marching tetrahedra (engine/gen/polygonize.hpp), keeping the largest component
// and checked to be genus 0. Every generator throws mm::Error if its result fails these properties.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// The regular icosahedron (12 vertices at (0, +-1, +-g) and its cyclic permutations, g the golden ratio;
// 20 faces, counter-clockwise from outside), not normalized.
TriMesh make_icosahedron();

// Icosahedron subdivided `levels` times, vertices projected to the unit sphere: 20 * 4^levels faces.
TriMesh make_icosphere(int levels);

// A capsule (tube radius 0.2 with hemispherical caps) bent into a U with two arms of length 3 whose
// surfaces are 0.1 apart. `res` = vertices around the tube (6..4096); faces ~ 11 res^2 (752 at res 8,
// ~1.06M at 300).
TriMesh make_u_capsule(int res);

// A tube (radius 0.2) swept along a helix of radius 1 and pitch 0.6 for `turns` turns, with round caps.
// `res` = vertices around the tube (6..4096); faces ~ 10 res^2 per turn (~1.05M at res 160, 4 turns).
TriMesh make_spiral_tube(int res, double turns = 4.0);

// A palm (rounded box) with four long splayed fingers and a thumb, each a chain of capsules blended into
// the palm. `res` = grid cells along the longest side of the bounding box (>= 48); faces ~ 8 res^2
// (18.7k at 48, ~1.01M at 350).
TriMesh make_hand(int res);

// A body with 8 long tapering tentacles that curl at their ends. `res` as for make_hand (>= 64);
// faces ~ 13 res^2 (54k at 64, ~1.09M at 286).
TriMesh make_octopus(int res);

// The unit sphere with `spikes` (1..400) long thin tapering spikes (length 1.2). `res` as for make_hand
// (>= 48); faces ~ 12 res^2 with 24 spikes (31k at 48, ~1.01M at 288).
TriMesh make_spiky_blob(int res, int spikes = 24);

// A thin flat plate: a 1 x 1 x 0.02 box with fully rounded edges (radius 0.01). `res` = cells along a side
// of the flat faces (2..8192); faces ~ 4.8 res^2 (240 at 4, ~0.97M at 450).
TriMesh make_thin_plate(int res);

// Randomizes connectivity by valid random edge flips (the mesh stays closed and manifold, no degenerate
// face, no fold: the flipped pair is nearly flat before and after) and moves every vertex a little along
// its tangent plane. Same seed, same result. The input must be closed and manifold.
TriMesh make_irregular(const TriMesh& mesh, uint64_t seed);

// Names accepted by make_shape: icosphere, u-capsule, spiral, hand, octopus, spikes, plate.
const std::vector<std::string>& shape_names();

// Builds a shape by name at `res` (the first parameter of its generator; 0 = the shape's default).
// Throws mm::InputError for an unknown name or a resolution out of range.
TriMesh make_shape(const std::string& name, int res);

}  // namespace mm
