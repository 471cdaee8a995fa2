// Mesh I/O speed: the Armadillo (shared corpus) subdivided twice (~1.4M faces), written once as OBJ and
// binary PLY into a temporary directory, then parsed from memory (parse_mesh) and from file (read_mesh),
// and written. Reports bytes/s of file data and faces/s (per CPU second of the one benchmark thread, so a
// loaded machine does not distort them). Skips when the corpus is absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/gen/subdivide.hpp"
#include "engine/io/mesh_io.hpp"

namespace fs = std::filesystem;

namespace {

struct Data {
  mm::TriMesh mesh;
  fs::path dir;
  std::string obj_path, ply_path, obj, ply;
  ~Data() {
    if (!dir.empty()) fs::remove_all(dir);
  }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const Data* data() {
  static const Data* d = [] {
    const std::string src = std::string(MM_SHARED_MODELS) + "/armadillo.obj";
    if (!fs::exists(src)) return static_cast<Data*>(nullptr);
    static Data x;
    x.mesh = mm::subdivide_midpoint(mm::subdivide_midpoint(mm::read_mesh(src)));
    x.dir = fs::temp_directory_path() / ("mm_bench_io_" + std::to_string(::getpid()));
    fs::create_directories(x.dir);
    x.obj_path = (x.dir / "armadillo4.obj").string();
    x.ply_path = (x.dir / "armadillo4.ply").string();
    mm::write_mesh(x.obj_path, x.mesh);
    mm::write_mesh(x.ply_path, x.mesh);
    x.obj = slurp(x.obj_path);
    x.ply = slurp(x.ply_path);
    return &x;
  }();
  return d;
}

void report(benchmark::State& state, size_t bytes, size_t faces) {
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["faces/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * faces), benchmark::Counter::kIsRate);
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}

// mode 0: parse_mesh from memory; 1: read_mesh from file.
void BM_Read(benchmark::State& state, bool ply, int mode) {
  const Data* d = data();
  if (!d) return state.SkipWithError("armadillo.obj is not in the shared models");
  const std::string& bytes = ply ? d->ply : d->obj;
  for (auto _ : state) {
    mm::TriMesh m = mode == 0 ? mm::parse_mesh(bytes, "mem", ply ? "ply" : "obj")
                              : mm::read_mesh(ply ? d->ply_path : d->obj_path);
    benchmark::DoNotOptimize(m.F.data());
  }
  report(state, bytes.size(), d->mesh.F.size());
}

void BM_Write(benchmark::State& state, bool ply) {
  const Data* d = data();
  if (!d) return state.SkipWithError("armadillo.obj is not in the shared models");
  const std::string out = (d->dir / (ply ? "out.ply" : "out.obj")).string();
  for (auto _ : state) mm::write_mesh(out, d->mesh);
  report(state, ply ? d->ply.size() : d->obj.size(), d->mesh.F.size());
}

BENCHMARK_CAPTURE(BM_Read, obj_parse_memory, false, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Read, obj_read_file, false, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Read, ply_parse_memory, true, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Read, ply_read_file, true, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Write, obj, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Write, ply, true)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
