// Paper 3.4 (preparation of the warp): rigid alignment of the source sphere onto the target sphere by
// the feature pairs. Kabsch: the rotation R (det +1) minimizing sum_i |R s_i - t_i|^2 over the feature
// sphere points, from the SVD of sum_i t_i s_i^T. No translation: both spheres are centred at the origin.
//
// Invariant: the embedding stays valid. R is applied to every vertex followed by snap_to_sphere and the
// result re-validated with the exact predicates; if rounding breaks validity the rotation is not applied.
// With fewer than 2 pairs the rotation is undetermined and the step is skipped: the sphere stage
// already maps both models in their PCA frames, which aligns them roughly.
#pragma once
#include <string>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/warp/features.hpp"

namespace mm {

// Rotation R (det +1) minimizing sum_i |R from_i - to_i|^2; identity for empty input.
Eigen::Matrix3d kabsch_rotation(const std::vector<Vec3>& from, const std::vector<Vec3>& to);

struct AlignReport {
  bool applied = false;
  std::string note;                                    // why not applied, when !applied
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double angle = 0.0;                                  // rotation angle, radians
  double rms_before = 0.0, rms_after = 0.0;            // RMS chord distance of the feature pairs
};

// Rotates S_src (valid embedding with faces F_src) to best match the pairs' points on S_tgt.
AlignReport align_embeddings(std::vector<Vec3>& S_src, const std::vector<Tri>& F_src,
                             const std::vector<Vec3>& S_tgt, const std::vector<FeaturePair>& pairs,
                             const Exec& exec = {});

}  // namespace mm
