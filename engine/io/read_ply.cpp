// PLY reader (reference: Greg Turk, "The PLY Polygon File Format"; ascii, binary_little_endian and
// binary_big_endian). Reads x, y, z of the "vertex" element (any scalar types, any property order),
// faces from a "face" element's vertex_indices/vertex_index list (fan-triangulated) or from a "tristrips"
// element (strips restart at -1, odd triangles flip winding, degenerate stitching triangles dropped).
// Invariant: element counts are checked against the bytes after the header before anything is allocated,
// every read is bounds-checked, and every index is checked against the vertex count.
#include <string>
#include <vector>

#include "engine/io/parse_util.hpp"
#include "engine/io/readers.hpp"

namespace mm::io {

namespace {

enum class Type : uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };
enum class Format { ascii, little, big };

int type_size(Type t) {
  static constexpr int sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return sizes[static_cast<int>(t)];
}
bool is_integer(Type t) { return t != Type::f32 && t != Type::f64; }

bool parse_type(std::string_view s, Type& t) {
  static constexpr std::pair<std::string_view, Type> names[] = {
      {"char", Type::i8},   {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16}, {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},   {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32}, {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [n, ty] : names)
    if (s == n) {
      t = ty;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  Type type = Type::f32;
  bool list = false;
  Type count = Type::u8;
};

struct Element {
  std::string name;
  int64_t count = 0;
  int64_t line = 0;  // header line, for messages
  std::vector<Property> props;
  int find(std::string_view n) const {
    for (size_t i = 0; i < props.size(); ++i)
      if (props[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
};

Header read_header(Text& t) {
  Header h;
  const bool magic = t.word() == "ply";
  t.skip_blanks();
  if (!magic || !t.at_eol()) t.fail("bad header: the file does not start with 'ply'");
  t.next_line();
  bool have_format = false;
  for (;;) {
    if (t.p == t.end) t.fail("bad header: file ends before 'end_header'");
    const std::string_view key = t.word();
    if (key == "end_header") {
      t.next_line();
      break;
    }
    if (key == "format") {
      const std::string_view f = t.word();
      if (f == "ascii")
        h.format = Format::ascii;
      else if (f == "binary_little_endian")
        h.format = Format::little;
      else if (f == "binary_big_endian")
        h.format = Format::big;
      else
        t.fail("bad header: unknown format '" + std::string(f.substr(0, 40)) + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(t.word().substr(0, 64));
      e.count = t.integer("element count");
      e.line = t.line;
      if (e.count < 0) t.fail("bad header: negative count for element '" + e.name + "'");
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) t.fail("bad header: property before any element");
      Property p;
      std::string_view ty = t.word();
      if (ty == "list") {
        p.list = true;
        if (!parse_type(t.word(), p.count) || !is_integer(p.count))
          t.fail("bad header: list count type must be an integer type");
        ty = t.word();
      }
      if (!parse_type(ty, p.type))
        t.fail("bad header: unknown property type '" + std::string(ty.substr(0, 40)) + "'");
      p.name = std::string(t.word().substr(0, 64));
      h.elements.back().props.push_back(std::move(p));
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      t.fail("bad header: unknown keyword '" + std::string(key.substr(0, 40)) + "'");
    }
    t.next_line();
  }
  if (!have_format) t.fail("bad header: no 'format' line");
  return h;
}

// Checks that every element could fit in the bytes after the header (smallest row: binary, the fixed
// sizes plus list counts; ascii, one digit and one separator per property). Binary files report the byte
// offset where the body starts to fall short.
void check_counts(const Header& h, size_t body, size_t size, Text& t) {
  const bool ascii = h.format == Format::ascii;
  int64_t left = static_cast<int64_t>(size - body);
  for (const Element& e : h.elements) {
    int64_t row = 0;
    for (const Property& p : e.props) row += ascii ? 2 : type_size(p.list ? p.count : p.type);
    if (row == 0 || e.count == 0) continue;
    if (e.count > (left + ascii) / row) {
      const std::string what = "truncated file or bad header: " + std::to_string(e.count) + " '" + e.name +
                               "' elements (header line " + std::to_string(e.line) + ") need at least " +
                               std::to_string(row) + " bytes each, only " + std::to_string(left) +
                               " are left";
      if (!ascii) fail_at_byte(t.name, size - static_cast<size_t>(left), what);
      t.line = e.line;
      t.fail(what);
    }
    left -= e.count * row;
  }
}

// Reads ascii values as tokens separated by any whitespace.
struct AsciiBody {
  static constexpr bool binary = false;
  Text& t;
  const Element* elem = nullptr;
  int64_t row = 0;

  [[noreturn]] void fail(const std::string& what) const { t.fail(what); }
  void next() {
    while (t.p < t.end && is_space(*t.p)) {
      if (*t.p == '\n') ++t.line;
      ++t.p;
    }
    if (t.p == t.end)
      fail("file ends in " + elem->name + " " + std::to_string(row) + " of " + std::to_string(elem->count));
  }
  double real(Type) {
    next();
    return t.number("value");
  }
  int64_t integer(Type) {
    next();
    return t.integer("integer value");
  }
  void skip(Type ty) { real(ty); }
  void skip(Type ty, int64_t n) {
    for (int64_t i = 0; i < n; ++i) real(ty);
  }
};

// Reads binary values of either byte order; every read is bounds-checked.
struct BinaryBody {
  static constexpr bool binary = true;
  const unsigned char* begin;
  const unsigned char* p;
  const unsigned char* end;
  bool big;
  const std::string& name;
  const Element* elem = nullptr;
  int64_t row = 0;
  const unsigned char* item = nullptr;  // start of the value read last, for messages

  [[noreturn]] void fail(const std::string& what) const {
    fail_at_byte(name, static_cast<size_t>(item - begin), what);
  }
  void need(int64_t n) {
    item = p;
    if (end - p < n)
      fail("file ends in " + elem->name + " " + std::to_string(row) + " of " + std::to_string(elem->count));
  }
  double value_at(const unsigned char* q, Type ty) const {
    switch (ty) {
      case Type::i8:
        return static_cast<int8_t>(*q);
      case Type::u8:
        return *q;
      case Type::i16:
        return load<int16_t>(q, big);
      case Type::u16:
        return load<uint16_t>(q, big);
      case Type::i32:
        return load<int32_t>(q, big);
      case Type::u32:
        return load<uint32_t>(q, big);
      case Type::f32:
        return load<float>(q, big);
      case Type::f64:
        return load<double>(q, big);
    }
    return 0;
  }
  double real(Type ty) {
    need(type_size(ty));
    const double v = value_at(p, ty);
    p += type_size(ty);
    return v;
  }
  int64_t integer(Type ty) {  // ty is an integer type (checked in the header): the double is exact
    return static_cast<int64_t>(real(ty));
  }
  void skip(Type ty) { skip(ty, 1); }
  void skip(Type ty, int64_t n) {
    need(n * type_size(ty));
    p += n * type_size(ty);
  }
};

template <class Body>
void read_vertices(Body& b, const Element& e, std::vector<Vec3>& V) {
  const int ix = e.find("x"), iy = e.find("y"), iz = e.find("z");
  V.resize(static_cast<size_t>(e.count));
  bool fixed = true;
  int64_t stride = 0, off[3] = {0, 0, 0};
  for (size_t k = 0; k < e.props.size(); ++k) {
    fixed = fixed && !e.props[k].list;
    for (int c = 0; c < 3; ++c)
      if (static_cast<int>(k) == (c == 0 ? ix : c == 1 ? iy : iz)) off[c] = stride;
    stride += type_size(e.props[k].type);
  }
  if constexpr (Body::binary) {
    if (fixed) {  // one bounds check for the whole block
      const Type tx = e.props[ix].type, ty = e.props[iy].type, tz = e.props[iz].type;
      b.row = (b.end - b.p) / stride;
      if (b.row < e.count) {
        b.p += b.row * stride;
        b.need(stride);
      }
      for (int64_t i = 0; i < e.count; ++i, b.p += stride)
        V[i] = Vec3(b.value_at(b.p + off[0], tx), b.value_at(b.p + off[1], ty), b.value_at(b.p + off[2], tz));
      return;
    }
  }
  for (b.row = 0; b.row < e.count; ++b.row) {
    Vec3& v = V[static_cast<size_t>(b.row)];
    for (size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      const int c = static_cast<int>(k) == ix   ? 0
                    : static_cast<int>(k) == iy ? 1
                    : static_cast<int>(k) == iz ? 2
                                                : -1;
      if (c >= 0) {
        v[c] = b.real(p.type);
      } else if (p.list) {
        const int64_t n = b.integer(p.count);
        if (n < 0)
          b.fail("negative list length " + std::to_string(n) + " in vertex " + std::to_string(b.row));
        b.skip(p.type, n);
      } else {
        b.skip(p.type);
      }
    }
  }
}

// Reads a "face" (fan-triangulated polygons) or "tristrips" element; `list` is its index property.
template <class Body>
void read_faces(Body& b, const Element& e, int list, bool strips, int64_t nv, std::vector<Tri>& F) {
  const std::string what = strips ? "strip " : "face ";
  for (b.row = 0; b.row < e.count; ++b.row) {
    for (size_t k = 0; k < e.props.size(); ++k) {
      const Property& p = e.props[k];
      if (!p.list) {
        b.skip(p.type);
        continue;
      }
      const int64_t n = b.integer(p.count);
      if (n < 0) b.fail("negative list length " + std::to_string(n) + " in " + what + std::to_string(b.row));
      if (static_cast<int>(k) != list) {
        b.skip(p.type, n);
        continue;
      }
      if (!strips && n < 3)
        b.fail("face " + std::to_string(b.row) + " has " + std::to_string(n) + " vertices (needs 3)");
      int32_t c[2] = {0, 0};
      int64_t in_strip = 0;  // corners since the last restart (strips) or corners so far (faces)
      for (int64_t j = 0; j < n; ++j) {
        const int64_t i = b.integer(p.type);
        if (strips && i == -1) {
          in_strip = 0;
          continue;
        }
        if (i < 0 || i >= nv)
          b.fail(what + std::to_string(b.row) + ": vertex index " + std::to_string(i) + " out of range (" +
                 std::to_string(nv) + " vertices)");
        const int32_t v = static_cast<int32_t>(i);
        if (in_strip >= 2) {
          if (!strips) {
            F.push_back({c[0], c[1], v});
            c[1] = v;
          } else {
            const Tri tri = (in_strip % 2 == 0) ? Tri{c[0], c[1], v} : Tri{c[1], c[0], v};
            if (tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]) F.push_back(tri);
            c[0] = c[1];
            c[1] = v;
          }
        } else {
          c[in_strip] = v;
        }
        ++in_strip;
      }
    }
  }
}

template <class Body>
TriMesh read_body(Body& b, const Header& h, Text& t) {
  TriMesh m;
  int64_t nv = -1;
  for (const Element& e : h.elements)
    if (e.name == "vertex") nv = e.count;
  if (nv < 0) t.fail("bad header: no 'vertex' element");
  if (nv > INT32_MAX) t.fail("bad header: too many vertices for 32-bit indices");
  for (const Element& e : h.elements) {
    if (e.props.empty()) continue;
    b.elem = &e;
    const bool strips = e.name == "tristrips";
    if (e.name == "vertex") {
      read_vertices(b, e, m.V);
    } else if (e.name == "face" || strips) {
      const int list = e.find("vertex_indices") >= 0 ? e.find("vertex_indices") : e.find("vertex_index");
      if (!strips) m.F.reserve(m.F.size() + static_cast<size_t>(e.count));
      read_faces(b, e, list, strips, nv, m.F);
    } else {
      read_faces(b, e, -1, false, nv, m.F);  // skips every property of every row
    }
  }
  return m;
}

// Header checks that do not depend on the body.
void check_elements(const Header& h, Text& t) {
  int vertex_elements = 0;
  for (const Element& e : h.elements) {
    t.line = e.line;
    if (e.name == "vertex") {
      if (++vertex_elements > 1) t.fail("bad header: more than one 'vertex' element");
      for (const char* c : {"x", "y", "z"}) {
        const int k = e.find(c);
        if (k < 0) t.fail(std::string("bad header: vertex element has no '") + c + "' property");
        if (e.props[k].list) t.fail(std::string("bad header: vertex property '") + c + "' is a list");
      }
    } else if (e.name == "face" || e.name == "tristrips") {
      const int k = e.find("vertex_indices") >= 0 ? e.find("vertex_indices") : e.find("vertex_index");
      if (k < 0 || !e.props[k].list) t.fail("bad header: " + e.name + " element has no vertex_indices list");
      if (!is_integer(e.props[k].type))
        t.fail("bad header: " + e.name + " indices must be of an integer type");
    }
  }
}

}  // namespace

TriMesh parse_ply(std::string_view data, const std::string& name) {
  Text t(data, name);
  const Header h = read_header(t);
  const int64_t body_line = t.line;
  check_counts(h, static_cast<size_t>(t.p - data.data()), data.size(), t);
  check_elements(h, t);
  t.line = body_line;
  if (h.format == Format::ascii) {
    AsciiBody b{t};
    return read_body(b, h, t);
  }
  const auto* begin = reinterpret_cast<const unsigned char*>(data.data());
  BinaryBody b{begin, reinterpret_cast<const unsigned char*>(t.p), begin + data.size(),
               h.format == Format::big, name};
  return read_body(b, h, t);
}

}  // namespace mm::io
