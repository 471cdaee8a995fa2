// Mesh writers: OBJ ("v" with the shortest round-trip representation of each double, or of each
// coordinate rounded to float; "f" 1-based) and binary little-endian PLY (double or float x, y, z;
// uchar/int face lists).
// Invariant: the output appears under its name complete or not at all (written to PATH.tmp-XXXXXX, then
// renamed); reading the output back gives bitwise the same positions (Precision::Double), or positions
// that round to the same floats (Precision::Single; PLY gives the floats themselves), and the same faces.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>

#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"

namespace mm {

namespace {

// OBJ text straight into s, sized for the longest possible lines (a shortest round-trip double takes at
// most 24 characters, a 1-based int32 index at most 10), then trimmed.
void obj_text(const TriMesh& m, Precision precision, std::string& s) {
  static constexpr char kHead[] = "# metamorph\n";
  s.resize(sizeof kHead + m.V.size() * (2 + 3 * 25) + m.F.size() * (2 + 3 * 11));
  char* p = s.data();
  p = std::copy(kHead, kHead + sizeof kHead - 1, p);
  char* const end = s.data() + s.size();
  for (const Vec3& v : m.V) {
    *p++ = 'v';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = precision == Precision::Double ? std::to_chars(p, end, v[k]).ptr
                                         : std::to_chars(p, end, static_cast<float>(v[k])).ptr;
    }
    *p++ = '\n';
  }
  for (const Tri& f : m.F) {
    *p++ = 'f';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = std::to_chars(p, end, int64_t{f[k]} + 1).ptr;
    }
    *p++ = '\n';
  }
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

void write_atomically(const std::string& path, const std::string& bytes) {
  std::string tmp = path + ".tmp-XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0) throw Error(path + ": cannot create temporary file: " + std::strerror(errno));
  fchmod(fd, 0644);
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      close(fd);
      unlink(tmp.c_str());
      throw Error(path + ": write failed: " + why);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    unlink(tmp.c_str());
    throw Error(path + ": cannot write: " + why);
  }
}

}  // namespace

void write_mesh(const std::string& path, const TriMesh& mesh, Precision precision) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  // One text buffer per thread, reused from file to file: a morph writes dozens of frames, and fresh
  // pages cost far more than formatting (first touch runs at about 0.3 GiB/s here).
  thread_local std::string bytes;
  if (ext == "obj") {
    obj_text(mesh, precision, bytes);
    return write_atomically(path, bytes);
  }
  if (ext == "ply") {
    ply_bytes(mesh, precision, bytes);
    return write_atomically(path, bytes);
  }
  throw Error(path + ": cannot write meshes with extension '" + ext + "' (expected .obj or .ply)");
}

}  // namespace mm
