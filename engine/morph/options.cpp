// The morph's named options (engine/morph/morph.hpp, frame_path.hpp): topology, interpolation and frame
// precision from and to their command-line and manifest names.
#include "engine/core/error.hpp"
#include "engine/morph/morph.hpp"

namespace mm {

Topology parse_topology(const std::string& s) {
  if (s == "metamesh") return Topology::Metamesh;
  if (s == "overlay") return Topology::Overlay;
  if (s == "pseudo") return Topology::Pseudo;
  if (s == "source") return Topology::Source;
  if (s == "target") return Topology::Target;
  throw OptionError("unknown topology '" + s + "' (metamesh, overlay, pseudo, source or target)");
}

Precision parse_precision(const std::string& s) {
  if (s == "single") return Precision::Single;
  if (s == "double") return Precision::Double;
  throw OptionError("unknown precision '" + s + "' (single or double)");
}

Interpolation parse_interpolation(const std::string& s) {
  if (s == "rigid") return Interpolation::Rigid;
  if (s == "pose") return Interpolation::Pose;
  if (s == "linear") return Interpolation::Linear;
  throw OptionError("unknown interpolation '" + s + "' (rigid, pose or linear)");
}

const char* to_string(Interpolation i) {
  switch (i) {
    case Interpolation::Rigid: return "rigid";
    case Interpolation::Pose: return "pose";
    case Interpolation::Linear: return "linear";
  }
  return "?";
}

const char* to_string(Topology t) {
  switch (t) {
    case Topology::Metamesh: return "metamesh";
    case Topology::Overlay: return "overlay";
    case Topology::Pseudo: return "pseudo";
    case Topology::Source: return "source";
    case Topology::Target: return "target";
  }
  return "?";
}

}  // namespace mm
