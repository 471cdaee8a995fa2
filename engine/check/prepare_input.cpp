// Morph-input preparation: validation by analyze_mesh (same sentences as `metamorph info`), then
// compaction of unreferenced vertices and the inside-out flip. See prepare_input.hpp for the invariant.
#include "engine/check/prepare_input.hpp"

#include <utility>

#include "engine/check/analyze.hpp"
#include "engine/core/error.hpp"

namespace mm {

MorphInput prepare_input(TriMesh raw, const std::string& name) {
  const MeshStats s = analyze_mesh(raw);
  if (!s.problems.empty()) throw InputError(name + ": " + s.problems.front());

  MorphInput in;
  in.name = name;
  const int32_t n = raw.num_vertices();
  in.from_file.assign(n, -1);
  for (const Tri& t : raw.F)
    for (int32_t v : t) in.from_file[v] = 0;
  in.to_file.reserve(n - s.unreferenced_vertices);
  for (int32_t v = 0; v < n; ++v)
    if (in.from_file[v] == 0) {
      in.from_file[v] = static_cast<int32_t>(in.to_file.size());
      in.to_file.push_back(v);
    }
  for (const std::string& note : s.notes) in.warnings.push_back(name + ": " + note);

  in.mesh.V.reserve(in.to_file.size());
  for (int32_t v : in.to_file) in.mesh.V.push_back(raw.V[v]);
  in.mesh.F = std::move(raw.F);
  const bool flip = s.volume < 0;
  for (Tri& t : in.mesh.F) {
    t = {in.from_file[t[0]], in.from_file[t[1]], in.from_file[t[2]]};
    if (flip) std::swap(t[1], t[2]);
  }
  return in;
}

}  // namespace mm
