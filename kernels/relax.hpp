// Sphere relaxation (supports paper 3.3.3: counters the geometric shrinking of long split sequences and
// lowers distortion). Each vertex moves toward its target (RelaxTarget: the area-share position or the
// ring centroid; full step, then halved up to max_halvings times) and a move is kept only when every
// incident face stays strictly positive under the exact orient_sphere, which keeps a valid embedding
// valid (same argument as the vertex split, see kernels/split.cpp), and no face becomes a sliver. Vertices are processed colour class by colour class (deterministic greedy
// colouring: no two neighbours share a class), Jacobi within a class, so the serial reference and the
// TBB path give bitwise the same result.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/core/parallel.hpp"
#include "kernels/split_mesh.hpp"

namespace mm {

// CCW one-rings of the vertices to relax (CSR over rows; nbr holds vertex ids), grouped by colour.
struct RelaxGraph {
  std::vector<int32_t> verts;         // vertex id of each row
  std::vector<int32_t> offset, nbr;   // ring of row i: nbr[offset[i] .. offset[i+1])
  std::vector<int32_t> order;         // rows sorted by colour (stable)
  std::vector<int32_t> class_offset;  // colour c: order[class_offset[c] .. class_offset[c+1])
};

// Runs body(lo, hi) on the ranges of g.order of each colour class in turn: serially, or split over TBB
// tasks within a class (rows of one class are pairwise non-adjacent, so moves that read only their ring
// give the same result either way). A class of fewer than kMinParallelClass rows runs in one call on
// the parallel path too: a TBB loop over it costs more than it saves (the horse's 85-vertex level,
// 1,000 sweeps of 6 classes of about 15 rows, took 0.056 s in TBB loops against 0.047 s serially). The
// warp's relaxation runs on this; relax_sphere has its own schedule (relax.cpp), which divides small
// classes too.
constexpr int32_t kMinParallelClass = 256;
template <class Body>
void for_each_color_class(const RelaxGraph& g, const Exec& exec, Body&& body) {
  auto classes = [&] {
    for (size_t c = 0; c + 1 < g.class_offset.size(); ++c) {
      const int32_t lo = g.class_offset[c], hi = g.class_offset[c + 1];
      if (hi - lo < kMinParallelClass)
        body(lo, hi);
      else
        mm::for_range(exec, lo, hi, 64, body);
    }
  };
  if (exec.serial)
    classes();
  else
    with_threads(exec, classes);  // one arena for all the classes
}

// Colours the rows greedily in row order (smallest colour unused by already coloured neighbours).
// `row_of` is scratch of size >= max vertex id + 1.
void color_relax_graph(RelaxGraph& g, std::vector<int32_t>& row_of);

// The graph of the vertices in m (those with an outgoing halfedge), in vertex order, coloured. `row_of`
// is scratch of size >= the vertex slots. The rings are gathered under exec (the same graph either way).
void relax_graph(const SplitMesh& m, RelaxGraph& g, std::vector<int32_t>& row_of, const Exec& exec = {});

enum class RelaxTarget {
  Uniform,  // centroid of the ring
  Area      // share of the star's area per face proportional to its 3D area (least squares, see .cpp)
};

struct RelaxParams {
  int32_t sweeps = 3;
  RelaxTarget target = RelaxTarget::Uniform;
  const std::vector<Vec3>* V3 = nullptr;  // 3D positions (required by RelaxTarget::Area)
  double area_regularization = 0.1;        // RelaxTarget::Area: pull toward the ring centroid
  int32_t max_halvings = 10;               // step halvings before a move is given up
};

// Runs the sweeps over g; returns the number of accepted moves. S must be a valid embedding on g. The
// parallel path cuts each class into chunks that the threads claim in order, class after class, without
// a TBB loop per class (relax.cpp): a small level's thousand sweeps divide too.
int64_t relax_sphere(std::vector<Vec3>& S, const RelaxGraph& g, const RelaxParams& p, const Exec& exec);

// One move of vertex v with ring ring[0..d) (serial use, e.g. local repair). Returns true if it moved.
bool relax_vertex(std::vector<Vec3>& S, int32_t v, const int32_t* ring, int32_t d, const RelaxParams& p);

}  // namespace mm
