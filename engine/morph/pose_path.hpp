// Paper 3.6 with the pose factored out. Eq. (7) interpolates positions linearly; when source and target
// stand in different poses (position, size, orientation), doing so in the inputs' own coordinates makes
// the shapes shrink and swing through each other. The pose path interpolates the shapes linearly (eq. 7)
// in one common normalized frame (the PCA frames of 3.1, the source's turned onto the target's by the
// least-squares rotation of the 3D feature points when there are at least 3 pairs, or of the whole morph
// mesh's correspondence: fit_common_rotation), and moves that frame
// from the source's pose to the target's: centre linearly, scale geometrically, rotation by slerp.
// t = 0 and t = 1 give the source and target positions bitwise.
#pragma once
#include <vector>

#include "engine/core/mesh.hpp"
#include "engine/simplify/normalize.hpp"

namespace mm {

struct PosePath {
  PoseTransform src, tgt;
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();  // source normalized frame -> common frame

  // Where the common frame stands at time t: a common-frame point x is at M x / s + c.
  struct Placement {
    Eigen::Matrix3d M;
    double s;
    Vec3 c;
    Vec3 place(const Vec3& x) const { return M * x / s + c; }
  };
  Placement placement(double t) const;
  // A source point (source coordinates) and a target point (target coordinates) in the common frame.
  Vec3 common_source(const Vec3& p) const { return Q * src.apply(p); }
  Vec3 common_target(const Vec3& p) const { return tgt.apply(p); }

  // Positions at time t of the morph from P0 (source coordinates) to P1 (target coordinates).
  void frame(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, double t, std::vector<Vec3>& out) const;
};

// src_points / tgt_points: corresponding feature positions in the inputs' own coordinates (may be empty).
PosePath make_pose_path(const PoseTransform& src, const PoseTransform& tgt, const std::vector<Vec3>& src_points,
                        const std::vector<Vec3>& tgt_points);

// p with Q the least-squares rotation from the source's normalized frame onto the target's of the morph
// mesh's two ends P0 (source coordinates) and P1 (target coordinates), faces F: Kabsch's over all the
// vertices, each weighted by the areas around it at both ends, both ends centred on their weighted
// centroids. p unchanged if the mesh has no area.
PosePath fit_common_rotation(PosePath p, const std::vector<Vec3>& P0, const std::vector<Vec3>& P1,
                             const std::vector<Tri>& F);

}  // namespace mm
