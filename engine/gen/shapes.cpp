// Shape registry: the names of the generated test shapes and a by-name builder for the CLI.
// Invariant: every name maps to exactly one generator; res 0 picks that generator's default.
#include "engine/gen/shapes.hpp"

#include "engine/core/error.hpp"

namespace mm {

const std::vector<std::string>& shape_names() {
  static const std::vector<std::string> names = {"icosphere", "u-capsule", "spiral", "hand",
                                                 "octopus",   "spikes",    "plate"};
  return names;
}

TriMesh make_shape(const std::string& name, int res) {
  auto pick = [res](int fallback) { return res == 0 ? fallback : res; };
  if (name == "icosphere") return make_icosphere(pick(4));
  if (name == "u-capsule") return make_u_capsule(pick(24));
  if (name == "spiral") return make_spiral_tube(pick(16));
  if (name == "hand") return make_hand(pick(96));
  if (name == "octopus") return make_octopus(pick(128));
  if (name == "spikes") return make_spiky_blob(pick(96));
  if (name == "plate") return make_thin_plate(pick(32));
  std::string list;
  for (const std::string& n : shape_names()) {
    if (!list.empty()) list += ", ";
    list += n;
  }
  throw OptionError("unknown shape '" + name + "' (known: " + list + ")");
}

}  // namespace mm
