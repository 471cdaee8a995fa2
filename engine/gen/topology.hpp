// Topology checks and clean-up shared by the shape generators: components, Euler characteristic, and the
// acceptance test every generated shape passes (closed, consistently oriented, one component, genus 0,
// no near-zero-area face, positive volume).
#pragma once
#include <string>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// Component id per face (faces sharing a vertex are connected), ids 0..count-1 in order of first face.
std::vector<int32_t> face_components(const std::vector<Tri>& F, int32_t num_vertices, int32_t* count);

// The component with the most faces (the lowest id on ties), unreferenced vertices dropped, order kept.
TriMesh keep_largest_component(const TriMesh& mesh);

// Signed volume (divergence theorem); positive for a closed outward-oriented mesh.
double signed_volume(const TriMesh& mesh);

// Throws mm::Error naming `what` unless the mesh is closed (every edge in exactly two faces, opposite
// directions), one component, Euler characteristic 2, every face area > 1e-12 * bbox_diagonal^2, and has
// positive volume.
void require_closed_genus0(const TriMesh& mesh, const std::string& what);

}  // namespace mm
