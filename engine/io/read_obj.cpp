// Wavefront OBJ reader (reference: the Wavefront OBJ specification, "v" and "f" statements).
// Invariant: every face corner is a vertex index in [0, V.size()) once parsing returns; polygons are
// fan-triangulated (c0, ci, ci+1) in file order; all other statements are skipped line by line.
#include <string>

#include "engine/io/parse_util.hpp"
#include "engine/io/readers.hpp"

namespace mm::io {

namespace {

// Reads one "f" statement at t.p (just after the keyword) and appends its fan triangles.
// Positive indices are checked later against the final vertex count (forward references are allowed);
// negative ones are relative to the vertices read so far and are checked here.
struct FaceReader {
  Text& t;
  std::vector<Tri>& F;
  int64_t face = 0;       // 1-based number of the face statement
  int64_t max_index = 0;  // largest positive index seen, with where it was
  int64_t max_face = 0, max_line = 0;

  int32_t corner(int64_t nv) {
    int64_t i;
    const char* q = parse_int(t.p, t.end, i);
    if (!q) t.fail("face " + std::to_string(face) + ": non-numeric vertex index '" + t.token() + "'");
    if (i > 0 && i <= INT32_MAX) {
      if (i > max_index) {
        max_index = i;
        max_face = face;
        max_line = t.line;
      }
      i -= 1;
    } else if (i < 0 && i >= -nv) {
      i += nv;
    } else {
      t.fail("face " + std::to_string(face) + ": vertex index " + std::to_string(i) + " out of range (" +
             std::to_string(nv) + " vertices so far)");
    }
    if (q < t.end && *q == '/') {  // v/vt, v//vn, v/vt/vn: the texture and normal indices are ignored
      while (q < t.end && (*q == '/' || (*q >= '0' && *q <= '9') || *q == '-')) ++q;
    }
    if (!t.ends_token(q)) t.fail("face " + std::to_string(face) + ": malformed corner '" + t.token() + "'");
    t.p = q;
    return static_cast<int32_t>(i);
  }

  void read(int64_t nv) {
    ++face;
    int32_t c[3];
    int n = 0;
    for (;;) {
      t.skip_blanks();
      if (t.at_eol() || *t.p == '#') break;
      const int32_t v = corner(nv);
      if (n < 2) {
        c[n++] = v;
        continue;
      }
      c[2] = v;
      F.push_back({c[0], c[1], c[2]});
      c[1] = v;
      ++n;
    }
    if (n < 3) t.fail("face " + std::to_string(face) + " has " + std::to_string(n) + " vertices (needs 3)");
  }
};

}  // namespace

TriMesh parse_obj(std::string_view data, const std::string& name) {
  TriMesh m;
  m.V.reserve(data.size() / 80);
  m.F.reserve(data.size() / 40);
  Text t(data, name);
  FaceReader faces{t, m.F};
  while (t.p < t.end) {
    t.skip_blanks();
    if (t.p < t.end && (t.p + 1 == t.end || is_space(t.p[1]))) {
      if (*t.p == 'v') {
        t.p += 1;
        const double x = t.number("x coordinate");
        const double y = t.number("y coordinate");
        const double z = t.number("z coordinate");
        m.V.emplace_back(x, y, z);
      } else if (*t.p == 'f') {
        t.p += 1;
        faces.read(static_cast<int64_t>(m.V.size()));
      }
    }
    t.next_line();
  }
  if (faces.max_index > static_cast<int64_t>(m.V.size())) {
    t.line = faces.max_line;
    t.fail("face " + std::to_string(faces.max_face) + ": vertex index " + std::to_string(faces.max_index) +
           " out of range (file has " + std::to_string(m.V.size()) + " vertices)");
  }
  return m;
}

}  // namespace mm::io
