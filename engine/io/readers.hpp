// The per-format parsers behind mm::parse_mesh. Each takes the whole file in memory and the file name
// for messages, and throws mm::ReadError on any malformed, truncated or out-of-range content.
#pragma once
#include <string>
#include <string_view>

#include "engine/core/mesh.hpp"

namespace mm::io {

TriMesh parse_obj(std::string_view data, const std::string& name);
TriMesh parse_off(std::string_view data, const std::string& name);
TriMesh parse_ply(std::string_view data, const std::string& name);
TriMesh parse_stl(std::string_view data, const std::string& name);

}  // namespace mm::io
