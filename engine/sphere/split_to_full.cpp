// Paper 3.3.3: the vertex split replay and the relaxation of its levels (see split_to_full.hpp).
#include "engine/sphere/split_to_full.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "engine/core/parallel.hpp"
#include "engine/core/timer.hpp"
#include "kernels/split.hpp"
#include "kernels/split_batch.hpp"
#include "kernels/split_mesh.hpp"

namespace mm {
namespace {

constexpr double kBatchShare = 1.0 / 16;  // a batch takes at most this share of the mesh's vertices
constexpr size_t kMinBatch = 64;

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// Serial relaxation of the vertices within `rings` edges of `seeds` (moves keep the embedding valid).
void relax_around(std::vector<Vec3>& S, const SplitMesh& m, std::vector<int32_t>& verts, int rings, int rounds,
                  std::vector<int32_t>& offset, std::vector<int32_t>& nbr) {
  for (int ring = 0; ring < rings; ++ring) {
    split_mesh_rings(m, verts, offset, nbr);
    for (int32_t v : nbr)
      if (std::find(verts.begin(), verts.end(), v) == verts.end()) verts.push_back(v);
  }
  split_mesh_rings(m, verts, offset, nbr);
  const RelaxParams p;
  for (int round = 0; round < rounds; ++round)
    for (size_t i = 0; i < verts.size(); ++i) relax_vertex(S, verts[i], &nbr[offset[i]], offset[i + 1] - offset[i], p);
}

// Local repair for a split that found no valid position: relax the 2-ring of k, which reshapes the star
// polygon, then place again.
bool repair_and_place(std::vector<Vec3>& S, const SplitMesh& m, int32_t k, const int32_t* y, int32_t j,
                      SplitScratch& scratch, Vec3& r) {
  std::vector<int32_t> verts, offset, nbr;
  // Slivers at k (faces whose angle is below what a representable point can resolve) leave no room:
  // first move k and its neighbours to their best-angled star positions, a few passes.
  for (int pass = 0; pass < 3; ++pass) {
    verts.assign(1, k);
    split_mesh_rings(m, verts, offset, nbr);
    for (int32_t e = offset[0]; e < offset[1]; ++e) verts.push_back(nbr[e]);
    split_mesh_rings(m, verts, offset, nbr);
    for (size_t i = 0; i < verts.size(); ++i) {
      Vec3 x;
      best_star_position(S, verts[i], &nbr[offset[i]], offset[i + 1] - offset[i], scratch, x);
      S[verts[i]] = x;
    }
    if (place_split_vertex(S, k, y, j, scratch, r) != SplitPlacement::None) return true;
  }
  for (int round = 0; round < 20; ++round) {
    verts.assign(1, k);
    relax_around(S, m, verts, 2, 1, offset, nbr);
    if (place_split_vertex(S, k, y, j, scratch, r) != SplitPlacement::None) return true;
  }
  return false;
}

// The buffers of one split (one set per task).
struct SplitBuffers {
  SplitScratch place;
  std::vector<int32_t> local, offset, nbr;
};

// The replay, newest collapse first, with a relaxation of the whole mesh each time the vertex count
// grows by relax_growth (more sweeps on small levels, relax_budget moves per level), and the final one.
class Replay {
 public:
  Replay(const TriMesh& mesh, const SimplifyResult& s, const SphereOptions& opt, const Exec& exec,
         std::vector<Vec3>& S, SphereReport& rep)
      : mesh_(mesh), s_(s), rec_(s.record), opt_(opt), exec_(exec), S_(S), rep_(rep),
        m_(make_split_mesh(s.F, mesh.num_vertices(), mesh.F.size())), row_of_(mesh.num_vertices()) {
    m_.F.resize(mesh.F.size());  // step q's two faces go to slots s.F.size() + 2q, whatever the order
    m_.twin.resize(3 * mesh.F.size());
    rp_.sweeps = opt.relax_sweeps;
    rp_.target = opt.relax_target;
    rp_.V3 = &mesh.V;
    relaxed_at_ = s.vertices;
  }

  std::string run() {
    rep_.splits = rep_.kernel_splits = rep_.bisector_splits = rep_.repaired_splits = 0;
    Timer t;
    if (opt_.relax) level_relax(s_.vertices);
    const std::string failed = exec_.serial ? one_by_one() : in_batches();
    if (!failed.empty()) return failed;
    rep_.t_splits = t.seconds() - relax_seconds_;
    rep_.split_validity = validate_sphere_embedding(S_, mesh_.F, exec_);
    require_valid_sphere(rep_.split_validity, "the vertex splits");
    t.reset();
    if (opt_.relax) {
      relax_graph(m_, g_, row_of_, exec_);
      rp_.sweeps = opt_.relax_iterations;
      rep_.relax_moves += relax_sphere(S_, g_, rp_, exec_);
    }
    rep_.t_relax = relax_seconds_ + t.seconds();
    rep_.validity = validate_sphere_embedding(S_, mesh_.F, exec_);
    require_valid_sphere(rep_.validity, "the relaxation");
    return "";
  }

 private:
  struct Step {
    int32_t r, k, j;
    const int32_t* y;
  };
  Step step(size_t q) const {
    const size_t i = replay_record_index(rec_, q);
    return {rec_.removed[i], rec_.kept[i], rec_.ring_offset[i + 1] - rec_.ring_offset[i] - 1,
            &rec_.ring[rec_.ring_offset[i] + 1]};
  }

  // The serial reference.
  std::string one_by_one() {
    SplitBuffers b;
    for (size_t q = 0; q < rec_.size(); ++q) {
      Vec3 pos = Vec3::Zero();
      const Step st = step(q);
      const SplitPlacement how = place_split_vertex(S_, st.k, st.y, st.j, b.place, pos);
      const std::string failed = apply(q, how, pos, b);
      if (!failed.empty()) return failed;
      after_step(q + 1);
    }
    return "";
  }

  // Batches of commuting steps (kernels/split_batch.hpp) up to the next level relaxation: their
  // placements side by side, then, in batch order, the steps placed on the grid gather into groups
  // applied side by side (each writes its K and reads its footprint only). A step placed off the grid
  // takes the one-by-one path, which moves its footprint reading its 2-ring (a repair reaches
  // further). It runs when it is the first step not done, once the group before it is applied;
  // otherwise it waits: the next batches end before the first waiting step not done, every waiting step
  // remembered (a step that waited behind another, met again by a full batch, cost that batch every
  // placement after it: 3.07M placements for 0.69M splits at 1M vertices unrelaxed). Either way, of the
  // later steps only those whose footprint lies outside the 2-ring of every such step go on: they
  // neither read what it moves (their placements stay current) nor write what it reads. Nothing follows
  // a repair.
  std::string in_batches() {
    const size_t n = rec_.size();
    std::vector<uint8_t> done(n, 0);
    SplitBatchMarks marks, near;
    marks.stamp.assign(m_.out.size(), 0);
    near.stamp.assign(m_.out.size(), 0);
    tbb::enumerable_thread_specific<SplitBuffers> buffers;
    SplitBatch batch;
    std::vector<int32_t> now;
    std::vector<Vec3> pos, pos_now;
    std::vector<SplitPlacement> how;
    size_t first = 0, count = 0, level_end = next_level(0);
    // Steps that wait for the one-by-one path: batches end before the first of them not done (one placed
    // on the grid at last, after a repair moved its star, is done).
    std::vector<size_t> waiting_steps;
    while (first < n) {
      waiting_steps.erase(std::remove_if(waiting_steps.begin(), waiting_steps.end(), [&](size_t q) { return done[q] != 0; }),
                          waiting_steps.end());
      const size_t wait = waiting_steps.empty() ? n : *std::min_element(waiting_steps.begin(), waiting_steps.end());
      const size_t budget = std::max(kMinBatch, static_cast<size_t>(kBatchShare * double(s_.vertices + count)));
      next_split_batch(m_, rec_, done, first, std::min(level_end, std::max(wait, first + 1)), budget, marks, batch, exec_);
      const std::vector<int32_t>& steps = batch.steps;
      pos.resize(steps.size());
      how.resize(steps.size());
      mm::for_range(exec_, size_t{0}, steps.size(), 8, [&](size_t lo, size_t hi) {
        SplitBuffers& b = buffers.local();
        for (size_t x = lo; x < hi; ++x) {
          const Step st = step(steps[x]);
          how[x] = place_split_vertex(S_, st.k, st.y, st.j, b.place, pos[x]);
        }
      });
      now.clear();
      bool off_grid = false, waiting = false;
      near_tick(near);
      for (size_t x = 0; x < steps.size(); ++x) {
        if (how[x] == SplitPlacement::Grid) {
          bool clear = true;
          for (int32_t f = batch.offset[x]; off_grid && clear && f < batch.offset[x + 1]; ++f)
            clear = near.stamp[batch.foot[f]] != near.tick;
          if (clear) now.push_back(steps[x]), pos_now.push_back(pos[x]);
          continue;
        }
        mark_two_ring(step(steps[x]).k, near);
        off_grid = true;
        count += apply_side_by_side(now, pos_now, done, buffers);
        while (first < n && done[first]) ++first;
        if (!waiting && static_cast<size_t>(steps[x]) == first) {
          const std::string failed = apply(first, how[x], pos[x], buffers.local());
          if (!failed.empty()) return failed;
          done[first] = 1;
          ++count, ++rep_.splits;
          while (first < n && done[first]) ++first;
        } else {
          waiting_steps.push_back(steps[x]);
          waiting = true;
        }
        if (how[x] == SplitPlacement::None) break;
      }
      count += apply_side_by_side(now, pos_now, done, buffers);
      while (first < n && done[first]) ++first;
      if (count == level_end && count < n && opt_.relax) {
        level_relax(s_.vertices + static_cast<int64_t>(count));
        level_end = next_level(count);
      }
    }
    return "";
  }

  // The steps `now`, placed on the grid at `at`, side by side; returns their number and empties both.
  size_t apply_side_by_side(std::vector<int32_t>& now, std::vector<Vec3>& at, std::vector<uint8_t>& done,
                            tbb::enumerable_thread_specific<SplitBuffers>& buffers) {
    mm::for_range(exec_, size_t{0}, now.size(), 8, [&](size_t lo, size_t hi) {
      SplitBuffers& b = buffers.local();
      for (size_t x = lo; x < hi; ++x) {
        apply(now[x], SplitPlacement::Grid, at[x], b);
        done[now[x]] = 1;
      }
    });
    const size_t c = now.size();
    rep_.splits += static_cast<int64_t>(c);
    now.clear(), at.clear();
    return c;
  }

  static void near_tick(SplitBatchMarks& near) {
    if (++near.tick == 0) std::fill(near.stamp.begin(), near.stamp.end(), 0u), near.tick = 1;
  }

  // Stamps k, its ring and their rings in the mesh as it is now (near_tick first, once per set).
  void mark_two_ring(int32_t k, SplitBatchMarks& near) const {
    const int32_t h0 = m_.out[k];
    int32_t h = h0;
    do {
      const int32_t v = m_.to(h), g0 = m_.out[v];
      int32_t g = g0;
      do {
        near.stamp[m_.to(g)] = near.tick;
        g = m_.ccw(g);
      } while (g != g0);
      h = m_.ccw(h);
    } while (h != h0);
  }

  // Step q with r's placement: a repair first when there is none, then r inserted; a grid placement
  // moves r and k (split_relax_rounds), a cramped star has its 2-ring relaxed before it cascades. The
  // one-by-one replay also counts the step and relaxes the level when due (after_step).
  std::string apply(size_t q, SplitPlacement how, Vec3 pos, SplitBuffers& b) {
    const Step st = step(q);
    if (how == SplitPlacement::Kernel) ++rep_.kernel_splits;
    if (how == SplitPlacement::Bisector) ++rep_.bisector_splits;
    if (how == SplitPlacement::None) {
      if (!repair_and_place(S_, m_, st.k, st.y, st.j, b.place, pos)) {
        double near = 1e300, far = 0.0;
        for (int32_t a = 0; a < st.j; ++a) {
          near = std::min(near, (S_[st.y[a]] - S_[st.k]).norm());
          far = std::max(far, (S_[st.y[a]] - S_[st.k]).norm());
        }
        return "vertex split " + std::to_string(q + 1) + " of " + std::to_string(rec_.size()) + " (vertex " +
               std::to_string(st.r) + " from " + std::to_string(st.k) + ", ring of " + std::to_string(st.j) +
               ", ring distances " + fmt(near) + " .. " + fmt(far) + "): no valid position, even after local repair";
      }
      ++rep_.repaired_splits;
    }
    S_[st.r] = pos;
    split_vertex(m_, st.r, st.k, st.y, st.j, static_cast<int32_t>(s_.F.size() + 2 * q));
    b.local.assign({st.r, st.k});
    if (how != SplitPlacement::Grid) {
      relax_around(S_, m_, b.local, 1, 3, b.offset, b.nbr);
    } else if (opt_.relax && opt_.split_relax_rounds > 0) {
      split_mesh_rings(m_, b.local, b.offset, b.nbr);
      for (int32_t round = 0; round < opt_.split_relax_rounds; ++round)
        for (int x = 0; x < 2; ++x)
          relax_vertex(S_, b.local[x], &b.nbr[b.offset[x]], b.offset[x + 1] - b.offset[x], rp_);
    }
    return "";
  }

  // After `count` steps one by one: counted, and the level relaxed when due.
  void after_step(size_t count) {
    ++rep_.splits;
    if (opt_.relax && count < rec_.size() && grown(count)) level_relax(s_.vertices + static_cast<int64_t>(count));
  }

  bool grown(size_t count) const {
    return double(s_.vertices + static_cast<int64_t>(count)) >= opt_.relax_growth * double(relaxed_at_);
  }

  // The step count after which the next level relaxation runs (the number of steps when none does).
  size_t next_level(size_t count) const {
    if (!opt_.relax) return rec_.size();
    size_t d = count + 1;
    while (d < rec_.size() && !grown(d)) ++d;
    return std::min(d, rec_.size());
  }

  void level_relax(int64_t alive) {
    Timer tr;
    relax_graph(m_, g_, row_of_, exec_);
    rp_.sweeps = static_cast<int32_t>(std::clamp<int64_t>(opt_.relax_budget / alive, opt_.relax_sweeps, 1000));
    rep_.relax_moves += relax_sphere(S_, g_, rp_, exec_);
    relaxed_at_ = alive;
    relax_seconds_ += tr.seconds();
  }

  const TriMesh& mesh_;
  const SimplifyResult& s_;
  const CollapseRecord& rec_;
  const SphereOptions& opt_;
  const Exec& exec_;
  std::vector<Vec3>& S_;
  SphereReport& rep_;
  SplitMesh m_;
  RelaxGraph g_;
  std::vector<int32_t> row_of_;
  RelaxParams rp_;
  int64_t relaxed_at_ = 0;
  double relax_seconds_ = 0.0;
};

}  // namespace

std::string split_to_full(const TriMesh& mesh, const SimplifyResult& s, const SphereOptions& opt,
                          const Exec& exec, std::vector<Vec3>& S, SphereReport& rep) {
  return Replay(mesh, s, opt, exec, S, rep).run();
}

}  // namespace mm
