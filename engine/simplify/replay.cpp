// Paper 3.3.3 (vertex splits as inverse collapses, Hoppe 1996): replaying a CollapseRecord backwards on the
// coarse faces, and compacting a simplification result.
// Invariant: after undoing collapses [stop_at, size) the face set equals, as a set of oriented triangles
// up to rotation, the face set the simplifier had before collapse stop_at.
#include <string>
#include <unordered_map>

#include "engine/core/error.hpp"
#include "engine/simplify/simplify.hpp"

namespace mm {
namespace {

uint64_t key(int32_t a, int32_t b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

}  // namespace

std::vector<Tri> replay_splits(const SimplifyResult& s, size_t stop_at) {
  const CollapseRecord& rec = s.record;
  if (stop_at > rec.size()) throw InternalError("replay_splits: stop_at is past the end of the record");
  std::vector<Tri> F = s.F;
  F.reserve(F.size() + 2 * (rec.size() - stop_at));
  // Directed edge a -> b to the face holding it.
  std::unordered_map<uint64_t, int32_t> edge_face;
  edge_face.reserve(3 * F.capacity());
  auto link = [&](int32_t f) {
    for (int i = 0; i < 3; ++i) edge_face[key(F[f][i], F[f][(i + 1) % 3])] = f;
  };
  for (int32_t f = 0; f < static_cast<int32_t>(F.size()); ++f) link(f);
  for (size_t i = rec.size(); i-- > stop_at;) {
    const int32_t r = rec.removed[i], k = rec.kept[i];
    const int32_t* y = rec.ring.data() + rec.ring_offset[i];  // y[0] = k, y[1..j]
    const int32_t j = rec.ring_offset[i + 1] - rec.ring_offset[i] - 1;
    for (int32_t m = 1; m < j; ++m) {
      const auto it = edge_face.find(key(y[m], y[m + 1]));
      if (it == edge_face.end())
        throw InternalError("replay_splits: faces do not match the record at collapse " + std::to_string(i));
      Tri& t = F[it->second];
      edge_face.erase(key(k, y[m]));
      edge_face.erase(key(y[m + 1], k));
      for (int c = 0; c < 3; ++c)
        if (t[c] == k) t[c] = r;
      edge_face[key(r, y[m])] = it->second;
      edge_face[key(y[m + 1], r)] = it->second;
    }
    F.push_back({r, k, y[1]});
    link(static_cast<int32_t>(F.size()) - 1);
    F.push_back({r, y[j], k});
    link(static_cast<int32_t>(F.size()) - 1);
  }
  return F;
}

TriMesh compact(const SimplifyResult& s, std::vector<int32_t>& coarse_to_input) {
  std::vector<int32_t> index(s.V.size(), -1);
  coarse_to_input.clear();
  TriMesh m;
  for (size_t v = 0; v < s.V.size(); ++v)
    if (s.alive[v]) {
      index[v] = static_cast<int32_t>(m.V.size());
      coarse_to_input.push_back(static_cast<int32_t>(v));
      m.V.push_back(s.V[v]);
    }
  m.F.reserve(s.F.size());
  for (const Tri& t : s.F) m.F.push_back({index[t[0]], index[t[1]], index[t[2]]});
  return m;
}

}  // namespace mm
