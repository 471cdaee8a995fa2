// metamorph morph SOURCE TARGET [--features F.json] [--frames N] -o DIR, and the default job (no
// arguments): the built-in pair, Spot (tests/data/models/spot.obj, CC0) into the generated octopus.
#include <iostream>

#include "cli/commands.hpp"
#include "engine/morph/morph.hpp"

namespace mm::cli {
namespace {

struct MorphArgs {
  std::string source, target, features, out, topology = "metamesh", interpolation = "rigid",
                                              frame_precision = "single", glb_compression = "none";
  int32_t frames = 30;
  MorphOptions opt;
  Exec exec;
};

void add_morph_options(CLI::App& sub, MorphArgs& a) {
  sub.add_option("--features", a.features, "feature pairs (JSON: {\"pairs\": [{\"source\": i, \"target\": j}]})");
  sub.add_option("--frames", a.frames, "frames to write, t = 0 and t = 1 included")->capture_default_str();
  sub.add_option("--frame-precision", a.frame_precision,
                 "single: frame positions rounded to float (half the bytes); double: every bit")
      ->capture_default_str();
  sub.add_option("--topology", a.topology, "metamesh | overlay | pseudo | source | target")->capture_default_str();
  sub.add_option("--tolerance", a.opt.two_ended.tolerance,
                 "metamesh: largest distance of an overlay vertex from the simplified morph mesh, at either "
                 "end, as a fraction of that end's bounding-box diagonal")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub.add_option("--presimplify", a.opt.presimplify,
                 "metamesh: simplify each input on its sphere to this share of --tolerance before the overlay "
                 "(its removed vertices stay within --tolerance all the same; 0: overlay the inputs as they are)")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  sub.add_option("--max-input-vertices", a.opt.max_input_vertices,
                 "reduce an input with more vertices to this many by QEM before the sphere stage, its feature "
                 "points kept (the errors are still measured against the input; 0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub.add_option("--memory-limit", a.opt.memory_limit_gb,
                 "metamesh: refuse, before the work, inputs whose morph would need more memory than this "
                 "(GB, estimated from their sizes; 0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub.add_option("--interpolation", a.interpolation,
                 "rigid: as-rigid-as-possible in a common frame, pose interpolated; pose: eq. (7) in the common "
                 "frame, pose interpolated; linear: eq. (7) in input coordinates")
      ->capture_default_str();
  sub.add_flag("!--no-untangle", a.opt.untangle,
               "rigid: leave the frames as the interpolation makes them, without the local smoothing where "
               "they intersect themselves");
  sub.add_option("--steps", a.opt.warp.steps, "RBF warp steps K (paper: 10-100)")->capture_default_str();
  sub.add_option("--radius", a.opt.warp.radius, "RBF support radius (chord length on the unit sphere)")
      ->capture_default_str();
  sub.add_option("--warp-relax", a.opt.warp_relax_sweeps,
                 "relaxation sweeps of both warped embeddings, features pinned (0: none)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub.add_option("--coarse", a.opt.sphere.max_coarse, "largest coarse mesh handed to curvature flattening")
      ->capture_default_str();
  sub.add_flag("--no-relax", [&a](int64_t) { a.opt.sphere.relax = false; }, "skip the spherical relaxation");
  sub.add_option("--source-tolerance", a.opt.metamesh.source_tolerance,
                 "pseudo: refine faces farther than this fraction of the source diagonal from the source "
                 "(0: the paper's pseudo-metamesh only)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub.add_option("--error-rounds", a.opt.metamesh.error_rounds,
                 "pseudo: error-driven refinement levels at most (beyond the paper)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  sub.add_option("--error-samples", a.opt.error_samples, "area samples per side for the approximation errors")
      ->capture_default_str();
  sub.add_flag("--no-glb", [&a](int64_t) { a.opt.glb.enabled = false; }, "do not write DIR/morph.glb");
  sub.add_option("--glb-keys", a.opt.glb.keys,
                 "key frames of the glb for the rigid and pose interpolations (K - 1 morph targets, t = 0 and 1 "
                 "included); 0: the fewest of 2, 3, 5, 9, ... 65 within --glb-key-error")
      ->check(CLI::Range(0, 256) & !CLI::IsMember({1}))
      ->capture_default_str();
  sub.add_option("--glb-key-error", a.opt.glb.key_error,
                 "--glb-keys 0: largest distance of the glb's path from the exact one, relative to the diagonal")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub.add_option("--duration", a.opt.glb.duration, "seconds the glb animation takes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub.add_option("--glb-compression", a.glb_compression,
                 "none: float attributes; quantize: 16-bit positions, 8-bit normals (KHR_mesh_quantization)")
      ->capture_default_str();
  add_exec_options(sub, a.exec);
}

int run(MorphArgs& a) {
  a.opt.features = a.features;
  a.opt.frames = a.frames;
  a.opt.topology = parse_topology(a.topology);
  a.opt.interpolation = parse_interpolation(a.interpolation);
  a.opt.frame_precision = parse_precision(a.frame_precision);
  a.opt.glb.compression = parse_glb_compression(a.glb_compression);
  const nlohmann::json r = morph_files(a.source, a.target, a.opt, a.exec, a.out, [](const std::string& stage) {
    stage_hook(stage);
    std::cerr << "metamorph: " << stage << "\n";
  });
  for (const auto& w : r["warp"]["warnings"]) std::cerr << "metamorph: warning: " << w.get<std::string>() << "\n";
  for (const auto& w : r["features"]["warnings"]) std::cerr << "metamorph: warning: " << w.get<std::string>() << "\n";
  std::cout << "morph " << a.source << " -> " << a.target << ": " << r["morph"]["vertices"] << " vertices, "
            << r["morph"]["faces"] << " faces (" << a.topology << "), " << a.frames << " frames, "
            << r["seconds"]["total"].get<double>() << " s\n"
            << "result in " << a.out << "/ (meta_source.obj, meta_target.obj, frames/, "
            << (a.opt.glb.enabled ? "morph.glb, " : "") << "report.json)\n";
  return 0;
}

Register reg(40, [](CLI::App& app, int* status) {
  auto a = std::make_shared<MorphArgs>();
  CLI::App* sub = app.add_subcommand("morph", "morph SOURCE into TARGET and write the frames");
  sub->add_option("source", a->source, "source mesh (OBJ, OFF, PLY, STL; or gen:SHAPE)")->required();
  sub->add_option("target", a->target, "target mesh")->required();
  sub->add_option("-o,--output", a->out, "output folder")->required();
  add_morph_options(*sub, *a);
  sub->callback([a, status] { *status = run(*a); });
});

}  // namespace

int run_default() {
  MorphArgs a;
  a.source = std::string(MM_SOURCE_DIR) + "/tests/data/models/spot.obj";
  a.target = "gen:octopus";
  a.out = "out/default-morph";
  std::cout << "metamorph: no arguments, morphing the built-in pair (Spot into a generated octopus)\n";
  return run(a);
}

}  // namespace mm::cli
