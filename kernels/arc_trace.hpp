// Tracing great-circle arcs through a spherical triangulation: the hot loop of the exact overlay of two
// spherical embeddings (the supermesh of Kanai, Suzuki and Kimura 1998, "Three-dimensional geometric
// metamorphosis based on harmonic maps", and of Alexa 2000, "Merging polyhedral shapes with scattered
// features"; engine/metamesh/overlay.hpp).
//
// Every decision is an exact orientation predicate on input points (kernels/predicates.hpp): which side
// of the arc's great circle a vertex lies on, and whether the arc's end lies in a closed face. So the
// degenerate configurations are decided, never guessed: an arc through a vertex, an arc running along an
// edge, an endpoint on an edge or at a vertex.
//
// A trace of the arc u -> v (both points of the other embedding) starts where u lies and walks forward:
// out of a face through the edge whose ends lie right then left of the arc, or through a vertex on it;
// out of a vertex into the face (or along the edge) that the arc's direction points into. It stops where
// v lies. It reports the events strictly between u and v, in order: "crosses edge e" and "passes through
// vertex x". Invariant: the trace is a function of its inputs (no tolerance, no schedule), so both paths
// of trace_arcs give bitwise equal results.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"

namespace mm {

// A valid spherical triangulation (validate_sphere_embedding) with its halfedges and edges. Halfedge
// h = 3f + i runs from F[f][i] to F[f][(i+1)%3].
struct ArcMesh {
  const std::vector<Vec3>* S = nullptr;
  const std::vector<Tri>* F = nullptr;
  std::vector<int32_t> twin;                // per halfedge
  std::vector<int32_t> out;                 // one outgoing halfedge per vertex
  std::vector<int32_t> edge;                // edge id per halfedge (both halfedges of an edge share it)
  std::vector<std::array<int32_t, 2>> ends;  // per edge: its vertices, ends[e][0] < ends[e][1]

  int32_t from(int32_t h) const { return (*F)[h / 3][h % 3]; }
  int32_t to(int32_t h) const { return (*F)[h / 3][h % 3 == 2 ? 0 : h % 3 + 1]; }
  static int32_t next(int32_t h) { return h % 3 == 2 ? h - 2 : h + 1; }
  static int32_t prev(int32_t h) { return h % 3 == 0 ? h + 2 : h - 1; }
  int32_t ccw(int32_t h) const { return twin[prev(h)]; }  // next outgoing halfedge around from(h)
  int32_t num_edges() const { return static_cast<int32_t>(ends.size()); }
};

// S, F: a closed, consistently oriented triangulation (the caller validates the embedding). Keeps
// pointers to S and F.
ArcMesh make_arc_mesh(const std::vector<Vec3>& S, const std::vector<Tri>& F);

// Where a point lies in the triangulation: inside face `id`, inside the edge of halfedge `id`, or at
// vertex `id` (the point is that vertex's direction exactly).
struct Where {
  enum Kind : int8_t { Face, Edge, Vertex };
  Kind kind = Face;
  int32_t id = -1;
};

// The exact place of direction q, given a face whose closure contains q (SphereLocator's answer).
Where classify(const ArcMesh& M, const Vec3& q, int32_t face);

// Events of arc i: code[offset[i] .. offset[i+1]), each 2 e (crosses edge e) or 2 x + 1 (passes
// through vertex x), in order from the arc's start.
struct ArcEvents {
  std::vector<int64_t> offset;
  std::vector<int32_t> code;
};

// Traces the arcs P[arcs[i][0]] -> P[arcs[i][1]] through M; where[k] is where P[k] lies in M (classify).
// Throws mm::Error if a walk does not end (an invalid triangulation). The parallel path traces the arcs
// on TBB, twice (counting, then writing at the prefix sums), with the same result as the serial loop.
void trace_arcs(const ArcMesh& M, const std::vector<Vec3>& P, const std::vector<std::array<int32_t, 2>>& arcs,
                const std::vector<Where>& where, ArcEvents& out, const Exec& exec);

// The serial reference loop (what trace_arcs runs when exec.serial).
void trace_arcs_serial(const ArcMesh& M, const std::vector<Vec3>& P,
                       const std::vector<std::array<int32_t, 2>>& arcs, const std::vector<Where>& where,
                       ArcEvents& out);

// One arc: appends its events to `code`; returns how many.
int64_t trace_arc(const ArcMesh& M, const Vec3& u, const Vec3& v, const Where& wu, const Where& wv,
                  std::vector<int32_t>* code);

}  // namespace mm
