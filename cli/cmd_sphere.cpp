// metamorph sphere FILE -o sphere.obj [--report report.json] [--coarse N] [--no-relax] [--tetrahedron]:
// the spherical parameterization (paper 3.3) of one mesh, written in the file's vertex order.
#include <fstream>
#include <iostream>
#include <map>

#include "cli/commands.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/sphere/sphere_map.hpp"

namespace mm::cli {
namespace {

struct SphereArgs {
  std::string input, out, report;
  bool no_relax = false;
  SphereOptions opt;
  Exec exec;
};

int run(SphereArgs& a) {
  MorphInput in = prepare_input(read_mesh(a.input), a.input);
  for (const std::string& w : in.warnings) std::cerr << "metamorph: warning: " << w << "\n";
  TriMesh& mesh = in.mesh;
  apply_pose(pca_pose(mesh.V, mesh.F), mesh.V);
  a.opt.relax = !a.no_relax;
  const SphereResult res = sphere_map(mesh, a.opt, a.exec);

  // Back to the file's numbering; vertices the file does not reference are written at the origin.
  TriMesh out;
  out.V.assign(in.from_file.size(), Vec3::Zero());
  for (size_t i = 0; i < res.S.size(); ++i) out.V[in.to_file[i]] = res.S[i];
  out.F = mesh.F;
  for (Tri& t : out.F)
    for (int32_t& v : t) v = in.to_file[v];
  write_mesh(a.out, out);

  const nlohmann::json rep = res.report.to_json();
  if (!a.report.empty()) write_file(a.report, rep.dump(2) + "\n");
  const SphereReport& r = res.report;
  std::cout << "sphere: " << in.mesh.num_vertices() << " vertices, path " << r.path << " (coarse "
            << r.coarse_vertices << "), " << r.splits << " splits (" << r.kernel_splits + r.bisector_splits + r.repaired_splits
            << " fallback), " << r.validity.summary() << ", area |log| mean " << r.distortion.area_log_mean
            << " max " << r.distortion.area_log_max << ", " << r.t_total << " s -> " << a.out << "\n";
  return 0;
}

Register reg(30, [](CLI::App& app, int* status) {
  auto a = std::make_shared<SphereArgs>();
  CLI::App* sub = app.add_subcommand("sphere", "map a closed genus-0 mesh onto the unit sphere (valid embedding)");
  sub->add_option("input", a->input, "input mesh (.obj .off .ply .stl)")->required();
  sub->add_option("-o,--output", a->out, "embedding to write (.obj or .ply): unit vectors, input faces")
      ->required();
  sub->add_option("--report", a->report, "write the sphere report (JSON)");
  sub->add_option("--coarse", a->opt.max_coarse, "largest coarse mesh handed to the flattening")
      ->check(CLI::Range(4, 1 << 30))
      ->capture_default_str();
  sub->add_option("--length-weight", a->opt.simplify.length_weight,
                  "QEM length term of the simplification (x mean face area; 0: plain QEM)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  sub->add_flag("--no-relax", a->no_relax, "no relaxation (splits only)");
  sub->add_option("--relax-target", a->opt.relax_target, "relaxation target: area (3D area shares) or uniform (ring centroid)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, RelaxTarget>{{"area", RelaxTarget::Area}, {"uniform", RelaxTarget::Uniform}}))
      ->capture_default_str();
  sub->add_option("--relax-sweeps", a->opt.relax_sweeps, "relaxation sweeps each time the mesh grows by 1.5x")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  sub->add_option("--split-relax", a->opt.split_relax_rounds, "relaxation rounds of the two vertices of each split")
      ->check(CLI::Range(0, 100))->capture_default_str();
  sub->add_option("--relax-budget", a->opt.relax_budget, "vertex moves per relaxation level (more sweeps on small levels)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 40))->capture_default_str();
  sub->add_option("--relax-iterations", a->opt.relax_iterations, "final relaxation sweeps at full resolution")
      ->check(CLI::Range(0, 100000))->capture_default_str();
  sub->add_flag("--tetrahedron", a->opt.force_tetrahedron, "skip the flattening: the guaranteed path");
  add_exec_options(*sub, a->exec);
  sub->callback([a, status] { *status = run(*a); });
});

}  // namespace
}  // namespace mm::cli
