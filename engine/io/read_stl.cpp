// STL reader (reference: the 3D Systems StereoLithography format, ascii and binary). Binary is detected by
// content: the size is exactly 84 + 50 * count, or the file is not text starting with "solid".
// Invariant: corners with identical positions (+0 and -0 equal) are welded into one vertex, numbered in
// first-seen order, so the result does not depend on anything but the file.
#include <string>
#include <vector>

#include "engine/io/parse_util.hpp"
#include "engine/io/readers.hpp"

namespace mm::io {

namespace {

// Open-addressing hash of positions to vertex indices (linear probing, load <= 1/2).
class Welder {
 public:
  explicit Welder(TriMesh& m, size_t expected) : m_(m) { rehash(expected * 2 + 16); }

  int32_t add(double x, double y, double z) {
    x += 0.0, y += 0.0, z += 0.0;  // -0 -> +0
    const uint64_t h = hash(x, y, z);
    for (size_t s = h & mask_;; s = (s + 1) & mask_) {
      const int32_t i = slots_[s];
      if (i < 0) {
        slots_[s] = static_cast<int32_t>(m_.V.size());
        m_.V.emplace_back(x, y, z);
        if (m_.V.size() * 2 > slots_.size()) rehash(slots_.size() * 2);
        return static_cast<int32_t>(m_.V.size() - 1);
      }
      if (same(m_.V[i], x, y, z)) return i;
    }
  }

 private:
  static uint64_t bits(double d) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    return u;
  }
  static bool same(const Vec3& v, double x, double y, double z) {
    return bits(v[0]) == bits(x) && bits(v[1]) == bits(y) && bits(v[2]) == bits(z);
  }
  static uint64_t hash(double x, double y, double z) {
    uint64_t h = bits(x) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 29) ^ bits(y)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 31) ^ bits(z)) * 0x94D049BB133111EBull;
    return h ^ (h >> 32);
  }
  void rehash(size_t want) {
    size_t n = 1;
    while (n < want) n *= 2;
    slots_.assign(n, -1);
    mask_ = n - 1;
    for (size_t i = 0; i < m_.V.size(); ++i) {
      const Vec3& v = m_.V[i];
      size_t s = hash(v[0], v[1], v[2]) & mask_;
      while (slots_[s] >= 0) s = (s + 1) & mask_;
      slots_[s] = static_cast<int32_t>(i);
    }
  }

  TriMesh& m_;
  std::vector<int32_t> slots_;
  size_t mask_ = 0;
};

TriMesh parse_binary(std::string_view data, const std::string& name) {
  if (data.size() < 84) fail_at_byte(name, data.size(), "file ends inside the 84-byte binary STL header");
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  const uint32_t n = load<uint32_t>(p + 80, false);
  const uint64_t need = 84 + 50 * static_cast<uint64_t>(n);
  if (need > data.size()) {
    if (n > (data.size() - 84) / 50 + 1)
      fail_at_byte(
          name, 80,
          "triangle count " + std::to_string(n) + " cannot fit in " + std::to_string(data.size()) + " bytes");
    fail_at_byte(
        name, data.size(),
        "file ends inside triangle " + std::to_string((data.size() - 84) / 50) + " of " + std::to_string(n));
  }
  if (n > INT32_MAX / 3) fail_at_byte(name, 80, "too many triangles for 32-bit indices");
  TriMesh m;
  m.F.resize(n);
  m.V.reserve(n / 2 + 3);
  Welder weld(m, n / 2 + 3);
  for (uint32_t f = 0; f < n; ++f) {
    const unsigned char* q = p + 84 + 50 * static_cast<size_t>(f) + 12;
    for (int c = 0; c < 3; ++c, q += 12)
      m.F[f][c] = weld.add(load<float>(q, false), load<float>(q + 4, false), load<float>(q + 8, false));
  }
  return m;
}

TriMesh parse_ascii(std::string_view data, const std::string& name) {
  Text t(data, name);
  TriMesh m;
  Welder weld(m, data.size() / 500 + 16);
  m.F.reserve(data.size() / 250);
  auto expect = [&](std::string_view key) {
    t.skip_space_and_comments();
    if (t.p == t.end) t.fail("file ends where '" + std::string(key) + "' was expected");
    const std::string_view w = t.word();
    if (!equals_lower(w, key))
      t.fail("expected '" + std::string(key) + "', found '" + std::string(w.substr(0, 40)) + "'");
  };
  int64_t facet = 0;
  expect("solid");
  t.next_line();  // the solid's name
  for (;;) {
    t.skip_space_and_comments();
    if (t.p == t.end) t.fail("file ends without 'endsolid'");
    const std::string_view w = t.word();
    if (equals_lower(w, "endsolid")) {
      t.next_line();
      t.skip_space_and_comments();
      if (t.p == t.end) break;
      expect("solid");  // another solid follows
      t.next_line();
      continue;
    }
    if (!equals_lower(w, "facet"))
      t.fail("expected 'facet' or 'endsolid', found '" + std::string(w.substr(0, 40)) + "'");
    t.next_line();  // the normal is ignored
    expect("outer");
    expect("loop");
    int32_t c[3];
    int n = 0;
    for (;;) {
      t.skip_space_and_comments();
      if (t.p == t.end) t.fail("file ends inside facet " + std::to_string(facet));
      const std::string_view k = t.word();
      if (equals_lower(k, "endloop")) break;
      if (!equals_lower(k, "vertex"))
        t.fail("expected 'vertex' or 'endloop', found '" + std::string(k.substr(0, 40)) + "'");
      const double x = t.number("x coordinate"), y = t.number("y coordinate"), z = t.number("z coordinate");
      const int32_t v = weld.add(x, y, z);
      if (n < 2) {
        c[n++] = v;
        continue;
      }
      m.F.push_back({c[0], c[1], v});
      c[1] = v;
      ++n;
    }
    if (n < 3) t.fail("facet " + std::to_string(facet) + " has " + std::to_string(n) + " vertices (needs 3)");
    expect("endfacet");
    ++facet;
  }
  return m;
}

// Starts with "solid" and its first kilobyte is text (binary counts and floats hold control bytes).
bool looks_ascii(std::string_view data, const std::string& name) {
  Text t(data, name);
  t.skip_space_and_comments();
  if (!equals_lower(t.word(), "solid")) return false;
  for (size_t i = 0; i < data.size() && i < 1024; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c < 32 && !is_space(static_cast<char>(c))) return false;
  }
  return true;
}

}  // namespace

TriMesh parse_stl(std::string_view data, const std::string& name) {
  if (data.size() >= 84) {
    const uint32_t n = load<uint32_t>(reinterpret_cast<const unsigned char*>(data.data()) + 80, false);
    if (84 + 50 * static_cast<uint64_t>(n) == data.size()) return parse_binary(data, name);
  }
  return looks_ascii(data, name) ? parse_ascii(data, name) : parse_binary(data, name);
}

}  // namespace mm::io
