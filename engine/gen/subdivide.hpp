// Midpoint 1-to-4 subdivision: every edge gets its midpoint, every face four children. Keeps the surface
// (flat) and the topology; used to make high-resolution inputs for tests and benchmarks.
#pragma once
#include "engine/core/mesh.hpp"

namespace mm {

// One level of 1-to-4 subdivision of a closed mesh. New vertices are appended after the old ones.
TriMesh subdivide_midpoint(const TriMesh& mesh);

}  // namespace mm
