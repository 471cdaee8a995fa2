#include "engine/morph/morph.hpp"

#include <cstdio>
#include <fstream>
#include <utility>

#include "engine/check/hausdorff.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "engine/gen/shapes.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/morph/defects_report.hpp"
#include "engine/metamesh/overlay.hpp"
#include "engine/metamesh/simplify_on_sphere.hpp"
#include "engine/morph/metamesh_json.hpp"
#include "engine/morph/pose_path.hpp"
#include "engine/morph/reduce_input.hpp"
#include "engine/morph/rigid_path.hpp"
#include "engine/morph/staging_dir.hpp"
#include "engine/simplify/normalize.hpp"
#include "engine/warp/features.hpp"
#include "engine/warp/relax_pinned.hpp"

namespace mm {
namespace {

using Side = MorphSide;

// A path "gen:NAME" or "gen:NAME:RES" names a generated shape (engine/gen/shapes.hpp).
TriMesh read_input(const std::string& path) {
  if (path.rfind("gen:", 0) != 0) return read_mesh(path);
  const std::string spec = path.substr(4);
  const size_t colon = spec.find(':');
  int res = 0;
  if (colon != std::string::npos) {
    try {
      res = std::stoi(spec.substr(colon + 1));
    } catch (const std::exception&) {
      throw OptionError(path + ": the resolution after the shape name is not a number");
    }
  }
  return make_shape(spec.substr(0, colon), res);
}

void load(Side& s) {
  Timer t;
  s.in = prepare_input(read_input(s.path), s.path);
  s.t_read = t.seconds();
}

void parameterize(Side& s, const SphereOptions& opt, const Exec& exec) {
  TriMesh n = s.in.mesh;
  s.pose = pca_pose(n.V, n.F);
  apply_pose(s.pose, n.V);
  s.sphere = sphere_map(n, opt, exec);
}

// The sphere of one input, in the file's own vertex order and faces (dropped vertices at the origin).
TriMesh sphere_in_file_order(const Side& s) {
  TriMesh out;
  out.V.assign(s.in.from_file.size(), Vec3::Zero());
  for (size_t i = 0; i < s.in.to_file.size(); ++i) out.V[s.in.to_file[i]] = s.sphere.S[i];
  out.F = s.in.mesh.F;
  for (Tri& t : out.F)
    for (int32_t& v : t) v = s.in.to_file[v];
  return out;
}


void write_frames(const std::filesystem::path& dir, const FramePath& path, const std::vector<Tri>& F,
                  int32_t frames, Precision precision, const Exec& exec) {
  std::filesystem::create_directories(dir);
  const std::string faces = obj_face_lines(F);  // the same in every frame: formatted once
  sample_frames(path, frames, exec, [&](int32_t i, const std::vector<Vec3>& V) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.obj", i);
    write_obj_frame((dir / name).string(), V, faces, precision);
  });
}

nlohmann::json side_json(const Side& s) {
  return {{"path", s.path},
          {"vertices", s.input_mesh().num_vertices()},
          {"faces", s.input_mesh().num_faces()},
          {"warnings", s.in.warnings},
          {"read_seconds", s.t_read},
          {"reduced", s.reduction},
          {"sphere", s.sphere.report.to_json()}};
}

// MorphOptions::max_input_vertices: the side's mesh reduced, `pinned` kept, the file's numbering and the
// original kept alongside; returns the reduced index of each vertex of the mesh before (empty: not reduced).
std::vector<int32_t> reduce(Side& s, int32_t max_vertices, const std::vector<int32_t>& pinned, const Exec& exec) {
  if (max_vertices <= 0 || s.in.mesh.num_vertices() <= max_vertices) return {};
  ReducedInput r = reduce_input(s.in.mesh, max_vertices, pinned, exec);
  std::vector<int32_t> to_file(r.input.size());
  std::vector<int32_t> from_file(s.in.from_file.size(), -1);
  for (size_t i = 0; i < r.input.size(); ++i) {
    to_file[i] = s.in.to_file[r.input[i]];
    from_file[to_file[i]] = static_cast<int32_t>(i);
  }
  s.reduction = {{"vertices", r.mesh.num_vertices()},
                 {"faces", r.mesh.num_faces()},
                 {"max_vertex_distance_relative", r.max_distance},
                 {"seconds", r.seconds}};
  s.original = std::move(s.in.mesh);
  s.in.mesh = std::move(r.mesh);
  s.in.to_file = std::move(to_file);
  s.in.from_file = std::move(from_file);
  return std::move(r.kept);
}

// The default morph mesh holds the whole overlay of its two inputs: refuse a pair it would not fit (an
// input error: those inputs, these options). It is checked before the work on the inputs' sizes, and
// again, with --presimplify, on the sizes of the simplified inputs that are overlaid (nothing is written
// yet either way). simplify_on_sphere holds its input as an overlay of itself, the size of the input.
void check_memory(const Side& src, const Side& tgt, int64_t vs, int64_t fs, int64_t vt, int64_t ft, bool simplified,
                  double limit_gb) {
  const TwoEndedEstimate e = estimate_two_ended(vs, fs, vt, ft);
  if (limit_gb <= 0 || e.bytes <= limit_gb * 1e9) return;
  std::vector<char> msg(512 + src.path.size() + tgt.path.size());  // room for both paths, whatever they are
  std::snprintf(msg.data(), msg.size(),
                "%s -> %s: the default morph mesh (--topology metamesh) would need about %.1f GB for these "
                "inputs (%s%lld + %lld vertices, an overlay of about %.1fM vertices), over --memory-limit %g GB: "
                "simplify the inputs (metamorph simplify --vertices N), use --topology pseudo (less memory, "
                "but its faces fold at the source end), or raise --memory-limit",
                src.path.c_str(), tgt.path.c_str(), e.bytes / 1e9, simplified ? "simplified on their spheres to " : "",
                static_cast<long long>(vs), static_cast<long long>(vt), static_cast<double>(e.overlay_vertices) / 1e6,
                limit_gb);
  throw InputError(msg.data());
}

void check_memory(const Side& src, const Side& tgt, double presimplify, double limit_gb) {
  const int64_t vs = src.in.mesh.num_vertices(), vt = tgt.in.mesh.num_vertices();
  if (presimplify > 0) {  // the two inputs simplified side by side, then an overlay of at most their size
    const double bytes = 2200.0 * static_cast<double>(vs + vt);
    if (limit_gb <= 0 || bytes <= limit_gb * 1e9) return;
  }
  check_memory(src, tgt, vs, src.in.mesh.num_faces(), vt, tgt.in.mesh.num_faces(), false, limit_gb);
}

// The two-ended simplification of the overlay (engine/metamesh/simplify_two_ended.hpp). Its exact
// intersection check runs per collapse only at an end whose input intersects itself; a clean end is
// checked afterwards, whole (engine/check/surface_defects.hpp), and if the morph mesh intersects itself
// there, the simplification runs again from the overlay with that end checked per collapse too. Either way
// a clean input gives a morph mesh without self-intersections at its end, decided exactly.
nlohmann::json simplify_overlay(Overlay& o, const TriMesh& source, const TriMesh& target,
                                const std::vector<FeaturePair>& pairs, TwoEndedOptions two, const Exec& exec) {
  for (const FeaturePair& p : pairs) two.pinned.push_back(p.source);  // overlay vertex = source vertex
  const TriMesh* input[2] = {&source, &target};
  for (int e = 0; e < 2; ++e) two.check_intersections[e] = count_self_intersections(input[e]->V, input[e]->F, exec) > 0;
  const Overlay whole = two.check_intersections[0] && two.check_intersections[1] ? Overlay{} : o;
  int runs = 0;
  for (;;) {
    ++runs;
    nlohmann::json r = simplify_two_ended(o, two, exec);
    bool again = false;
    for (int e = 0; e < 2; ++e)
      if (!two.check_intersections[e] && count_self_intersections(e ? o.target_pos : o.source_pos, o.F, exec) > 0)
        two.check_intersections[e] = again = true;
    if (!again) {
      r["runs"] = runs;
      r["checked_per_collapse"] = {{"source", two.check_intersections[0]}, {"target", two.check_intersections[1]}};
      return r;
    }
    o = whole;
  }
}

// The feature points' vertices on one side (0: source, 1: target).
std::vector<int32_t> feature_vertices(const std::vector<FeaturePair>& pairs, int side) {
  std::vector<int32_t> v;
  for (const FeaturePair& p : pairs) v.push_back(side ? p.target : p.source);
  return v;
}

nlohmann::json presimplification_json(const SphereSimplified& s) {
  nlohmann::json j = s.report;
  j["input_self_intersections"] = s.input_self_intersections;
  j["checked_per_collapse"] = s.checked_per_collapse;
  j["checked_near_only"] = s.checked_near_only;
  j["runs"] = s.runs;
  return j;
}

// The default morph mesh from the inputs simplified on their spheres (MorphOptions::presimplify): their
// overlay, simplified with every removed input vertex carried as a point, so that the tolerance still
// bounds every input vertex.
Overlay presimplified_morph_mesh(MorphComputation& c, const MorphOptions& opt, const Exec& exec) {
  const Side &src = c.src, &tgt = c.tgt;
  SphereSimplified simple[2];
  const double tol = opt.presimplify * opt.two_ended.tolerance;
  mm::parallel_invoke(
      exec, [&] { simple[0] = simplify_on_sphere(src.in.mesh, src.sphere.S, tol, feature_vertices(c.pairs, 0), exec); },
      [&] { simple[1] = simplify_on_sphere(tgt.in.mesh, tgt.sphere.S, tol, feature_vertices(c.pairs, 1), exec); });
  check_memory(src, tgt, simple[0].mesh.num_vertices(), simple[0].mesh.num_faces(), simple[1].mesh.num_vertices(),
               simple[1].mesh.num_faces(), true, opt.memory_limit_gb);
  Overlay o = build_overlay(simple[0].mesh, simple[0].S, simple[1].mesh, simple[1].S, exec);
  validate(o, exec);
  for (int e = 0; e < 2; ++e) c.input_intersections[e] = simple[e].input_self_intersections;
  c.metamesh_report = {{"presimplification", {{"source", presimplification_json(simple[0])},
                                               {"target", presimplification_json(simple[1])}}},
                       {"overlay", o.report}};
  TwoEndedOptions two = opt.two_ended;
  two.points = removed_points(simple[0], src.in.mesh, src.sphere.S, simple[1], true, exec);
  two.points.reserve(two.points.size() + simple[1].kept.size() - simple[1].input.size());  // before `more`
  const std::vector<TwoEndedPoint> more = removed_points(simple[1], tgt.in.mesh, tgt.sphere.S, simple[0], false, exec);
  two.points.insert(two.points.end(), more.begin(), more.end());
  std::vector<FeaturePair> pairs = c.pairs;  // in the simplified inputs' numbering (features are kept)
  for (FeaturePair& p : pairs) p.source = simple[0].kept[p.source], p.target = simple[1].kept[p.target];
  c.metamesh_report["simplification"] = simplify_overlay(o, simple[0].mesh, simple[1].mesh, pairs, std::move(two), exec);
  validate(o, exec);
  return o;
}

}  // namespace

// The pose path of the morph: the PCA poses of both inputs, the feature points in input coordinates.
PosePath pose_path(const MorphComputation& c, Interpolation mode, const Exec& exec) {
  std::vector<Vec3> a, b;
  for (const FeaturePair& p : c.pairs) {
    a.push_back(c.src.in.mesh.V[p.source]);
    b.push_back(c.tgt.in.mesh.V[p.target]);
  }
  const PosePath pca = make_pose_path(c.src.pose, c.tgt.pose, a, b);
  if (a.size() >= 3 || mode == Interpolation::Linear) return pca;
  // Of the PCA frames' rotation and the correspondence's, the one whose frames at t = 1/4, 1/2 and 3/4
  // have fewer self-intersecting face pairs (ties: the PCA frames').
  const PosePath fit = fit_common_rotation(pca, c.start.V, c.end, c.start.F);
  auto crossings = [&](const PosePath& p) {
    const FramePath path(c.start.V, c.end, c.start.F, mode, p, exec);
    std::vector<std::vector<Vec3>> X;
    path.frames({0.25, 0.5, 0.75}, X);
    int64_t n = 0;
    for (const std::vector<Vec3>& x : X) n += count_self_intersections(x, c.start.F, exec);
    return n;
  };
  return crossings(fit) < crossings(pca) ? fit : pca;
}

double stage_start_fraction(const std::string& stage) {
  // cow -> horse with 30 frames: read 0.05, sphere 0.66, warp 0.22, metamesh 0.25, error and write 0.6 s.
  static const std::pair<const char*, double> starts[] = {
      {"read", 0.0}, {"sphere", 0.03}, {"warp", 0.4}, {"metamesh", 0.52}, {"error", 0.66}, {"write", 0.66}};
  for (const auto& [name, f] : starts)
    if (stage == name) return f;
  return 0.0;
}

namespace {

MorphComputation compute_in_arena(const std::string& source, const std::string& target, const MorphOptions& opt,
                                  const Exec& exec, const ProgressFn& progress) {
  auto stage = [&](const char* name) {
    if (progress) progress(name);
  };

  MorphComputation c;
  Side &src = c.src, &tgt = c.tgt;
  src.path = source;
  tgt.path = target;
  stage("read");
  Timer t;
  // Both inputs are independent until the warp: the parallel path runs them side by side (and a bad
  // source is reported before a bad target on both paths).
  auto both = [&](auto&& f) { mm::parallel_invoke(exec, [&] { f(src); }, [&] { f(tgt); }); };
  both(load);
  c.t_read = t.seconds();
  if (!opt.features.empty())
    c.pairs = read_features(opt.features, FeatureSide{"source", &src.in.mesh.V, &src.in.from_file},
                            FeatureSide{"target", &tgt.in.mesh.V, &tgt.in.from_file}, c.feature_warnings);
  if (opt.max_input_vertices > 0) {
    t.reset();
    std::vector<int32_t> kept[2];
    mm::parallel_invoke(
        exec, [&] { kept[0] = reduce(src, opt.max_input_vertices, feature_vertices(c.pairs, 0), exec); },
        [&] { kept[1] = reduce(tgt, opt.max_input_vertices, feature_vertices(c.pairs, 1), exec); });
    for (FeaturePair& p : c.pairs) {
      if (!kept[0].empty()) p.source = kept[0][p.source];
      if (!kept[1].empty()) p.target = kept[1][p.target];
    }
    c.t_reduce = t.seconds();
  }
  if (opt.topology == Topology::Metamesh) check_memory(src, tgt, opt.presimplify, opt.memory_limit_gb);

  stage("sphere");
  t.reset();
  both([&](Side& s) { parameterize(s, opt.sphere, exec); });
  c.t_sphere = t.seconds();

  if (opt.keep_unwarped) both([](Side& s) { s.unwarped = s.sphere.S; });
  stage("warp");
  t.reset();
  c.warp = warp_embeddings(src.sphere.S, src.in.mesh.F, tgt.sphere.S, tgt.in.mesh.F, c.pairs, opt.warp, exec);
  // Only a side whose warp went vertex by vertex or held vertices back has crushed faces to relax.
  both([&](Side& s) {
    const bool is_src = &s == &src;
    const MeshWarpReport& w = is_src ? c.warp.source : c.warp.target;
    if (w.vertex_steps == 0 && w.repaired_steps == 0) return;
    (is_src ? c.relax_moves_src : c.relax_moves_tgt) = relax_pinned(
        s.sphere.S, s.in.mesh.V, s.in.mesh.F, feature_vertices(c.pairs, is_src ? 0 : 1), opt.warp_relax_sweeps, exec);
  });
  c.t_warp = t.seconds();
  c.warped_src = validate_sphere_embedding(src.sphere.S, src.in.mesh.F, exec);
  c.warped_tgt = validate_sphere_embedding(tgt.sphere.S, tgt.in.mesh.F, exec);
  if (!c.warped_src.ok() || !c.warped_tgt.ok())
    throw InternalError("warped embedding invalid: source " + c.warped_src.summary() + "; target " +
                c.warped_tgt.summary());
  for (const FeaturePair& p : c.pairs)
    c.residual = std::max(c.residual, (src.sphere.S[p.source] - tgt.sphere.S[p.target]).norm());

  stage("metamesh");
  t.reset();
  if (opt.topology == Topology::Metamesh || opt.topology == Topology::Overlay) {
    Overlay o;
    if (opt.topology == Topology::Metamesh && opt.presimplify > 0) {
      o = presimplified_morph_mesh(c, opt, exec);
    } else {
      o = build_overlay(src.in.mesh, src.sphere.S, tgt.in.mesh, tgt.sphere.S, exec);
      validate(o, exec);
      c.metamesh_report = {{"overlay", o.report}};
      if (opt.topology == Topology::Metamesh) {
        c.metamesh_report["simplification"] = simplify_overlay(o, src.in.mesh, tgt.in.mesh, c.pairs, opt.two_ended, exec);
        validate(o, exec);
      }
    }
    c.start.F = std::move(o.F);
    c.start.V = std::move(o.source_pos);
    c.end = std::move(o.target_pos);
  } else if (opt.topology == Topology::Pseudo) {
    Metamesh m = build_metamesh(src.in.mesh, src.sphere.S, tgt.in.mesh, tgt.sphere.S, opt.metamesh, exec);
    c.metamesh_report = m.report;
    c.start.F = std::move(m.F);
    c.start.V = std::move(m.source_pos);
    c.end = std::move(m.target_pos);
  } else if (opt.topology == Topology::Source) {
    c.start = src.in.mesh;
    c.end = map_to_surface(src.sphere.S, tgt.sphere.S, tgt.in.mesh, exec);
  } else {
    c.start.F = tgt.in.mesh.F;
    c.start.V = map_to_surface(tgt.sphere.S, src.sphere.S, src.in.mesh, exec);
    c.end = tgt.in.mesh.V;
  }
  c.t_meta = t.seconds();
  return c;
}

nlohmann::json morph_in_arena(const std::string& source, const std::string& target, const MorphOptions& opt,
                              const Exec& exec, const std::filesystem::path& out_dir, const ProgressFn& progress,
                              const ComputedFn& computed) {
  auto stage = [&](const char* name) {
    if (progress) progress(name);
  };
  Timer total, t;
  if (opt.frames < 0) throw OptionError("--frames must be >= 0");
  if (opt.glb.enabled && ((opt.glb.keys != 0 && opt.glb.keys < 2) || !(opt.glb.duration > 0)))
    throw OptionError("--glb-keys must be 0 (auto) or >= 2, and --duration > 0");
  StagingDir out(out_dir);  // first: an output folder that cannot be written fails before the work
  MorphComputation c = compute_in_arena(source, target, opt, exec, progress);
  if (computed) computed(c);
  const Side &src = c.src, &tgt = c.tgt;
  const TriMesh& start = c.start;
  const std::vector<Vec3>& end = c.end;

  // The approximation errors (a report figure) and the files are independent: the parallel path computes
  // them side by side (mm::parallel_invoke; the writing is bound by the file system).
  nlohmann::json errors = nlohmann::json::object();
  // The frames' path, set up once (the rigid path's factorization) for the frames, the glb and the defects.
  Timer tp;
  const FramePath path(start.V, end, start.F, opt.interpolation, pose_path(c, opt.interpolation, exec), exec,
                       opt.untangle);
  const double t_path = tp.seconds();
  const nlohmann::json rigid_report = path.rigid() ? path.rigid()->report().to_json() : nlohmann::json(nullptr);
  const nlohmann::json untangle_report =
      path.untangle() ? path.untangle()->report().to_json() : nlohmann::json(nullptr);
  double t_error = 0.0, t_write = 0.0;
  nlohmann::json glb;  // null when --no-glb
  auto measure = [&] {
    if (opt.error_samples <= 0) return;
    Timer te;
    HausdorffOptions h;
    h.samples = opt.error_samples;
    // The morph mesh's vertices lie on the input surface by construction (eq. (6) at t = 0, the target's
    // vertices and edge midpoints at t = 1; mapped vertices for the other topologies): only its area
    // samples can find a gap.
    h.b_on_a = true;
    const TriMesh end_mesh{end, start.F};
    // Both sides, relative to the input's bbox diagonal: input -> morph mesh (a cut tip shows here) and
    // morph mesh -> input (a face bridging a gap), with the point where each is worst.
    // The end that is the input's own surface by construction (t = 1 of the metamesh; the input itself for
    // the source and target topologies) is checked with a tenth of the samples; the approximated end
    // gets them all.
    auto sides = [&](const TriMesh& input, const TriMesh& mesh, const char* name, bool exact, bool reduced) {
      nlohmann::json side = nlohmann::json::object();
      HausdorffOptions ho = h;
      ho.b_on_a = !reduced;  // a reduced input's morph vertices lie on the reduced surface only
      if (exact) {  // the input's vertices are the mesh's own too: only area samples are measured
        ho.samples = std::max<int64_t>(1, h.samples / 10);
        ho.a_on_b = true;
      }
      const HausdorffDistance d = hausdorff(input, mesh, ho, exec);
      const double diag = bbox_diagonal(input.V);
      auto at = [](const Vec3& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); };
      side[std::string(name) + "_hausdorff_relative"] = d.max / diag;
      side[std::string(name) + "_sides"] = {{"input_to_morph", d.a_to_b.max / diag},
                                            {"input_to_morph_worst_at", at(d.a_to_b.worst)},
                                            {"morph_to_input", d.b_to_a.max / diag},
                                            {"morph_to_input_worst_at", at(d.b_to_a.worst)},
                                            {"mean", d.mean / diag},
                                            {"samples", ho.samples}};
      return side;
    };
    // A reduced input is approximated at its end whatever the topology.
    const bool source_exact =
        (opt.topology == Topology::Source || opt.topology == Topology::Overlay) && src.original.V.empty();
    const bool target_exact = (opt.topology == Topology::Target || opt.topology == Topology::Overlay ||
                               opt.topology == Topology::Pseudo) &&
                              tgt.original.V.empty();
    // The two sides side by side: their serial parts (BVH and KD-tree builds) overlap.
    nlohmann::json source_errors, target_errors;
    mm::parallel_invoke(
        exec, [&] { source_errors = sides(src.input_mesh(), start, "source", source_exact, !src.original.V.empty()); },
        [&] { target_errors = sides(tgt.input_mesh(), end_mesh, "target", target_exact, !tgt.original.V.empty()); });
    errors.update(source_errors);
    errors.update(target_errors);
    t_error = te.seconds();
  };
  auto write = [&] {
    Timer tw;
    write_mesh((out.path() / "meta_source.obj").string(), start);
    write_mesh((out.path() / "meta_target.obj").string(), TriMesh{end, start.F});
    write_mesh((out.path() / "sphere_source.obj").string(), sphere_in_file_order(src));
    write_mesh((out.path() / "sphere_target.obj").string(), sphere_in_file_order(tgt));
    if (opt.frames > 0) write_frames(out.path() / "frames", path, start.F, opt.frames, opt.frame_precision, exec);
    if (opt.glb.enabled) {
      const PositionsAt at = [&](double t, std::vector<Vec3>& V) { path.frame(t, V); };
      glb = write_glb((out.path() / "morph.glb").string(), start.F, at,
                      opt.interpolation == Interpolation::Linear, opt.glb, exec).to_json();
    }
    t_write = tw.seconds();
  };
  // The surface defects of the inputs and of the morph mesh at five times, positions as in the frames.
  nlohmann::json defects;
  double t_defects = 0.0;
  auto measure_defects = [&] {
    Timer td;
    // The inputs' own counts: those of the files' meshes (the presimplification counted the reduced ones).
    defects = morph_defects_json(src.input_mesh(), tgt.input_mesh(), start.F,
                                 [&](double t, std::vector<Vec3>& V) { path.frame(t, V); }, exec,
                                 {src.original.V.empty() ? c.input_intersections[0] : -1,
                                  tgt.original.V.empty() ? c.input_intersections[1] : -1});
    t_defects = td.seconds();
  };
  if (opt.error_samples > 0) stage("error");
  stage("write");
  mm::parallel_invoke(exec, [&] { measure(); measure_defects(); }, write);

  nlohmann::json report = {
      {"source", side_json(src)},
      {"target", side_json(tgt)},
      {"options",
       {{"features", opt.features},
        {"frames", opt.frames},
        {"topology", to_string(opt.topology)},
        {"interpolation", to_string(opt.interpolation)},
        {"frame_precision", opt.frame_precision == Precision::Single ? "single" : "double"},
        {"max_input_vertices", opt.max_input_vertices},
        {"glb", {{"enabled", opt.glb.enabled}, {"keys", opt.glb.keys}, {"key_error", opt.glb.key_error},
                 {"duration", opt.glb.duration},
                 {"compression", to_string(opt.glb.compression)}}},
        {"serial", exec.serial},
        {"threads", exec.threads}}},
      {"features", {{"pairs", c.pairs.size()}, {"warnings", c.feature_warnings}, {"max_residual", c.residual}}},
      {"warp", c.warp.to_json()},
      {"warp_relax", {{"sweeps", opt.warp_relax_sweeps}, {"moves_source", c.relax_moves_src},
                      {"moves_target", c.relax_moves_tgt}}},
      {"warped_validity",
       {{"source", c.warped_src.summary()}, {"target", c.warped_tgt.summary()}}},
      {"morph",
       {{"topology", to_string(opt.topology)},
        {"vertices", start.num_vertices()},
        {"faces", start.num_faces()},
        {"source_plus_target_vertices", src.in.mesh.num_vertices() + tgt.in.mesh.num_vertices()}}},
      {"metamesh", c.metamesh_report},
      {"approximation_error", errors},
      {"rigid_interpolation", rigid_report},
      {"untangle", untangle_report},
      {"surface_defects", defects},
      {"glb", glb},
      {"seconds",
       {{"read", c.t_read},
        {"reduce", c.t_reduce},
        {"sphere", c.t_sphere},
        {"warp", c.t_warp},
        {"metamesh", c.t_meta},
        {"error", t_error},
        {"defects", t_defects},
        {"write", t_write},
        {"frame_setup", t_path},
        {"total", total.seconds()}}}};
  write_file((out.path() / "report.json").string(), report.dump(2) + "\n");
  out.commit();
  return report;
}

}  // namespace

MorphComputation compute_morph(const std::string& source, const std::string& target, const MorphOptions& opt,
                               const Exec& exec, const ProgressFn& progress) {
  return with_threads(exec, [&] { return compute_in_arena(source, target, opt, exec, progress); });
}

nlohmann::json morph_files(const std::string& source, const std::string& target, const MorphOptions& opt,
                           const Exec& exec, const std::filesystem::path& out_dir, const ProgressFn& progress,
                           const ComputedFn& computed) {
  return with_threads(exec, [&] { return morph_in_arena(source, target, opt, exec, out_dir, progress, computed); });
}

}  // namespace mm
