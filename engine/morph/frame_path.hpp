// The morph mesh's positions at any time t in [0, 1], for the chosen interpolation, after a one-time
// set-up (the rigid path's factorization): what the OBJ frames are written from, and what key frames
// of other formats can be sampled from.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/morph/pose_path.hpp"
#include "engine/morph/rigid_path.hpp"
#include "engine/morph/untangle.hpp"

namespace mm {

// rigid: as-rigid-as-possible interpolation of the shapes in the common frame
// (engine/morph/rigid_path.hpp) while the frame moves along the pose path; pose: eq. (7) in the common
// frame, with the same pose path (engine/morph/pose_path.hpp; the default); linear: eq. (7) in the inputs' own
// coordinates.
enum class Interpolation { Rigid, Pose, Linear };

Interpolation parse_interpolation(const std::string& s);  // throws mm::OptionError (engine/morph/options.cpp)
const char* to_string(Interpolation i);

class FramePath {
 public:
  // P0: positions at t = 0 (source coordinates); P1: at t = 1 (target coordinates); faces F. P0 and P1
  // are referenced and must outlive the path. `exec` runs the set-up. untangle (rigid only): the rigid
  // frames corrected where they intersect themselves (engine/morph/untangle.hpp), in the common frame.
  FramePath(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
            Interpolation mode, const PosePath& pose, const Exec& exec, bool untangle = false);

  // Positions at time t, P0 and P1 bitwise at t = 0 and t = 1; out is resized. const and thread-safe.
  void frame(double t, std::vector<Vec3>& out) const;
  // out[k] = frame(t[k]) bit for bit; for the rigid path, one pass over the factor for all of them.
  void frames(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const;

  const RigidPath* rigid() const { return rigid_.get(); }  // null unless the mode is rigid
  const Untangle* untangle() const { return untangle_.get(); }  // null unless rigid with untangle

 private:
  const std::vector<Vec3>& P0_;
  const std::vector<Vec3>& P1_;
  Interpolation mode_;
  PosePath pose_;
  std::unique_ptr<RigidPath> rigid_;
  std::unique_ptr<Untangle> untangle_;
};

// The frames i = 0 .. frames - 1 at t = i / (frames - 1) (one frame: t = 0), each handed to
// sink(i, positions) once, in batches of up to 8 (the rigid path reads its nodes once per batch). The
// serial path computes the batches in order and calls sink in frame order; the parallel path spreads
// them over the threads, calling sink from the workers, in no set order. The positions are the same bits
// either way.
void sample_frames(const FramePath& path, int32_t frames, const Exec& exec,
                   const std::function<void(int32_t, const std::vector<Vec3>&)>& sink);

}  // namespace mm
