// Beyond the paper, its future work (a) carried on: the in-between frames freed, by local smoothing, of
// most self-intersections that the interpolation (engine/morph/rigid_path.hpp) still makes. Where the
// rigid path intersects itself, the faces involved are at creases that fold over a neighbour, or where two
// parts come too close; a few steps of Laplacian smoothing over them and a ring around them (Taubin 1995,
// "A signal processing approach to fair surface design": the umbrella operator, here with lambda = 1/2
// and no inflation step) move them apart.
//
// The correction is one fixed linear operator P, the same at every time, so that the frames stay a
// continuous function of t: P is a sequence of rounds, each kIterations Jacobi steps x <- x / 2 + (mean
// of the neighbours) / 2 on its own vertex set (every other vertex held). A frame X(t) becomes
// X(t) + s(t) (P X(t) - X(t)), where s(t) = h(min(t, 1 - t) / tau), h(x) = x^2 (3 - 2x) up to x = 1 and 1
// beyond, tau = kTau = 1/16: s vanishes at both ends with its derivative, so t = 0 and t = 1 are the ends
// bit for bit and the animation eases in and out of the correction.
//
// Construction, decided by exact counts (engine/check/surface_defects.hpp): at the 11 sample times 1/32,
// 1/16, k/8 (k = 1 .. 7), 15/16 and 31/32 (which include the 9-frame times and the report's 1/4, 1/2,
// 3/4), the face pairs that intersect in the corrected frame are counted, but not those with a face that
// intersects at the nearer end (the inputs' own intersections, in pieces, which stay). While some are left, a round is added: the corners of those faces at all sample
// times, grown by 1 + r / 3 rings in round r. It stops when none is left, after kMaxRounds, or when
// kPatience rounds in a row have not lowered the count, and keeps the rounds up to the lowest count (no
// round at all when none lowers it). So at the sample times the correction never adds an intersection,
// and between them it is the same smoothing, eased. A round moves only its own vertices, so after the
// first count only the pairs of the faces it moved are counted again (the same pairs as a whole count).
// It does not depend on the thread count.
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

struct UntangleReport {
  bool skipped = false;             // more than Untangle::kMaxFaces faces: no correction
  int32_t rounds = 0;               // kept
  int64_t vertices = 0;             // smoothed by some kept round (the union of their vertex sets)
  int64_t pairs_before = 0;         // new intersecting pairs summed over the sample times, uncorrected
  int64_t pairs_after = 0;          // the same with the correction
  double seconds = 0.0;
  nlohmann::json to_json() const;
};

class Untangle {
 public:
  // The frames of one pass at the sample times: out[k] = X(t[k]) (any frame, as long as the same t gives
  // the same positions when apply() is later called with them).
  using Frames = std::function<void(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out)>;

  // P0, P1: the positions at t = 0 and 1 in the frame that `frames` gives; F: the faces.
  Untangle(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
           const Frames& frames, const Exec& exec);

  // X += s(t) (P X - X): only the smoothed vertices move; nothing at t <= 0 or t >= 1.
  void apply(double t, std::vector<Vec3>& X) const;

  const UntangleReport& report() const { return report_; }

  static constexpr int32_t kIterations = 10, kMaxRounds = 12, kPatience = 3;
  static constexpr double kTau = 0.0625;
  // Above this many faces the construction's exact counts (11 sample times, up to 13 times each) would
  // cost more than the rest of the morph, and the correction is skipped.
  static constexpr size_t kMaxFaces = 100000;

 private:
  // The union of the rounds' vertices (sorted) and, per union vertex, its neighbours: a local index
  // (>= 0) or -1 - (a vertex outside the union, which never moves).
  std::vector<int32_t> verts_, nbr_offset_, nbr_;
  std::vector<std::vector<int32_t>> rounds_;  // local indices
  UntangleReport report_;

  void smooth(const std::vector<Vec3>& X, std::vector<Vec3>& local) const;  // local = (P X) on verts_
  void set_rounds(const std::vector<std::vector<int32_t>>& rounds, const std::vector<std::vector<int32_t>>& ring);
};

}  // namespace mm
