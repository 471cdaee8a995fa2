// The walk of one arc through a spherical triangulation (kernels/arc_trace.hpp), written once for both
// paths of trace_arcs: emit(code) receives the events in order.
#pragma once
#include <string>

#include "engine/core/error.hpp"
#include "kernels/arc_trace.hpp"
#include "kernels/predicates.hpp"

namespace mm {

// Sides are orient_sphere(u, v, x): +1 when x lies left of the arc u -> v seen from outside, -1 right,
// 0 on its great circle. A face (CCW) is left through the edge a -> b with side(a) < 0 < side(b), or
// through a vertex on the circle whose predecessor lies right and successor left; around a vertex x the
// arc continues into the face (x, y, z) with side(y) < 0 < side(z), or along the edge x -> z when
// side(y) < 0 = side(z).
template <class Emit>
int64_t walk_arc(const ArcMesh& M, const Vec3& u, const Vec3& v, const Where& wu, const Where& wv, Emit&& emit) {
  const std::vector<Vec3>& S = *M.S;
  const std::vector<Tri>& F = *M.F;
  auto side = [&](int32_t x) { return orient_sphere(u, v, S[x]); };
  // v lies in the closed face f.
  auto holds_v = [&](int32_t f) {
    switch (wv.kind) {
      case Where::Face: return wv.id == f;
      case Where::Edge: return wv.id / 3 == f || M.twin[wv.id] / 3 == f;
      case Where::Vertex: return F[f][0] == wv.id || F[f][1] == wv.id || F[f][2] == wv.id;
    }
    return false;
  };
  auto v_on_edge = [&](int32_t e) { return wv.kind == Where::Edge && M.edge[wv.id] == e; };
  auto v_at = [&](int32_t x) { return wv.kind == Where::Vertex && wv.id == x; };
  int64_t n = 0;
  auto put = [&](int32_t c) {
    emit(c);
    ++n;
  };

  bool in_face = true;
  int32_t f = -1, x = -1;
  if (wu.kind == Where::Vertex) {
    in_face = false;
    x = wu.id;
  } else if (wu.kind == Where::Edge) {
    const int32_t h = wu.id, sp = side(M.from(h)), sq = side(M.to(h));
    if (sp == 0 && sq == 0) {  // the arc starts inside the edge and runs along it
      const int32_t dir = side(M.to(ArcMesh::next(h))) > 0 ? h : M.twin[h];
      const int32_t y = M.to(dir);
      if (v_on_edge(M.edge[h]) || v_at(y)) return n;
      put(2 * y + 1);
      in_face = false;
      x = y;
    } else {
      f = sp > 0 ? h / 3 : M.twin[h] / 3;
    }
  } else {
    f = wu.id;
  }

  const int64_t budget = 2 * static_cast<int64_t>(F.size()) + 16;
  for (int64_t step = 0; step < budget; ++step) {
    if (in_face) {
      if (holds_v(f)) return n;
      const Tri& t = F[f];
      const int s[3] = {side(t[0]), side(t[1]), side(t[2])};
      int32_t next_f = -1;
      for (int k = 0; k < 3 && next_f < 0; ++k) {
        const int b = k == 2 ? 0 : k + 1, p = k == 0 ? 2 : k - 1;
        if (s[k] < 0 && s[b] > 0) {
          const int32_t h = 3 * f + k;
          put(2 * M.edge[h]);
          next_f = M.twin[h] / 3;
        } else if (s[k] == 0 && s[p] < 0 && s[b] > 0) {
          x = t[k];
          put(2 * x + 1);
          in_face = false;
          next_f = f;
        }
      }
      if (next_f < 0) break;
      f = next_f;
      continue;
    }
    const int32_t h0 = M.out[x];
    int32_t h = h0;
    bool moved = false;
    do {
      const int32_t y = M.to(h), z = M.to(ArcMesh::next(h));
      const int sy = side(y);
      if (sy < 0) {
        const int sz = side(z);
        if (sz > 0) {
          f = h / 3;
          in_face = true;
          moved = true;
        } else if (sz == 0) {  // along the edge x -> z
          if (v_on_edge(M.edge[ArcMesh::prev(h)]) || v_at(z)) return n;
          put(2 * z + 1);
          x = z;
          moved = true;
        }
      }
      h = M.ccw(h);
    } while (!moved && h != h0);
    if (!moved) break;
  }
  throw Error("trace_arc: the walk did not reach the arc's end (invalid spherical triangulation)");
}

}  // namespace mm
