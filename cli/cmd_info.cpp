// metamorph info FILE [--json]: mesh statistics and whether the file is a valid morph input (closed,
// 2-manifold, genus 0, Paper section 1), with every problem found, and the surface defects (folded edges,
// self-intersecting face pairs) when every face indexes finite vertices. Exit status: 0 valid, 2 invalid,
// 1 unreadable (mm::ReadError, mapped by main).
#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "engine/check/analyze.hpp"
#include "engine/check/surface_defects.hpp"
#include "engine/core/mesh.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm::cli {
namespace {

struct InfoArgs {
  std::string file;
  bool json = false;
  Exec exec;
};

using Defects = std::optional<SurfaceDefects>;

nlohmann::json to_json(const std::string& file, const MeshStats& s, const Defects& d) {
  auto vec = [](const Vec3& p) { return nlohmann::json::array({p[0], p[1], p[2]}); };
  auto edge = [](const std::array<int32_t, 2>& e) { return nlohmann::json::array({e[0], e[1]}); };
  nlohmann::json j;
  j["file"] = file;
  j["vertices"] = s.vertices;
  j["faces"] = s.faces;
  j["bbox"] = {{"min", vec(s.bbox_min)}, {"max", vec(s.bbox_max)}, {"diagonal", (s.bbox_max - s.bbox_min).norm()}};
  j["area"] = s.area;
  j["volume"] = s.volume;
  j["components"] = s.components;
  j["edges"] = s.edges;
  j["boundary_edges"] = {{"count", s.boundary_edges}, {"example", edge(s.boundary_example)}};
  j["nonmanifold_edges"] = {{"count", s.nonmanifold_edges}, {"example", edge(s.nonmanifold_example)}};
  j["nonmanifold_vertices"] = {{"count", s.nonmanifold_vertices}, {"example", s.nonmanifold_vertex_example}};
  j["inconsistent_edges"] = {{"count", s.inconsistent_edges}, {"example", edge(s.inconsistent_example)}};
  j["degenerate_faces"] = {{"count", s.degenerate_faces}, {"example", s.degenerate_example}};
  j["nonfinite_vertices"] = {{"count", s.nonfinite_vertices}, {"example", s.nonfinite_example}};
  j["out_of_range_faces"] = {{"count", s.out_of_range_faces}, {"example", s.out_of_range_example}};
  j["unreferenced_vertices"] = s.unreferenced_vertices;
  j["euler_characteristic"] = s.euler;
  j["genus"] = s.genus >= 0 ? nlohmann::json(s.genus) : nlohmann::json(nullptr);
  j["closed_manifold"] = s.closed_manifold;
  j["folded_edges"] = d ? nlohmann::json(d->folded_edges) : nlohmann::json(nullptr);
  j["self_intersecting_pairs"] = d ? nlohmann::json(d->self_intersecting_pairs) : nlohmann::json(nullptr);
  j["valid_morph_input"] = s.valid_morph_input;
  j["problems"] = s.problems;
  j["notes"] = s.notes;
  return j;
}

void print_text(const std::string& file, const MeshStats& s, const Defects& d) {
  std::cout << file << "\n"
            << "  vertices     " << s.vertices << "\n"
            << "  faces        " << s.faces << "\n"
            << "  bbox         (" << s.bbox_min.transpose() << ") .. (" << s.bbox_max.transpose()
            << "), diagonal " << (s.bbox_max - s.bbox_min).norm() << "\n"
            << "  area         " << s.area << "\n"
            << "  volume       " << s.volume << "\n"
            << "  components   " << s.components << "\n"
            << "  edges        " << s.edges << " (" << s.boundary_edges << " boundary, " << s.nonmanifold_edges
            << " non-manifold, " << s.inconsistent_edges << " inconsistently oriented)\n"
            << "  defects      " << s.nonmanifold_vertices << " non-manifold vertices, " << s.degenerate_faces
            << " degenerate faces, " << s.nonfinite_vertices << " non-finite vertices, " << s.out_of_range_faces
            << " faces with an index out of range, " << s.unreferenced_vertices << " unreferenced vertices\n"
            << "  euler        " << s.euler << "\n"
            << "  genus        " << (s.genus >= 0 ? std::to_string(s.genus) : "undefined (not a closed oriented manifold)")
            << "\n"
            << "  surface      ";
  if (d)
    std::cout << d->folded_edges << " folded edges (face normals' dot product below " << kFoldDotThreshold << "), "
              << d->self_intersecting_pairs << " self-intersecting face pairs\n";
  else
    std::cout << "not measured (a face index out of range or a non-finite vertex)\n";
  std::cout << "  manifold     " << (s.closed_manifold ? "closed, 2-manifold, consistently oriented" : "no") << "\n"
            << "  morph input  " << (s.valid_morph_input ? "valid" : "INVALID") << "\n";
  for (const std::string& p : s.problems) std::cout << "  problem: " << p << "\n";
  for (const std::string& n : s.notes) std::cout << "  note: " << n << "\n";
}

int run(const InfoArgs& a) {
  const TriMesh mesh = read_mesh(a.file);
  const MeshStats s = analyze_mesh(mesh);
  Defects d;
  if (s.out_of_range_faces == 0 && s.nonfinite_vertices == 0) d = surface_defects(mesh.V, mesh.F, a.exec);
  if (a.json) std::cout << to_json(a.file, s, d).dump(2) << "\n";
  else print_text(a.file, s, d);
  return s.valid_morph_input ? 0 : 2;
}

Register reg(10, [](CLI::App& app, int* status) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "mesh statistics and morph-input validity (exit 0 valid, 2 invalid)");
  sub->add_option("file", a->file, "mesh file (OBJ, OFF, PLY, STL)")->required();
  sub->add_flag("--json", a->json, "print the statistics as JSON");
  add_exec_options(*sub, a->exec);
  sub->callback([a, status] { *status = run(*a); });
});

}  // namespace
}  // namespace mm::cli
