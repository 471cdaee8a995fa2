// OFF reader (reference: the Geomview OFF file format; ascii, optional C/N/ST prefixes on the keyword).
// Invariant: exactly the header's vertex and face counts are read, one record per line (trailing values
// such as colors are ignored), after the counts were checked against the file size; polygons are
// fan-triangulated (c0, ci, ci+1) and every index is checked against the vertex count.
#include <string>

#include "engine/io/parse_util.hpp"
#include "engine/io/readers.hpp"

namespace mm::io {

TriMesh parse_off(std::string_view data, const std::string& name) {
  Text t(data, name);
  t.skip_space_and_comments();
  const std::string_view key = t.word();
  const bool off_key = key.size() >= 3 && key.substr(key.size() - 3) == "OFF" &&
                       key.find_first_not_of("CNST") == key.size() - 3;
  if (!off_key) t.fail("bad header: expected 'OFF', found '" + std::string(key.substr(0, 40)) + "'");
  t.skip_blanks();
  if (!t.at_eol() && *t.p != '#' && (*t.p < '0' || *t.p > '9'))
    t.fail("bad header: unsupported OFF variant '" + t.token() + "'");
  t.skip_space_and_comments();
  const int64_t nv = t.integer("vertex count");
  const int64_t nf = t.integer("face count");
  t.skip_blanks();
  if (!t.at_eol() && *t.p != '#') t.integer("edge count");
  if (nv < 0 || nf < 0) t.fail("bad header: negative count");
  // Smallest records: "0 0 0\n" (6 bytes) and "3 0 1 2\n" (8 bytes).
  const int64_t left = t.end - t.p;
  if (nv > INT32_MAX || nv > left / 6 || nf > left / 8 || 6 * nv + 8 * nf > left + 1)
    t.fail("bad header: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
           " faces cannot fit in the " + std::to_string(left) + " bytes left");
  TriMesh m;
  m.V.resize(static_cast<size_t>(nv));
  m.F.reserve(static_cast<size_t>(nf));
  t.next_line();
  for (int64_t i = 0; i < nv; ++i) {
    t.skip_space_and_comments();
    if (t.p == t.end)
      t.fail("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    Vec3& v = m.V[static_cast<size_t>(i)];
    v[0] = t.number("x coordinate");
    v[1] = t.number("y coordinate");
    v[2] = t.number("z coordinate");
    t.next_line();
  }
  for (int64_t f = 0; f < nf; ++f) {
    t.skip_space_and_comments();
    if (t.p == t.end) t.fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    const int64_t n = t.integer("face size");
    if (n < 3) t.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices (needs 3)");
    int32_t c[3];
    for (int64_t k = 0; k < n; ++k) {
      const int64_t i = t.integer("vertex index");
      if (i < 0 || i >= nv)
        t.fail("face " + std::to_string(f) + ": vertex index " + std::to_string(i) + " out of range (" +
               std::to_string(nv) + " vertices)");
      if (k < 2) {
        c[k] = static_cast<int32_t>(i);
        continue;
      }
      c[2] = static_cast<int32_t>(i);
      m.F.push_back({c[0], c[1], c[2]});
      c[1] = c[2];
    }
    t.next_line();
  }
  return m;
}

}  // namespace mm::io
