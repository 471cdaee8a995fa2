// Mesh statistics and morph-input validity (Paper section 1 and 3: inputs are closed, 2-manifold,
// genus-0 triangle meshes). analyze_mesh() never crashes and never throws on any TriMesh (indices out of
// range, NaN coordinates, empty arrays) and runs in linear time: edges are grouped by two counting sorts,
// fans and components by union-find on flat arrays.
//
// Definitions (all examples are the lowest-indexed offender, in the file's own vertex/face numbering):
// - a face is "in range" when its three indices are in [0, V); only such faces count below;
// - a face is degenerate when two of its indices are equal, or its area (computed in double) is at most
//   1e-30 * bbox_diagonal^2 (so exactly collinear corners with a zero cross product are degenerate);
// - edges are unordered vertex pairs of the in-range, non-repeated-index faces: boundary = used once,
//   non-manifold = used by three or more faces, inconsistently oriented = used twice in the same direction;
// - a fan of vertex v is a maximal set of faces around v connected across edges used by exactly two faces;
//   v is non-manifold (pinched) when it has two or more fans;
// - a closed genus-0 mesh whose signed volume is at most kFlatVolume * bbox_diagonal^3 in magnitude
//   encloses nothing (its faces fold onto each other): not a valid morph input;
// - genus is set when the mesh is closed, edge- and vertex-manifold and consistently oriented:
//   genus = (2 * components - euler) / 2, summed over components.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// Relative volume below which a closed surface encloses nothing (a thin plate 1% thick has about 7e-3).
constexpr double kFlatVolume = 1e-12;

struct MeshStats {
  int64_t vertices = 0, faces = 0;
  Vec3 bbox_min = Vec3::Zero(), bbox_max = Vec3::Zero();  // over finite coordinates
  double area = 0.0;    // faces with finite, in-range corners
  double volume = 0.0;  // signed; > 0 for a closed mesh oriented outward (CCW seen from outside)
  int64_t components = 0;  // connected components of the referenced vertices

  int64_t edges = 0;  // distinct edges
  int64_t boundary_edges = 0;
  std::array<int32_t, 2> boundary_example{-1, -1};
  int64_t nonmanifold_edges = 0;
  std::array<int32_t, 2> nonmanifold_example{-1, -1};
  int32_t nonmanifold_example_faces = 0;  // faces sharing the example edge
  int64_t nonmanifold_vertices = 0;
  int32_t nonmanifold_vertex_example = -1;
  int32_t nonmanifold_vertex_fans = 0;  // fans at the example vertex
  int64_t inconsistent_edges = 0;
  std::array<int32_t, 2> inconsistent_example{-1, -1};
  int64_t degenerate_faces = 0;
  int32_t degenerate_example = -1;
  int64_t nonfinite_vertices = 0;
  int32_t nonfinite_example = -1;
  int64_t out_of_range_faces = 0;
  int32_t out_of_range_example = -1;  // face index
  int64_t unreferenced_vertices = 0;

  int64_t euler = 0;   // referenced vertices - edges + faces (topology faces)
  int64_t genus = -1;  // -1 when not closed, manifold and consistently oriented
  bool closed_manifold = false;  // no boundary, non-manifold or inconsistent edge, no pinched vertex

  bool valid_morph_input = false;
  // Why it is not a valid morph input, one precise sentence each, in prepare_input's check order.
  std::vector<std::string> problems;
  // Not errors, but prepare_input changes the mesh for them (unreferenced vertices, inside-out).
  std::vector<std::string> notes;
};

MeshStats analyze_mesh(const TriMesh& mesh);

}  // namespace mm
