// Paper 3.3.3 support: dynamic halfedge connectivity for the vertex split sequence (see split_mesh.hpp).
#include "kernels/split_mesh.hpp"

#include <cassert>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/core/parallel.hpp"

namespace mm {

SplitMesh make_split_mesh(const std::vector<Tri>& F, int32_t num_vertices, size_t final_faces) {
  const Halfedges he = build_halfedges(F, num_vertices);
  for (size_t h = 0; h < he.twin.size(); ++h)
    if (he.twin[h] < 0) throw Error("split mesh: the coarse mesh is open at halfedge " + std::to_string(h));
  SplitMesh m;
  m.F.reserve(final_faces);
  m.twin.reserve(3 * final_faces);
  m.F = F;
  m.twin = he.twin;
  m.out = he.out;
  return m;
}

void split_vertex(SplitMesh& m, int32_t r, int32_t k, const int32_t* y, int32_t j) {
  const int32_t a = static_cast<int32_t>(m.F.size());
  m.F.resize(m.F.size() + 2);
  m.twin.resize(m.twin.size() + 6);
  split_vertex(m, r, k, y, j, a);
}

void split_vertex(SplitMesh& m, int32_t r, int32_t k, const int32_t* y, int32_t j, int32_t a) {
  assert(a >= 0 && static_cast<size_t>(a) + 2 <= m.F.size() && m.twin.size() == 3 * m.F.size());
  assert(r >= 0 && r < static_cast<int32_t>(m.out.size()) && m.out[r] < 0 && "r must not be in the mesh yet");
  assert(k >= 0 && k < static_cast<int32_t>(m.out.size()) && m.out[k] >= 0 && j >= 2);
  // Halfedge k -> y_1, in face (k, y_1, y_2).
  int32_t h = m.out[k];
  for (int guard = 0; m.to(h) != y[0]; ++guard) {
    h = m.ccw(h);
    if (guard > 1 << 20 || h < 0)
      throw InternalError("vertex split " + std::to_string(r) + ": no edge (" + std::to_string(k) + ", " +
                  std::to_string(y[0]) + ")");
  }
  const int32_t first = h;  // becomes r -> y_1
  int32_t last = h;         // face (k, y_j-1, y_j); its halfedge y_j -> k becomes y_j -> r
  for (int32_t m_ = 0; m_ + 1 < j; ++m_) {
    last = h;
    m.F[h / 3][h % 3] = r;
    h = m.ccw(h);
  }
  const int32_t last_in = SplitMesh::prev(last);  // y_j -> r
  const int32_t out_y1 = m.twin[first];           // y_1 -> k, outside the fan
  const int32_t in_yj = m.twin[last_in];          // k -> y_j, outside the fan

  m.F[a] = {r, k, y[0]};
  m.F[a + 1] = {r, y[j - 1], k};
  const int32_t A = 3 * a, B = 3 * (a + 1);
  // A: r->k, k->y1, y1->r.  B: r->yj, yj->k, k->r.
  m.twin[A + 0] = B + 2;
  m.twin[B + 2] = A + 0;
  m.twin[A + 1] = out_y1;
  m.twin[out_y1] = A + 1;
  m.twin[A + 2] = first;
  m.twin[first] = A + 2;
  m.twin[B + 0] = last_in;
  m.twin[last_in] = B + 0;
  m.twin[B + 1] = in_yj;
  m.twin[in_yj] = B + 1;
  m.out[r] = A + 0;
  m.out[k] = A + 1;
}

void split_mesh_rings(const SplitMesh& m, const std::vector<int32_t>& verts, std::vector<int32_t>& offset,
                      std::vector<int32_t>& nbr) {
  offset.resize(verts.size() + 1);
  offset[0] = 0;
  nbr.clear();
  for (size_t i = 0; i < verts.size(); ++i) {
    const int32_t h0 = m.out[verts[i]];
    int32_t h = h0;
    do {
      nbr.push_back(m.to(h));
      h = m.ccw(h);
    } while (h != h0);
    offset[i + 1] = static_cast<int32_t>(nbr.size());
  }
}

void split_mesh_rings(const SplitMesh& m, const std::vector<int32_t>& verts, std::vector<int32_t>& offset,
                      std::vector<int32_t>& nbr, const Exec& exec) {
  if (exec.serial) return split_mesh_rings(m, verts, offset, nbr);
  const size_t n = verts.size();
  offset.resize(n + 1);
  offset[0] = 0;
  mm::for_range(exec, size_t{0}, n, 4096, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const int32_t h0 = m.out[verts[i]];
      int32_t h = h0, d = 0;
      do {
        ++d;
        h = m.ccw(h);
      } while (h != h0);
      offset[i + 1] = d;
    }
  });
  for (size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  nbr.resize(static_cast<size_t>(offset[n]));
  mm::for_range(exec, size_t{0}, n, 4096, [&](size_t lo, size_t hi) {
    for (size_t i = lo; i < hi; ++i) {
      const int32_t h0 = m.out[verts[i]];
      int32_t h = h0, e = offset[i];
      do {
        nbr[e++] = m.to(h);
        h = m.ccw(h);
      } while (h != h0);
    }
  });
}

}  // namespace mm
