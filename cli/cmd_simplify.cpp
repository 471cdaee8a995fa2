// metamorph simplify FILE -o OUT [--vertices N | --error T] [--window W] [--length-weight w] [--threads N]
// [--serial]: Paper 3.1 +
// 3.2 on one mesh.
// Reads and validates the input (closed, 2-manifold, genus 0), PCA-normalizes it, simplifies it by QEM
// edge collapses (to N vertices, or until the T_err rule fires; both given: whichever comes first; neither:
// the paper's T_err = 0.0025, window 100), maps the result back to input coordinates and writes it.
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/timer.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/simplify/simplify.hpp"

namespace mm::cli {
namespace {

struct SimplifyArgs {
  std::string in, out;
  int32_t vertices = 0;
  double error = -1;
  int32_t window = 100;
  double length_weight = 0.0;
  Exec exec;
};

void run(const SimplifyArgs& a) {
  const MorphInput in = prepare_input(read_mesh(a.in), a.in);
  for (const std::string& w : in.warnings) std::cerr << "simplify: warning: " << w << "\n";
  const Timer timer;
  TriMesh m = in.mesh;
  const PoseTransform pose = pca_pose(m.V, m.F);
  apply_pose(pose, m.V);
  SimplifyOptions opt;
  opt.target_vertices = a.vertices;
  opt.window = a.window;
  opt.length_weight = a.length_weight;
  opt.use_error_rule = a.error >= 0 || a.vertices == 0;
  if (a.error >= 0) opt.max_error = a.error;
  const SimplifyResult s = simplify(m, opt, a.exec);
  std::vector<int32_t> to_input;
  TriMesh out = compact(s, to_input);
  for (Vec3& p : out.V) p = pose.invert(p);
  const double seconds = timer.seconds();
  write_mesh(a.out, out);
  std::cout << "simplify: " << a.in << ": " << in.mesh.num_vertices() << " V, " << in.mesh.num_faces()
            << " F -> " << a.out << ": " << out.num_vertices() << " V, " << out.num_faces() << " F\n"
            << "  stop: " << to_string(s.stop) << " after " << s.record.size() << " collapses";
  if (opt.use_error_rule) std::cout << " (last block MSE " << s.last_mse << ", T_err " << opt.max_error << ")";
  std::cout << "\n  time: " << seconds << " s (normalize + simplify)\n";
}

const Register reg(20, [](CLI::App& app, int* status) {
  auto args = std::make_shared<SimplifyArgs>();
  CLI::App* sub = app.add_subcommand("simplify", "PCA-normalize and QEM-simplify a closed genus-0 mesh "
                                                 "(paper 3.1, 3.2)");
  sub->add_option("FILE", args->in, "input mesh (.obj .off .ply .stl)")->required();
  sub->add_option("-o,--output", args->out, "output mesh (.obj or .ply)")->required();
  auto* n = sub->add_option("--vertices", args->vertices, "target vertex count")->check(CLI::Range(4, 1 << 30));
  auto* t = sub->add_option("--error", args->error, "T_err: stop when the block MSE exceeds it (normalized "
                                                    "frame; default 0.0025 when --vertices is not given)")
                ->check(CLI::NonNegativeNumber);
  n->excludes(t);
  sub->add_option("--window", args->window, "collapses between the compared versions M' and M''")
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--length-weight", args->length_weight,
                  "edge length term added to the QEM cost (x mean face area; 0: plain Garland-Heckbert)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  add_exec_options(*sub, args->exec);
  sub->callback([args, status] {
    run(*args);
    *status = 0;
  });
});

}  // namespace
}  // namespace mm::cli
