// Mesh writers: OBJ ("v" with the shortest round-trip representation of each double, or of each
// coordinate rounded to float; "f" 1-based) and binary little-endian PLY (double or float x, y, z;
// uchar/int face lists).
// Invariant: the output appears under its name complete or not at all (written to PATH.tmp-XXXXXX, then
// renamed); reading the output back gives bitwise the same positions (Precision::Double), or positions
// that round to the same floats (Precision::Single; PLY gives the floats themselves), and the same faces.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm {

namespace {

// OBJ lines straight into [p, end), which holds the longest possible lines (a shortest round-trip double
// takes at most 24 characters, a 1-based int32 index at most 10); returns the new end of the text.
constexpr char kObjHead[] = "# metamorph\n";
constexpr size_t kVertexLine = 2 + 3 * 25, kFaceLine = 2 + 3 * 11;

char* vertex_lines(const std::vector<Vec3>& V, Precision precision, char* p, char* end) {
  for (const Vec3& v : V) {
    *p++ = 'v';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = precision == Precision::Double ? std::to_chars(p, end, v[k]).ptr
                                         : std::to_chars(p, end, static_cast<float>(v[k])).ptr;
    }
    *p++ = '\n';
  }
  return p;
}

char* face_lines(const std::vector<Tri>& F, char* p, char* end) {
  for (const Tri& f : F) {
    *p++ = 'f';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = std::to_chars(p, end, int64_t{f[k]} + 1).ptr;
    }
    *p++ = '\n';
  }
  return p;
}

// The whole file into s: the head, the vertex lines, then `faces` (preformatted face lines) or F's.
void obj_text(const std::vector<Vec3>& V, const std::vector<Tri>* F, const std::string* faces,
              Precision precision, std::string& s) {
  s.resize(sizeof kObjHead + V.size() * kVertexLine + (faces ? faces->size() : F->size() * kFaceLine));
  char* p = std::copy(kObjHead, kObjHead + sizeof kObjHead - 1, s.data());
  char* const end = s.data() + s.size();
  p = vertex_lines(V, precision, p, end);
  p = faces ? std::copy(faces->begin(), faces->end(), p) : face_lines(*F, p, end);
  s.resize(static_cast<size_t>(p - s.data()));
}

template <class T>
void put_le(char*& p, T v) {
  if constexpr (std::endian::native == std::endian::big) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<char>(b[sizeof(T) - 1 - i]);
  } else {
    std::memcpy(p, &v, sizeof(T));
  }
  p += sizeof(T);
}

void ply_bytes(const TriMesh& m, Precision precision, std::string& s) {
  const bool dbl = precision == Precision::Double;
  const std::string type = dbl ? "double" : "float";
  s = "ply\nformat binary_little_endian 1.0\ncomment metamorph\nelement vertex " + std::to_string(m.V.size()) +
      "\nproperty " + type + " x\nproperty " + type + " y\nproperty " + type + " z\nelement face " +
      std::to_string(m.F.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const size_t head = s.size();
  s.resize(head + m.V.size() * (dbl ? 24 : 12) + m.F.size() * 13);
  char* p = s.data() + head;
  for (const Vec3& v : m.V)
    for (int k = 0; k < 3; ++k) {
      if (dbl)
        put_le(p, v[k]);
      else
        put_le(p, static_cast<float>(v[k]));
    }
  for (const Tri& f : m.F) {
    *p++ = 3;
    put_le(p, f[0]);
    put_le(p, f[1]);
    put_le(p, f[2]);
  }
}

// All n bytes of p to fd; false with errno set on failure.
bool write_all(int fd, const char* p, size_t n) {
  while (n > 0) {
    const ssize_t k = write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<size_t>(k);
  }
  return true;
}

// Large files go around the page cache (O_DIRECT): buffered writes here run at about 0.55 GB/s, most of
// it the kernel filling fresh page-cache pages, direct ones at 1.3 GB/s (dd, 1 GiB). O_DIRECT wants
// block-aligned memory, offsets and lengths, so the whole blocks are copied into a reused page-aligned
// buffer and written direct, and the tail is written after clearing O_DIRECT. Where the file system
// refuses O_DIRECT (at open, or with EINVAL at the first write), plain buffered writes.
constexpr size_t kBlock = 4096, kDirectFrom = size_t{1} << 20;

bool write_direct(int fd, const std::string& bytes) {
  struct Free {
    void operator()(char* p) const { std::free(p); }
  };
  constexpr size_t kChunk = size_t{8} << 20;  // copied and written 8 MiB at a time
  thread_local const std::unique_ptr<char, Free> buf(static_cast<char*>(std::aligned_alloc(kBlock, kChunk)));
  if (!buf) return false;
  const size_t whole = bytes.size() / kBlock * kBlock;
  for (size_t at = 0; at < whole; at += kChunk) {
    const size_t n = std::min(kChunk, whole - at);
    std::memcpy(buf.get(), bytes.data() + at, n);
    if (!write_all(fd, buf.get(), n)) return false;
  }
  const int flags = fcntl(fd, F_GETFL);
  if (flags < 0 || fcntl(fd, F_SETFL, flags & ~O_DIRECT) < 0) return false;
  return write_all(fd, bytes.data() + whole, bytes.size() - whole);
}

}  // namespace

void write_file(const std::string& path, const std::string& bytes) {
  std::string tmp = path + ".tmp-XXXXXX";
  bool direct = bytes.size() >= kDirectFrom;
  int fd = direct ? mkostemp(tmp.data(), O_DIRECT) : -1;
  if (fd < 0) {
    direct = false;
    tmp = path + ".tmp-XXXXXX";
    fd = mkstemp(tmp.data());
  }
  if (fd < 0) throw Error(path + ": cannot create temporary file: " + std::strerror(errno));
  fchmod(fd, 0644);
  bool ok = direct ? write_direct(fd, bytes) : write_all(fd, bytes.data(), bytes.size());
  if (!ok && direct && errno == EINVAL) {  // O_DIRECT accepted at open, refused at write: start over buffered
    const int flags = fcntl(fd, F_GETFL);
    ok = flags >= 0 && fcntl(fd, F_SETFL, flags & ~O_DIRECT) == 0 && ftruncate(fd, 0) == 0 &&
         lseek(fd, 0, SEEK_SET) == 0 && write_all(fd, bytes.data(), bytes.size());
  }
  if (!ok) {
    const std::string why = std::strerror(errno);
    close(fd);
    unlink(tmp.c_str());
    throw Error(path + ": write failed: " + why);
  }
  if (close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    unlink(tmp.c_str());
    throw Error(path + ": cannot write: " + why);
  }
}


void write_mesh(const std::string& path, const TriMesh& mesh, Precision precision) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  // One text buffer per thread, reused from file to file: a morph writes dozens of frames, and fresh
  // pages cost far more than formatting (first touch runs at about 0.3 GiB/s here).
  thread_local std::string bytes;
  if (ext == "obj") {
    obj_text(mesh.V, &mesh.F, nullptr, precision, bytes);
    return write_file(path, bytes);
  }
  if (ext == "ply") {
    ply_bytes(mesh, precision, bytes);
    return write_file(path, bytes);
  }
  throw Error(path + ": cannot write meshes with extension '" + ext + "' (expected .obj or .ply)");
}

std::string obj_face_lines(const std::vector<Tri>& F) {
  std::string s(F.size() * kFaceLine, '\0');
  s.resize(static_cast<size_t>(face_lines(F, s.data(), s.data() + s.size()) - s.data()));
  return s;
}

void write_obj_frame(const std::string& path, const std::vector<Vec3>& V, const std::string& face_lines,
                     Precision precision) {
  thread_local std::string bytes;  // as in write_mesh
  obj_text(V, nullptr, &face_lines, precision, bytes);
  write_file(path, bytes);
}

}  // namespace mm
