// Renders triangle meshes to RGB images so that meshes and morph frames can be looked at: one Embree
// primary ray per pixel, Lambert shading with ambient and two camera-fixed directional lights, flat or
// smooth normals, optional wireframe overlay. Back faces (seen from inside: a face turned inside-out)
// are drawn in red so that flipped triangles stand out. Output bytes depend only on the inputs, never on
// the thread count: every pixel is computed on its own.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

enum class View { front, side, top, iso };  // look along -z, -x, -y, and from (+1, +1, +1)

struct RenderOptions {
  int32_t width = 800, height = 600;
  View view = View::iso;
  bool perspective = false;  // false: orthographic
  bool smooth = true;        // per-vertex (area-weighted) normals; false: face normals
  bool wireframe = false;    // draw edges where the smallest barycentric coordinate < wire_width
  double wire_width = 0.03;
};

inline constexpr uint8_t kBackgroundGrey = 242;  // background: R = G = B = this

// 8-bit RGB, rows top to bottom, 3 bytes per pixel.
struct Image {
  int32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// Axis-aligned box the camera frames.
struct Box {
  Vec3 lo, hi;
};

// Bounding box of the vertices referenced by faces. Throws mm::InputError for a mesh without faces.
Box mesh_box(const TriMesh& mesh);
Box box_union(const Box& a, const Box& b);

// Renders mesh framed by `frame` (all of it visible from opt.view). Throws mm::InputError for an empty
// mesh, a face index out of range or a non-finite vertex, mm::Error when Embree fails.
Image render_image(const TriMesh& mesh, const Box& frame, const RenderOptions& opt, const Exec& exec);

// Tiles same-sized images in row-major order, `cols` per row; empty cells are background.
Image tile_images(const std::vector<Image>& tiles, int32_t cols);

// Writes a PNG (stb_image_write). Throws mm::Error when the file cannot be written.
void write_png(const std::string& path, const Image& image);

}  // namespace mm
