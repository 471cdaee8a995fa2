// Mesh file dispatch: picks the parser by extension and feeds it the whole file, memory-mapped.
// Invariant: the mapping lives exactly as long as the parse; every failure is an mm::ReadError naming
// the file.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/io/readers.hpp"

namespace mm {

namespace {

std::string lower_extension(const std::string& s) {
  const size_t dot = s.find_last_of('.');
  const size_t slash = s.find_last_of('/');
  std::string e =
      (dot == std::string::npos || (slash != std::string::npos && dot < slash)) ? "" : s.substr(dot + 1);
  for (char& c : e)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return e;
}

// Read-only mapping of a whole file (empty files map to an empty view).
struct Mapping {
  int fd = -1;
  void* addr = nullptr;
  size_t size = 0;
  ~Mapping() {
    if (addr) munmap(addr, size);
    if (fd >= 0) close(fd);
  }
};

}  // namespace

TriMesh parse_mesh(std::string_view data, const std::string& name, const std::string& ext) {
  const std::string e = lower_extension(ext.find('.') == std::string::npos ? "." + ext : ext);
  if (e == "obj") return io::parse_obj(data, name);
  if (e == "off") return io::parse_off(data, name);
  if (e == "ply") return io::parse_ply(data, name);
  if (e == "stl") return io::parse_stl(data, name);
  throw ReadError(name + ": unknown mesh format '" + ext + "' (expected .obj, .off, .ply or .stl)");
}

TriMesh read_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != "obj" && ext != "off" && ext != "ply" && ext != "stl")
    throw ReadError(path + ": unknown mesh extension '" + ext + "' (expected .obj, .off, .ply or .stl)");
  Mapping m;
  m.fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (m.fd < 0) throw ReadError(path + ": cannot open: " + std::strerror(errno));
  struct stat st;
  if (fstat(m.fd, &st) != 0) throw ReadError(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw ReadError(path + ": not a regular file");
  m.size = static_cast<size_t>(st.st_size);
  if (m.size > 0) {
    void* a = mmap(nullptr, m.size, PROT_READ, MAP_PRIVATE, m.fd, 0);
    if (a == MAP_FAILED) throw ReadError(path + ": cannot map: " + std::strerror(errno));
    m.addr = a;
    madvise(a, m.size, MADV_SEQUENTIAL);
  }
  return parse_mesh(std::string_view(static_cast<const char*>(m.addr), m.size), path, ext);
}

}  // namespace mm
