// Capsule sweep: a circular tube of constant radius along a space curve, closed by two hemispherical caps
// (a "UV sphere" stretched along the curve). Frames are rotation-minimizing (double reflection, Wang,
// Juettler, Zheng & Liu 2008).
// Invariant: the mesh is a closed genus-0 triangulation by construction (rings of equal size, a pole fan
// at each end), oriented outward; it is embedded when the curve's radius of curvature exceeds the tube
// radius and distinct parts of the curve stay more than two radii apart (the callers' curves do).
#pragma once
#include <functional>

#include "engine/core/mesh.hpp"

namespace mm {

// curve(s) for arc length s in [0, length] (unit speed). `around` vertices per ring; rings are spaced
// about one around-step apart along the curve; each cap gets max(2, around / 4) rings.
TriMesh sweep_capsule(const std::function<Vec3(double)>& curve, double length, double radius, int around);

}  // namespace mm
