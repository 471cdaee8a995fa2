// metamorph generate SHAPE [--resolution R] [--subdivide K] [--irregular SEED] -o FILE: writes a generated
// closed genus-0 test shape (engine/gen/shapes.hpp); metamorph subdivide IN -o OUT --levels K: midpoint
// 1-to-4 subdivision of a mesh file (high-resolution benchmark inputs).
#include <iostream>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/core/timer.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm::cli {
namespace {

struct GenerateArgs {
  std::string shape, out;
  int resolution = 0, subdivide = 0;
  int64_t irregular = -1;
};

int generate(const GenerateArgs& a) {
  Timer t;
  TriMesh mesh = make_shape(a.shape, a.resolution);
  for (int l = 0; l < a.subdivide; ++l) mesh = subdivide_midpoint(mesh);
  if (a.irregular >= 0) mesh = make_irregular(mesh, static_cast<uint64_t>(a.irregular));
  const double seconds = t.seconds();
  write_mesh(a.out, mesh);
  std::cout << "generate: " << a.shape << ": " << mesh.num_vertices() << " vertices, " << mesh.num_faces()
            << " faces, " << seconds << " s -> " << a.out << "\n";
  return 0;
}

struct SubdivideArgs {
  std::string input, out;
  int levels = 1;
};

int subdivide(const SubdivideArgs& a) {
  TriMesh mesh = read_mesh(a.input);
  Timer t;
  for (int l = 0; l < a.levels; ++l) {
    try {
      mesh = subdivide_midpoint(mesh);
    } catch (const Error& e) {
      throw InputError(a.input + ": cannot subdivide: " + e.what());
    }
  }
  const double seconds = t.seconds();
  write_mesh(a.out, mesh);
  std::cout << "subdivide: " << a.input << ": " << mesh.num_vertices() << " vertices, " << mesh.num_faces()
            << " faces, " << seconds << " s -> " << a.out << "\n";
  return 0;
}

std::string shape_list() {
  std::string s;
  for (const std::string& n : shape_names()) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

Register reg_generate(95, [](CLI::App& app, int* status) {
  auto a = std::make_shared<GenerateArgs>();
  CLI::App* sub = app.add_subcommand("generate", "write a generated closed genus-0 test shape");
  sub->add_option("shape", a->shape, "one of: " + shape_list())->required();
  sub->add_option("--resolution", a->resolution,
                  "shape resolution (icosphere: levels; tubes: vertices around; hand, octopus, spikes: grid "
                  "cells along the longest side; plate: cells along a side); 0 = the shape's default")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--subdivide", a->subdivide, "midpoint 1-to-4 subdivision levels applied after")
      ->check(CLI::Range(0, 6));
  sub->add_option("--irregular", a->irregular, "randomize connectivity with this seed (random edge flips)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("-o,--output", a->out, "mesh file to write (.obj or .ply)")->required();
  sub->callback([a, status] { *status = generate(*a); });
});

Register reg_subdivide(96, [](CLI::App& app, int* status) {
  auto a = std::make_shared<SubdivideArgs>();
  CLI::App* sub = app.add_subcommand("subdivide", "midpoint 1-to-4 subdivision of a closed mesh (x4 faces per level)");
  sub->add_option("input", a->input, "input mesh (.obj .off .ply .stl)")->required();
  sub->add_option("-o,--output", a->out, "mesh file to write (.obj or .ply)")->required();
  sub->add_option("--levels", a->levels, "subdivision levels")->check(CLI::Range(0, 6))->capture_default_str();
  sub->callback([a, status] { *status = subdivide(*a); });
});

}  // namespace
}  // namespace mm::cli
