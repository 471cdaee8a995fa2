// Morton order of query directions for kernels/locate.hpp: a stable LSD radix sort (three 10-bit
// passes over a 30-bit Morton code of the cube-map point q / max|q_k|). Each pass is split into fixed
// chunks of the input: per-chunk digit counts, one exclusive prefix over (digit, chunk), then each chunk
// scatters its own elements. The chunks are the same for both paths (serial: one loop; parallel:
// mm::parallel_for), and a stable sort has one result, so the order never depends on the thread count.
// Buffers are thread_local and reused across calls (first touch of fresh memory is the slow part).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/parallel.hpp"
#include "kernels/locate.hpp"

namespace mm {

namespace {

constexpr int kBits = 10;
constexpr uint32_t kDigits = 1u << kBits;
constexpr size_t kChunk = 1 << 16;

uint32_t morton_key(const Vec3& q) {
  const Vec3 c = q / q.cwiseAbs().maxCoeff();  // on the cube [-1, 1]^3
  uint32_t code = 0;
  for (int k = 0; k < 3; ++k) {
    const auto cell = static_cast<uint32_t>(std::clamp((c[k] + 1.0) * 0.5 * kDigits, 0.0, kDigits - 1.0));
    for (int bit = 0; bit < kBits; ++bit) code |= ((cell >> bit) & 1u) << (3 * bit + k);
  }
  return code;
}

// body(chunk) for every chunk in [0, chunks), in one loop or in parallel.
template <class Body>
void for_chunks(size_t chunks, const Exec& exec, const Body& body) {
  mm::for_range(chunks == 1 ? Exec{true, 1} : exec, size_t{0}, chunks, 1, [&](size_t lo, size_t hi) {
    for (size_t c = lo; c < hi; ++c) body(c);
  });
}

}  // namespace

void coherent_order(const std::vector<Vec3>& queries, std::vector<uint32_t>& order, const Exec& exec) {
  const size_t n = queries.size();
  const size_t chunks = std::max<size_t>(1, (n + kChunk - 1) / kChunk);
  // The calling thread's buffers, named by reference: a thread_local named inside the chunk bodies
  // would be each worker's own.
  thread_local std::vector<uint32_t> key_buf, key2_buf, order2_buf, count_buf;
  std::vector<uint32_t>&key = key_buf, &key2 = key2_buf, &order2 = order2_buf, &count = count_buf;
  key.resize(n);
  key2.resize(n);
  order2.resize(n);
  order.resize(n);
  count.resize(chunks * kDigits);
  auto chunk_end = [&](size_t c) { return std::min(n, (c + 1) * kChunk); };
  for_chunks(chunks, exec, [&](size_t c) {
    for (size_t i = c * kChunk; i < chunk_end(c); ++i) {
      key[i] = morton_key(queries[i]);
      order[i] = static_cast<uint32_t>(i);
    }
  });
  for (int pass = 0; pass < 3; ++pass) {
    const int shift = pass * kBits;
    auto digit = [shift](uint32_t k) { return (k >> shift) & (kDigits - 1); };
    for_chunks(chunks, exec, [&](size_t c) {
      uint32_t* cnt = count.data() + c * kDigits;
      std::fill(cnt, cnt + kDigits, 0u);
      for (size_t i = c * kChunk; i < chunk_end(c); ++i) ++cnt[digit(key[i])];
    });
    uint32_t sum = 0;  // exclusive prefix, digit-major: chunk c's digit-d slots follow chunk c-1's
    for (uint32_t d = 0; d < kDigits; ++d)
      for (size_t c = 0; c < chunks; ++c) {
        uint32_t& x = count[c * kDigits + d];
        const uint32_t here = x;
        x = sum;
        sum += here;
      }
    for_chunks(chunks, exec, [&](size_t c) {
      uint32_t* slot = count.data() + c * kDigits;
      for (size_t i = c * kChunk; i < chunk_end(c); ++i) {
        const uint32_t s = slot[digit(key[i])]++;
        key2[s] = key[i];
        order2[s] = order[i];
      }
    });
    key.swap(key2);
    order.swap(order2);
  }
}

}  // namespace mm
