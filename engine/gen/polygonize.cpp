// Marching tetrahedra, see polygonize.hpp. Triangles are first emitted as triples of grid-edge keys
// (point index * 7 + edge direction), then keys are sorted and deduplicated into vertices, which welds
// shared crossings exactly and makes the vertex order independent of the emission order.
#include "engine/gen/polygonize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "engine/core/error.hpp"

namespace mm {

namespace {

constexpr int kBlock = 8;
constexpr double kMinT = 0.02;

// Edge direction code of a cube-corner offset mask (bit 0 = x, 1 = y, 2 = z).
constexpr int kDirOfMask[8] = {-1, 0, 1, 3, 2, 4, 5, 6};
constexpr int kMaskOfDir[7] = {1, 2, 4, 3, 5, 6, 7};

// The six Kuhn tetrahedra of the unit cube (corner masks), each positively oriented.
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 5, 1, 7}, {0, 3, 2, 7},
                             {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 6, 4, 7}};
// Outward face opposite tet vertex k, and even completions (a, b, c, d) of a negative pair {a, b}.
constexpr int kOpposite[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
constexpr int kPair[16][4] = {{}, {}, {}, {0, 1, 2, 3}, {}, {0, 2, 3, 1}, {1, 2, 0, 3}, {},
                              {}, {0, 3, 1, 2}, {1, 3, 2, 0}, {}, {2, 3, 0, 1}, {}, {}, {}};

struct Grid {
  Vec3 lo;
  double h;
  int64_t n[3];  // points per axis

  int64_t index(int64_t i, int64_t j, int64_t k) const { return i + n[0] * (j + n[1] * k); }
  Vec3 point(int64_t p) const {
    const int64_t i = p % n[0], j = (p / n[0]) % n[1], k = p / (n[0] * n[1]);
    return lo + h * Vec3(double(i), double(j), double(k));
  }
  int64_t offset(int mask) const { return (mask & 1) + n[0] * (((mask >> 1) & 1) + n[1] * (mask >> 2)); }
};

double crossing(float fa, float fb) {
  return std::clamp(double(fa) / (double(fa) - double(fb)), kMinT, 1.0 - kMinT);
}

}  // namespace

TriMesh polygonize(const Implicit& fn, int res) {
  if (res < 2) throw Error("polygonize: resolution " + std::to_string(res) + " is below 2");
  const Vec3 ext = fn.hi - fn.lo;
  Grid g;
  g.h = ext.maxCoeff() / res;
  g.lo = fn.lo - Vec3::Constant(2.0 * g.h);
  int64_t nb[3];
  for (int a = 0; a < 3; ++a) {
    nb[a] = (static_cast<int64_t>(std::ceil(ext[a] / g.h)) + 4 + kBlock - 1) / kBlock;
    g.n[a] = nb[a] * kBlock + 1;
  }
  std::vector<float> val(g.n[0] * g.n[1] * g.n[2]);

  // Blocks: sign-only fill where the centre value proves there is no crossing, exact values elsewhere.
  const double radius = 0.5 * std::sqrt(3.0) * kBlock * g.h * fn.lipschitz * 1.001;
  std::vector<int64_t> active;
  std::vector<std::array<int64_t, 3>> corner(nb[0] * nb[1] * nb[2]);
  for (int64_t bk = 0; bk < nb[2]; ++bk)
    for (int64_t bj = 0; bj < nb[1]; ++bj)
      for (int64_t bi = 0; bi < nb[0]; ++bi) {
        const int64_t b = bi + nb[0] * (bj + nb[1] * bk);
        corner[b] = {bi * kBlock, bj * kBlock, bk * kBlock};
        const Vec3 c = g.lo + g.h * (Vec3(double(bi), double(bj), double(bk)) * kBlock +
                                     Vec3::Constant(0.5 * kBlock));
        const double fc = fn.value(c);
        if (std::abs(fc) <= radius) {
          active.push_back(b);
          continue;
        }
        const float s = fc > 0 ? 1.0f : -1.0f;
        for (int64_t k = 0; k <= kBlock; ++k)
          for (int64_t j = 0; j <= kBlock; ++j)
            for (int64_t i = 0; i <= kBlock; ++i)
              val[g.index(corner[b][0] + i, corner[b][1] + j, corner[b][2] + k)] = s;
      }
  for (int64_t b : active)
    for (int64_t k = 0; k <= kBlock; ++k)
      for (int64_t j = 0; j <= kBlock; ++j)
        for (int64_t i = 0; i <= kBlock; ++i) {
          const int64_t p = g.index(corner[b][0] + i, corner[b][1] + j, corner[b][2] + k);
          val[p] = static_cast<float>(fn.value(g.point(p)));
        }

  // Tetrahedra of the cells of active blocks -> triangles of edge keys.
  std::vector<std::array<uint64_t, 3>> tris;
  int64_t off[8];
  for (int m = 0; m < 8; ++m) off[m] = g.offset(m);
  float f[8];
  for (int64_t b : active)
    for (int64_t k = 0; k < kBlock; ++k)
      for (int64_t j = 0; j < kBlock; ++j)
        for (int64_t i = 0; i < kBlock; ++i) {
          const int64_t p0 = g.index(corner[b][0] + i, corner[b][1] + j, corner[b][2] + k);
          int neg = 0;
          for (int m = 0; m < 8; ++m) {
            f[m] = val[p0 + off[m]];
            neg += f[m] < 0;
          }
          if (neg == 0 || neg == 8) continue;
          for (const auto& tet : kTets) {
            int mask = 0;
            for (int v = 0; v < 4; ++v) mask |= (f[tet[v]] < 0) << v;
            if (mask == 0 || mask == 15) continue;
            auto key = [&](int u, int v) {  // key of the grid edge between tet vertices u and v
              int a = tet[u], c = tet[v];
              if ((a & c) != a) std::swap(a, c);
              return uint64_t(p0 + off[a]) * 7 + uint64_t(kDirOfMask[a ^ c]);
            };
            const int count = __builtin_popcount(mask);
            if (count == 1 || count == 3) {
              const int kv = __builtin_ctz(count == 1 ? mask : (~mask & 15));
              const int* o = kOpposite[kv];
              if (count == 1)
                tris.push_back({key(kv, o[0]), key(kv, o[1]), key(kv, o[2])});
              else
                tris.push_back({key(kv, o[0]), key(kv, o[2]), key(kv, o[1])});
              continue;
            }
            const int* q = kPair[mask];  // negatives q[0], q[1]; quad ac, ad, bd, bc
            auto at = [&](int u, int v) {  // crossing position in cell units
              const double t = crossing(f[tet[u]], f[tet[v]]);
              std::array<double, 3> x;
              for (int a = 0; a < 3; ++a) x[a] = ((tet[u] >> a) & 1) + t * (((tet[v] >> a) & 1) - ((tet[u] >> a) & 1));
              return x;
            };
            auto dist2 = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
              return (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]);
            };
            const uint64_t ac = key(q[0], q[2]), ad = key(q[0], q[3]);
            const uint64_t bd = key(q[1], q[3]), bc = key(q[1], q[2]);
            if (dist2(at(q[0], q[2]), at(q[1], q[3])) <= dist2(at(q[0], q[3]), at(q[1], q[2]))) {
              tris.push_back({ac, ad, bd});
              tris.push_back({ac, bd, bc});
            } else {
              tris.push_back({ac, ad, bc});
              tris.push_back({ad, bd, bc});
            }
          }
        }

  // Weld: one vertex per distinct edge key.
  std::vector<uint64_t> keys;
  keys.reserve(tris.size() * 3);
  for (const auto& t : tris) keys.insert(keys.end(), t.begin(), t.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  TriMesh mesh;
  mesh.V.resize(keys.size());
  for (size_t v = 0; v < keys.size(); ++v) {
    const int64_t p = int64_t(keys[v] / 7), q = p + g.offset(kMaskOfDir[keys[v] % 7]);
    const Vec3 a = g.point(p), c = g.point(q);
    mesh.V[v] = a + crossing(val[p], val[q]) * (c - a);
  }
  mesh.F.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    for (int c = 0; c < 3; ++c)
      mesh.F[t][c] = static_cast<int32_t>(std::lower_bound(keys.begin(), keys.end(), tris[t][c]) -
                                          keys.begin());
  return mesh;
}

}  // namespace mm
