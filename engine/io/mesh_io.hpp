// Mesh file input and output. Readers: OBJ, OFF, PLY (ascii, binary little/big endian, face lists or
// tristrips), STL (ascii, binary; identical positions welded). Writers: OBJ, binary PLY.
// Every failure throws mm::ReadError naming the file, the problem and where (line or byte offset).
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/mesh.hpp"

namespace mm {

// Reads by extension (.obj .off .ply .stl, case-insensitive). Faces with more than three corners are
// fan-triangulated. Vertex order is the file's own.
TriMesh read_mesh(const std::string& path);

// Parses a file already in memory; `name` is used in error messages, `ext` chooses the format.
TriMesh parse_mesh(std::string_view data, const std::string& name, const std::string& ext);

// Positions as written: Double keeps every bit (reading back gives the same doubles); Single writes
// each coordinate rounded to float (in OBJ the shortest text that a float parser reads back as that
// float, in PLY `property float`) — what viewers and DCC tools hold anyway, at about half the bytes.
enum class Precision { Double, Single };

// Writes by extension (.obj or .ply). Writes to a temporary file and renames it, so a failed write leaves
// nothing behind. Throws mm::Error on failure.
void write_mesh(const std::string& path, const TriMesh& mesh, Precision precision = Precision::Double);

// Writes `bytes` to path through a temporary file renamed at the end (what write_mesh does), so a failed
// write, a full disk included, leaves nothing behind. Throws mm::Error naming the file and the cause.
void write_file(const std::string& path, const std::string& bytes);

// Frames of one mesh (the same faces, new positions): the face lines are formatted once by
// obj_face_lines(F), and write_obj_frame(path, V, lines) writes the file write_mesh would write for
// {V, F} (.obj), byte for byte. Thread-safe.
std::string obj_face_lines(const std::vector<Tri>& F);
void write_obj_frame(const std::string& path, const std::vector<Vec3>& V, const std::string& face_lines,
                     Precision precision = Precision::Double);

}  // namespace mm
