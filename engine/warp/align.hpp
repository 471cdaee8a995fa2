// Paper 3.4 (preparation of the warp): alignment of the source sphere onto the target sphere by the
// feature pairs. The paper leaves it out; the issue asks for a least-squares rotation (Kabsch: the R with
// det +1 minimizing sum_i |R s_i - t_i|^2, from the SVD of sum_i t_i s_i^T). Beyond that, with at least
// 4 pairs the alignment is conformal: R composed with the Moebius map M_a of the sphere that fixes
// +-a/|a| and expands around a/|a| by (1 + |a|) / (1 - |a|) (the ball automorphism taking a to 0,
// restricted to the sphere), a minimizing sum_i |R M_a(s_i) - t_i|^2 (Nelder-Mead over a, R by Kabsch
// for each a, |a| <= max_moebius). Rotations and M_a together are all orientation-preserving Moebius
// maps: smooth, angle-preserving, no fold. Measured: on cow <-> horse (hooves 0.08 apart on the horse's
// sphere, 0.7-1.2 on the cow's) the fit zooms 1.45x and the warp's work and the metamesh shrink by a third.
//
// Invariant: the embedding stays valid. The map is applied to every vertex followed by snap_to_sphere
// and the result re-validated with the exact predicates; if that fails, the rotation alone is tried,
// then nothing. With fewer than 2 pairs the rotation is undetermined and the step is skipped: the sphere
// stage already maps both models in their PCA frames, which aligns them roughly.
#pragma once
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/warp/features.hpp"

namespace mm {

// Rotation R (det +1) minimizing sum_i |R from_i - to_i|^2; identity for empty input.
Eigen::Matrix3d kabsch_rotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to);

// M_a(x) for a unit vector x and |a| < 1 (see above); M_0 is the identity.
Vec3 moebius_map(const Vec3& a, const Vec3& x);

// The a (|a| <= max_norm) minimizing sum_i |R M_a(from_i) - to_i|^2 with R = Kabsch(M_a(from), to).
Vec3 fit_moebius(const std::vector<Vec3>& from, const std::vector<Vec3>& to, double max_norm);

struct AlignReport {
  bool applied = false;
  std::string note;                                    // why not applied (or only in part)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 moebius = Vec3::Zero();                         // a of the conformal part (0: rotation only)
  double zoom = 1.0;                                   // its expansion (1 + |a|) / (1 - |a|)
  double angle = 0.0;                                  // rotation angle, radians
  double rms_before = 0.0, rms_after = 0.0;            // RMS chord distance of the feature pairs
};

// Maps S_src (valid embedding with faces F_src) to best match the pairs' points on S_tgt: R M_a, or R
// alone when max_moebius is 0 or there are fewer than 4 pairs.
AlignReport align_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src,
                             const std::vector<Vec3>& S_tgt, const std::vector<FeaturePair>& pairs,
                             double max_moebius, const Exec& exec);

}  // namespace mm
