// metamorph render MESH... -o OUT.png: ray-cast PNG pictures of meshes (e.g. morph frames). Several meshes
// are tiled into one image (--grid COLS per row, default one row); --same-camera frames them all with one
// camera so a morph strip shows relative sizes. Exit status: 0 written, 1 unreadable, 2 invalid mesh.
#include <iostream>
#include <map>
#include <memory>
#include <regex>

#include "cli/commands.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/render/render.hpp"

namespace mm::cli {
namespace {

struct RenderArgs {
  std::vector<std::string> files;
  std::string out;
  std::string size = "800x600";
  std::string view = "iso";
  int32_t grid = 0;
  bool same_camera = false, flat = false;
  RenderOptions opt;
  Exec exec;
};

bool parse_size(const std::string& s, int32_t& w, int32_t& h) {
  static const std::regex re("([0-9]{1,5})x([0-9]{1,5})");
  std::smatch m;
  if (!std::regex_match(s, m, re)) return false;
  w = std::stoi(m[1]);
  h = std::stoi(m[2]);
  return w >= 1 && h >= 1 && w <= 16384 && h <= 16384;
}

int run(RenderArgs& a) {
  parse_size(a.size, a.opt.width, a.opt.height);  // validated by the option's check
  const std::map<std::string, View> views{
      {"front", View::front}, {"side", View::side}, {"top", View::top}, {"iso", View::iso}};
  a.opt.view = views.at(a.view);  // validated by the option's check
  a.opt.smooth = !a.flat;
  std::vector<TriMesh> meshes;
  std::vector<Box> boxes;
  for (const std::string& f : a.files) {
    meshes.push_back(read_mesh(f));
    boxes.push_back(mesh_box(meshes.back()));
  }
  Box all = boxes[0];
  for (const Box& b : boxes) all = box_union(all, b);
  std::vector<Image> tiles;
  for (size_t i = 0; i < meshes.size(); ++i)
    tiles.push_back(render_image(meshes[i], a.same_camera ? all : boxes[i], a.opt, a.exec));
  const int32_t cols = a.grid > 0 ? a.grid : static_cast<int32_t>(tiles.size());
  const Image img = tiles.size() == 1 ? std::move(tiles[0]) : tile_images(tiles, cols);
  write_png(a.out, img);
  std::cout << "render: " << meshes.size() << (meshes.size() == 1 ? " mesh" : " meshes") << " -> " << a.out
            << " (" << img.width << "x" << img.height << ")\n";
  return 0;
}

Register reg(80, [](CLI::App& app, int* status) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand("render", "ray-cast meshes (e.g. morph frames) to a PNG, tiled side by side");
  sub->add_option("meshes", a->files, "mesh files (OBJ, OFF, PLY, STL)")->required();
  sub->add_option("-o,--output", a->out, "output PNG")->required();
  sub->add_option("--view", a->view, "front (along -z) | side (along -x) | top (along -y) | iso")
      ->check(CLI::IsMember({"front", "side", "top", "iso"}))
      ->capture_default_str();
  sub->add_option("--size", a->size, "size of each tile, WxH")
      ->check([](const std::string& s) {
        int32_t w, h;
        return parse_size(s, w, h) ? std::string() : "expected WxH with 1 <= W, H <= 16384, got '" + s + "'";
      })
      ->capture_default_str();
  sub->add_option("--grid", a->grid, "tiles per row (default: all in one row)")->check(CLI::PositiveNumber);
  sub->add_flag("--same-camera", a->same_camera, "one camera framing all meshes (shows relative sizes)");
  sub->add_flag("--perspective", a->opt.perspective, "perspective camera (default orthographic)");
  sub->add_flag("--flat", a->flat, "face normals instead of smooth per-vertex normals");
  sub->add_flag("--wireframe", a->opt.wireframe, "draw the triangle edges");
  sub->add_option("--wire-width", a->opt.wire_width, "wireframe line width as a barycentric coordinate")
      ->check(CLI::Range(0.0, 1.0 / 3.0))
      ->capture_default_str();
  add_exec_options(*sub, a->exec);
  sub->callback([a, status] { *status = run(*a); });
});

}  // namespace
}  // namespace mm::cli
