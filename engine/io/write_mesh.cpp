// Mesh writers: OBJ ("v" with the shortest round-trip representation of each double, "f" 1-based) and
// binary little-endian PLY (double x, y, z; uchar/int face lists).
// Invariant: the output appears under its name complete or not at all (written to PATH.tmp-XXXXXX, then
// renamed); reading the output back gives bitwise the same positions and the same faces.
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

void append_double(std::string& s, double d) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), d);
  s.append(buf, r.ptr);
}
void append_int(std::string& s, int64_t i) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof(buf), i);
  s.append(buf, r.ptr);
}

std::string obj_text(const TriMesh& m) {
  std::string s;
  s.reserve(m.V.size() * 64 + m.F.size() * 24 + 64);
  s += "# metamorph\n";
  for (const Vec3& v : m.V) {
    s += "v ";
    append_double(s, v[0]);
    s += ' ';
    append_double(s, v[1]);
    s += ' ';
    append_double(s, v[2]);
    s += '\n';
  }
  for (const Tri& f : m.F) {
    s += "f ";
    append_int(s, int64_t{f[0]} + 1);
    s += ' ';
    append_int(s, int64_t{f[1]} + 1);
    s += ' ';
    append_int(s, int64_t{f[2]} + 1);
    s += '\n';
  }
  return s;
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

std::string ply_bytes(const TriMesh& m) {
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment metamorph\nelement vertex " +
                  std::to_string(m.V.size()) +
                  "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                  std::to_string(m.F.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const size_t head = s.size();
  s.resize(head + m.V.size() * 24 + m.F.size() * 13);
  char* p = s.data() + head;
  for (const Vec3& v : m.V) {
    put_le(p, v[0]);
    put_le(p, v[1]);
    put_le(p, v[2]);
  }
  for (const Tri& f : m.F) {
    *p++ = 3;
    put_le(p, f[0]);
    put_le(p, f[1]);
    put_le(p, f[2]);
  }
  return s;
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

void write_mesh(const std::string& path, const TriMesh& mesh) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  if (ext == "obj") return write_atomically(path, obj_text(mesh));
  if (ext == "ply") return write_atomically(path, ply_bytes(mesh));
  throw Error(path + ": cannot write meshes with extension '" + ext + "' (expected .obj or .ply)");
}

}  // namespace mm
