// metamorph convert IN -o OUT: reads any supported mesh (.obj .off .ply .stl) and writes it as OBJ or
// binary PLY, chosen by OUT's extension.
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "engine/io/mesh_io.hpp"

namespace {

struct ConvertArgs {
  std::string in, out;
};

const mm::cli::Register reg(90, [](CLI::App& app, int* status) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand("convert",
                                     "convert a mesh between formats (reads .obj .off .ply .stl, "
                                     "writes .obj .ply)");
  sub->add_option("IN", args->in, "input mesh")->required();
  sub->add_option("-o,--output", args->out, "output mesh (.obj or .ply)")->required();
  sub->callback([args, status] {
    const mm::TriMesh mesh = mm::read_mesh(args->in);
    mm::write_mesh(args->out, mesh);
    std::cout << "convert: " << args->in << " -> " << args->out << " (" << mesh.num_vertices()
              << " vertices, " << mesh.num_faces() << " faces)\n";
    *status = 0;
  });
});

}  // namespace
