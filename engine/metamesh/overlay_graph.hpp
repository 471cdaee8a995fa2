// The overlay's planar graph between its two steps (engine/metamesh/overlay.hpp): the nodes and, for
// every input edge, the chain of nodes along it; overlay_cells() turns it into triangles.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "kernels/arc_trace.hpp"

namespace mm {

// Nodes: [0, nA) the source vertices, then the target vertices that are not at a source vertex, then
// the crossings. Chains list each edge's nodes from ends[e][0] to ends[e][1].
struct OverlayGraph {
  const ArcMesh* A = nullptr;  // source embedding
  const ArcMesh* B = nullptr;  // target embedding
  std::vector<Where> a_in_b, b_in_a;  // where each source vertex lies in B, and each target vertex in A
  std::vector<int32_t> node_of_b;     // node of each target vertex
  int32_t num_nodes = 0, first_crossing = 0;
  std::vector<std::array<int32_t, 2>> crossing_edges;  // per crossing: its source edge, its target edge
  std::vector<std::array<int32_t, 2>> crossing_at;     // its index in the two chains
  std::vector<int64_t> chain_a_offset, chain_b_offset;
  std::vector<int32_t> chain_a, chain_b;
};

// The cells of the graph, triangulated (counter-clockwise seen from outside); S: the nodes' sphere
// positions (rounded for the crossings), used only to pick well-shaped ears. Throws mm::Error when the
// graph is not a valid planar subdivision of the sphere (an internal inconsistency).
std::vector<Tri> overlay_cells(const OverlayGraph& g, const std::vector<Vec3>& S, const Exec& exec);

}  // namespace mm
