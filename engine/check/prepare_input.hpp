// Morph-input preparation (Paper section 1: the method takes closed, 2-manifold, genus-0 meshes).
// Invariant of the result: the mesh is a single closed, edge- and vertex-manifold, consistently and
// outward (CCW seen from outside, signed volume > 0) oriented genus-0 surface without degenerate faces or
// unreferenced vertices; to_file/from_file translate its vertex indices to and from the file's order.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

struct MorphInput {
  TriMesh mesh;
  std::vector<int32_t> to_file;    // to_file[internal vertex] = vertex index in the file
  std::vector<int32_t> from_file;  // from_file[file vertex] = internal index, or -1 if it was dropped
  std::vector<std::string> warnings;
  std::string name;
};

// Checks, in this order: empty / no faces; non-finite coordinates; index out of range; degenerate faces
// (repeated index or zero area, see analyze.hpp); then drops unreferenced vertices (warning); then
// boundary edges; non-manifold edges; non-manifold vertices; inconsistent orientation; several
// components; genus != 0. The first failing check throws mm::InputError("NAME: <problem sentence>"),
// locations in the file's own numbering. A valid but inside-out mesh (signed volume < 0) has all its
// faces flipped, with a warning.
MorphInput prepare_input(TriMesh raw, const std::string& name);

}  // namespace mm
