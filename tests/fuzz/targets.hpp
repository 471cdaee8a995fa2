// The fuzz targets (libFuzzer, tests/fuzz/fuzz_target.cpp; also run over the seed corpus and the
// regression files by tests/test_batch_fuzz_corpus.cpp). Each feeds one input to a parser and checks what
// must hold on any input: the parser either refuses it with the expected error kind, naming the file, or
// returns a result that satisfies its documented invariant; and it allocates at most a small multiple of
// the input's size (checked under AddressSanitizer, whose allocator reports every allocation). Anything
// else (another exception, a broken invariant, a crash, a leak, too much memory) is a finding: a
// Violation is thrown, which libFuzzer reports as a crash with the input.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "engine/batch/manifest.hpp"
#include "engine/check/analyze.hpp"
#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/core/halfedges.hpp"
#include "engine/gen/topology.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/warp/features.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define MM_FUZZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MM_FUZZ_ASAN 1
#endif
#endif
#ifdef MM_FUZZ_ASAN
#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>
#else  // GCC ships no allocator_interface.h; its libasan has the functions (scripts/sanitize builds this too)
extern "C" {
size_t __sanitizer_get_allocated_size(const volatile void* p);
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                              void (*free_hook)(const volatile void*));
}
#endif
#endif

namespace mm::fuzz {

struct Violation : std::logic_error {
  using std::logic_error::logic_error;
};

// The messages are built only when a check fails: most checks run once per vertex, face or pair.
inline void require(bool ok, std::string_view what) {
  if (!ok) throw Violation(std::string(what));
}
inline void require(bool ok, const std::string& name, std::string_view what) {
  if (!ok) throw Violation(name + ": " + std::string(what));
}

// The expected refusal: an exception of kind E whose message starts with "NAME:".
template <class E, class F>
void refused_or(const std::string& name, F&& run) {
  try {
    run();
  } catch (const E& e) {
    require(std::string_view(e.what()).substr(0, name.size() + 1) == name + ":",
            std::string("refusal does not name the file: ") + e.what());
  } catch (const Violation&) {
    throw;
  } catch (const std::exception& e) {
    throw Violation(std::string("unexpected ") + typeid(e).name() + ": " + e.what());
  }
}

// Memory bound: the most bytes allocated at once during one input, above what was allocated before it,
// may be at most kBytesPerInputByte per input byte plus kBytesBase. (Parsers hold the mesh: 24 bytes per
// vertex and 12 per triangle, from as little as 2 input bytes per triangle ("f 1 1 1 1 ..."), and a
// vector doubles; validation adds its edge arrays.)
constexpr size_t kBytesPerInputByte = 128;
constexpr size_t kBytesBase = size_t(1) << 20;

#ifdef MM_FUZZ_ASAN
struct Heap {
  std::atomic<int64_t> now{0}, peak{0};
  std::atomic<bool> hooked{false};
};
inline Heap& heap() {
  static Heap h;
  return h;
}
inline void on_malloc(const volatile void*, size_t n) {
  Heap& h = heap();
  const int64_t now = h.now.fetch_add(static_cast<int64_t>(n)) + static_cast<int64_t>(n);
  for (int64_t p = h.peak.load(); now > p && !h.peak.compare_exchange_weak(p, now);) {
  }
}
inline void on_free(const volatile void* p) {
  heap().now.fetch_sub(static_cast<int64_t>(__sanitizer_get_allocated_size(const_cast<const void*>(p))));
}
#endif

// Runs f() and checks the memory bound for an input of `size` bytes (without ASan: only runs f()).
template <class F>
void within_memory_bound(size_t size, F&& f) {
#ifdef MM_FUZZ_ASAN
  Heap& h = heap();
  if (!h.hooked.exchange(true)) __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
  const int64_t base = h.now.load();
  h.peak = base;
  f();
  const int64_t extra = h.peak.load() - base;
  if (extra > static_cast<int64_t>(kBytesPerInputByte * size + kBytesBase))
    throw Violation("allocated " + std::to_string(extra) + " bytes at once for an input of " + std::to_string(size) +
                    " bytes");
#else
  (void)size;
  f();
#endif
}

inline void indices_in_range(const TriMesh& m, const std::string& name) {
  for (const Tri& t : m.F)
    for (int32_t i : t)
      if (i < 0 || i >= m.num_vertices())
        throw Violation(name + ": index " + std::to_string(i) + " of " + std::to_string(m.num_vertices()) + " vertices");
}

// OBJ, OFF, PLY, STL: a ReadError naming the file, or a mesh whose indices are all in range.
inline void mesh(std::string_view data, const std::string& ext) {
  const std::string name = "fuzz." + ext;
  within_memory_bound(data.size(), [&] {
    refused_or<ReadError>(name, [&] { indices_in_range(parse_mesh(data, name, ext), name); });
  });
}
inline void obj(std::string_view d) { mesh(d, "obj"); }
inline void off(std::string_view d) { mesh(d, "off"); }
inline void ply(std::string_view d) { mesh(d, "ply"); }
inline void stl(std::string_view d) { mesh(d, "stl"); }

// The closed genus-0 oracle for an accepted morph input, by other means than analyze_mesh: halfedges
// (every edge in exactly two faces, opposite), one fan per vertex, Euler characteristic 2, one component,
// finite coordinates, every vertex used, positive volume.
inline void closed_genus0(const TriMesh& m, const std::string& name) {
  const int32_t nv = m.num_vertices();
  for (const Vec3& p : m.V) require(p.allFinite(), name, "accepted a non-finite vertex");
  Halfedges he;
  try {
    he = build_halfedges(m.F, nv);
  } catch (const Error& e) {
    throw Violation(name + ": accepted a non-manifold mesh: " + e.what());
  }
  for (int32_t t : he.twin) require(t >= 0, name, "accepted an open mesh");
  for (int32_t h : he.out) require(h >= 0, name, "accepted an unreferenced vertex");
  require(build_vertex_rings(he, nv).nbr.size() == he.twin.size(), name, "accepted a pinched vertex");
  const int64_t chi = int64_t(nv) - int64_t(he.twin.size()) / 2 + int64_t(m.F.size());
  require(chi == 2, name + ": accepted Euler characteristic " + std::to_string(chi));
  int32_t components = 0;
  face_components(m.F, nv, &components);
  require(components == 1, name + ": accepted " + std::to_string(components) + " components");
  require(signed_volume(m) > 0.0, name, "accepted a mesh that is not outward");
}

// The validation step on what the readers return: the first byte picks the format, the rest is the file.
// analyze_mesh never throws; prepare_input refuses with an InputError naming the file (exactly when
// analyze_mesh finds a problem), or returns a closed genus-0 mesh with consistent index maps.
inline void validate(std::string_view data) {
  if (data.empty()) return;
  static const char* const kExt[] = {"obj", "off", "ply", "stl"};
  const std::string ext = kExt[static_cast<unsigned char>(data[0]) % 4];
  const std::string name = "fuzz." + ext;
  data.remove_prefix(1);
  within_memory_bound(data.size(), [&] {
    TriMesh raw;
    try {
      raw = parse_mesh(data, name, ext);
    } catch (const ReadError&) {
      return;
    }
    MeshStats stats;
    try {
      stats = analyze_mesh(raw);
    } catch (const std::exception& e) {
      throw Violation(std::string("analyze_mesh threw: ") + e.what());
    }
    const int32_t file_vertices = raw.num_vertices();
    bool accepted = false;
    refused_or<InputError>(name, [&] {
      const MorphInput in = prepare_input(std::move(raw), name);
      accepted = true;
      closed_genus0(in.mesh, name);
      require(static_cast<int32_t>(in.from_file.size()) == file_vertices, name, "from_file size");
      require(in.to_file.size() == in.mesh.V.size(), name, "to_file size");
      for (size_t i = 0; i < in.to_file.size(); ++i)
        require(in.from_file[in.to_file[i]] == static_cast<int32_t>(i), name, "index maps disagree");
    });
    require(accepted == stats.valid_morph_input, name, "prepare_input and analyze_mesh disagree");
  });
}

// Feature JSON against two fixed meshes (the source with two vertices dropped from the file's numbering):
// an InputError naming the file, or pairs of distinct, kept, in-range internal vertices.
inline void features(std::string_view text) {
  static const std::vector<Vec3> a = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  static const std::vector<Vec3> b = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2), Vec3(1, 1, 1)};
  static const std::vector<int32_t> from_file = {0, -1, 1, 2, -1, 3};  // file vertices 1 and 4 dropped
  const std::string name = "fuzz.json";
  within_memory_bound(text.size(), [&] {
    refused_or<InputError>(name, [&] {
      std::vector<std::string> warnings;
      const std::vector<FeaturePair> pairs =
          parse_features(text, name, FeatureSide{"source", &a, &from_file}, FeatureSide{"target", &b, nullptr},
                         warnings);
      for (size_t i = 0; i < pairs.size(); ++i) {
        require(pairs[i].source >= 0 && pairs[i].source < static_cast<int32_t>(a.size()), "source index out of range");
        require(pairs[i].target >= 0 && pairs[i].target < static_cast<int32_t>(b.size()), "target index out of range");
        for (size_t j = 0; j < i; ++j)
          require(pairs[j].source != pairs[i].source && pairs[j].target != pairs[i].target, "vertex used twice");
      }
    });
  });
}

// Batch manifest: an InputError naming the manifest, or pairs with plain, unique names, a source and a
// target, and frames in range.
inline void manifest(std::string_view text) {
  const std::string name = "/fuzz/manifest.json";
  within_memory_bound(text.size(), [&] {
    refused_or<InputError>(name, [&] {
      const std::vector<BatchPair> pairs = parse_manifest(text, name);
      std::vector<std::string> names;
      for (const BatchPair& p : pairs) {
        require(!p.name.empty() && p.name[0] != '.' && p.name.find('/') == std::string::npos, "unsafe name");
        require(!p.source.empty() && !p.target.empty(), "pair without a source or a target");
        require(p.frames >= 0 && p.frames <= 100000, "frames out of range");
        names.push_back(p.name);
      }
      std::sort(names.begin(), names.end());
      require(std::adjacent_find(names.begin(), names.end()) == names.end(), "duplicate name");
    });
  });
}

}  // namespace mm::fuzz
