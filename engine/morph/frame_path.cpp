#include "engine/morph/frame_path.hpp"

#include <tbb/task_arena.h>

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "engine/morph/interpolate.hpp"

namespace mm {

FramePath::FramePath(const std::vector<Vec3>& P0, const std::vector<Vec3>& P1, const std::vector<Tri>& F,
                     Interpolation mode, const PosePath& pose, const Exec& exec, bool untangle)
    : P0_(P0), P1_(P1), mode_(mode), pose_(pose) {
  if (mode != Interpolation::Rigid) return;
  std::vector<Vec3> C0(P0.size()), C1(P1.size());
  mm::for_range(exec, size_t(0), P0.size(), 4096, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      C0[i] = pose.common_source(P0[i]);
      C1[i] = pose.common_target(P1[i]);
    }
  });
  rigid_ = std::make_unique<RigidPath>(C0, C1, F, exec);
  if (untangle)
    untangle_ = std::make_unique<Untangle>(
        C0, C1, F, [&](const std::vector<double>& t, std::vector<std::vector<Vec3>>& X) { rigid_->frames(t, X); },
        exec);
}

void FramePath::frame(double t, std::vector<Vec3>& out) const {
  std::vector<std::vector<Vec3>> one(1);
  one[0].swap(out);
  frames({t}, one);
  out.swap(one[0]);
}

void FramePath::frames(const std::vector<double>& t, std::vector<std::vector<Vec3>>& out) const {
  out.resize(t.size());
  if (mode_ == Interpolation::Linear) {
    for (size_t k = 0; k < t.size(); ++k) interpolate(P0_, P1_, t[k], out[k]);
  } else if (mode_ == Interpolation::Pose) {
    for (size_t k = 0; k < t.size(); ++k) pose_.frame(P0_, P1_, t[k], out[k]);
  } else {
    rigid_->frames(t, out);  // common frame; the ends are P0 and P1 in that frame
    for (size_t k = 0; k < t.size(); ++k) {
      if (t[k] == 0.0) {
        out[k] = P0_;
      } else if (t[k] == 1.0) {
        out[k] = P1_;
      } else {
        if (untangle_) untangle_->apply(t[k], out[k]);
        const PosePath::Placement at = pose_.placement(t[k]);
        for (Vec3& x : out[k]) x = at.place(x);
      }
    }
  }
}

void sample_frames(const FramePath& path, int32_t frames, const Exec& exec,
                   const std::function<void(int32_t, const std::vector<Vec3>&)>& sink) {
  auto batch = [&](int32_t lo, int32_t hi, std::vector<std::vector<Vec3>>& V) {
    std::vector<double> t;
    for (int32_t i = lo; i < hi; ++i) t.push_back(frames == 1 ? 0.0 : double(i) / double(frames - 1));
    path.frames(t, V);
    for (int32_t i = lo; i < hi; ++i) sink(i, V[i - lo]);
  };
  // Batches of frames: the rigid path reads its nodes once per batch.
  const int32_t lanes = exec.serial ? 1 : tbb::this_task_arena::max_concurrency();
  const int32_t size = std::clamp<int32_t>(frames / (2 * lanes), 1, 8);
  const int32_t batches = (frames + size - 1) / size;
  if (exec.serial) {
    std::vector<std::vector<Vec3>> V;
    for (int32_t b = 0; b < batches; ++b) batch(b * size, std::min(frames, (b + 1) * size), V);
    return;
  }
  mm::parallel_for(tbb::blocked_range<int32_t>(0, batches, 1), [&](const tbb::blocked_range<int32_t>& r) {
    thread_local std::vector<std::vector<Vec3>> V;  // reused from batch to batch
    for (int32_t b = r.begin(); b < r.end(); ++b) batch(b * size, std::min(frames, (b + 1) * size), V);
  });
}

}  // namespace mm
