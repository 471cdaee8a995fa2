#include "engine/serve/workbench.hpp"

#include <archive.h>
#include <archive_entry.h>

#include <algorithm>
#include <ctime>
#include <cstring>
#include <fstream>
#include <random>

#include "engine/check/prepare_input.hpp"
#include "engine/core/error.hpp"
#include "engine/io/mesh_io.hpp"
#include "engine/serve/safe_path.hpp"

namespace mm {

namespace fs = std::filesystem;

namespace {

struct Cancelled : Error {
  Cancelled() : Error("cancelled") {}
};

void put_u32(std::string& out, uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); }

// Replaces every occurrence of `from` in s by `to` (the stored path of a model by its name).
std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

// The OBJ frames of `frames_dir` as one zip archive (libarchive), written through a temporary file.
void zip_frames(const fs::path& frames_dir, const fs::path& out) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(frames_dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const fs::path tmp = out.string() + ".tmp";
  archive* a = archive_write_new();
  archive_write_set_format_zip(a);
  bool ok = archive_write_open_filename(a, tmp.c_str()) == ARCHIVE_OK;
  std::vector<char> buf(1 << 20);
  for (size_t i = 0; ok && i < files.size(); ++i) {
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, ("frames/" + files[i].filename().string()).c_str());
    archive_entry_set_size(e, static_cast<la_int64_t>(fs::file_size(files[i])));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    archive_entry_set_mtime(e, std::time(nullptr), 0);
    ok = archive_write_header(a, e) == ARCHIVE_OK;
    std::ifstream f(files[i], std::ios::binary);
    while (ok && f) {
      f.read(buf.data(), std::streamsize(buf.size()));
      if (f.gcount() > 0) ok = archive_write_data(a, buf.data(), size_t(f.gcount())) == f.gcount();
    }
    archive_entry_free(e);
  }
  const std::string why = ok ? "" : (archive_error_string(a) ? archive_error_string(a) : "write failed");
  ok = archive_write_close(a) == ARCHIVE_OK && ok;
  archive_write_free(a);
  if (!ok) {
    fs::remove(tmp);
    throw Error(out.filename().string() + ": " + why);
  }
  fs::rename(tmp, out);
}

bool mesh_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".obj" || ext == ".off" || ext == ".ply" || ext == ".stl";
}

}  // namespace

std::string mesh_blob(const std::vector<Vec3>& V, const std::vector<Tri>& F, const std::vector<int32_t>& map) {
  std::string out;
  out.reserve(12 + 12 * V.size() + 12 * F.size() + 4 * map.size());
  put_u32(out, uint32_t(V.size()));
  put_u32(out, uint32_t(F.size()));
  put_u32(out, uint32_t(map.size()));
  for (const Vec3& p : V)
    for (int k = 0; k < 3; ++k) {
      const float x = float(p[k]);
      out.append(reinterpret_cast<const char*>(&x), 4);
    }
  for (const Tri& t : F)
    for (int32_t v : t) put_u32(out, uint32_t(v));
  for (int32_t m : map) put_u32(out, uint32_t(m));
  return out;
}

struct Workbench::Job {
  std::string id, source_name, target_name;
  fs::path dir;
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  std::string state = "running", stage = "queued", error;
  double fraction = 0.0;
  int64_t version = 0;
  std::atomic<bool> cancel{false};
  std::map<std::string, std::string> views;
  std::thread thread;

  nlohmann::json status() const {  // caller holds mu
    return {{"id", id}, {"state", state}, {"stage", stage}, {"fraction", fraction},
            {"error", error}, {"version", version}};
  }
  void update(const std::string& new_state, const std::string& new_stage, double f, const std::string& err = "") {
    {
      std::lock_guard<std::mutex> lock(mu);
      state = new_state;
      stage = new_stage;
      fraction = f;
      error = err;
      ++version;
    }
    cv.notify_all();
  }
};

Workbench::Workbench(fs::path work_dir, WorkbenchLimits limits, Exec exec)
    : dir_(std::move(work_dir)), limits_(limits), exec_(exec) {
  fs::create_directories(dir_ / "models");
  fs::create_directories(dir_ / "jobs");
}

Workbench::~Workbench() {
  std::vector<std::shared_ptr<Job>> all;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, j] : jobs_) all.push_back(j);
  }
  for (auto& j : all) j->cancel = true;
  for (auto& j : all)
    if (j->thread.joinable()) j->thread.join();
}

std::string Workbench::next_id(const char* prefix) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llx%04llx", prefix, static_cast<unsigned long long>(rng() >> 16),
                static_cast<unsigned long long>(++counter_ & 0xffff));
  return buf;
}

nlohmann::json Workbench::open_model(const fs::path& path, const std::string& name) {
  auto m = std::make_shared<Model>();
  m->name = name;
  m->path = path;
  MorphInput in;
  try {
    in = prepare_input(read_mesh(path.string()), name);
  } catch (const InputError& e) {
    throw InputError(replace_all(e.what(), path.string(), name));
  } catch (const ReadError& e) {
    throw ReadError(replace_all(e.what(), path.string(), name));
  }
  m->mesh = std::move(in.mesh);
  m->to_file = std::move(in.to_file);
  nlohmann::json info = {{"name", name},
                         {"vertices", m->mesh.num_vertices()},
                         {"faces", m->mesh.num_faces()},
                         {"warnings", in.warnings}};
  std::lock_guard<std::mutex> lock(mu_);
  const std::string id = next_id("m");
  info["id"] = id;
  models_[id] = m;
  model_order_.push_back(id);
  if (int32_t(model_order_.size()) > limits_.models) {
    models_.erase(model_order_.front());
    model_order_.erase(model_order_.begin());
  }
  return info;
}

nlohmann::json Workbench::upload_model(const std::string& name, const std::string& bytes) {
  const std::string safe = safe_file_name(name);
  if (safe.empty() || !mesh_extension(safe))
    throw InputError("upload '" + name + "': the name must end in .obj, .off, .ply or .stl");
  fs::path folder;
  {
    std::lock_guard<std::mutex> lock(mu_);
    folder = dir_ / "models" / next_id("u");
  }
  fs::create_directories(folder);
  const fs::path path = folder / safe;
  {
    std::ofstream f(path, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    if (!f) throw Error("upload '" + safe + "': could not store it");
  }
  try {
    return open_model(path, safe);
  } catch (...) {
    fs::remove_all(folder);
    throw;
  }
}

std::shared_ptr<const Workbench::Model> Workbench::model(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = models_.find(id);
  if (it == models_.end()) throw InputError("unknown model '" + id + "' (open or upload it again)");
  return it->second;
}

std::shared_ptr<Workbench::Job> Workbench::job(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) throw InputError("unknown job '" + id + "'");
  return it->second;
}

std::string Workbench::model_mesh(const std::string& id) const {
  const auto m = model(id);
  return mesh_blob(m->mesh.V, m->mesh.F, m->to_file);
}

std::string Workbench::start_job(const nlohmann::json& request) {
  if (!request.is_object()) throw InputError("the run request is not a JSON object");
  const auto src = model(request.value("source", std::string()));
  const auto tgt = model(request.value("target", std::string()));
  MorphOptions opt;
  opt.keep_unwarped = true;
  try {
    opt.frames = request.value("frames", 30);
    opt.interpolation = parse_interpolation(request.value("interpolation", std::string("rigid")));
    opt.topology = parse_topology(request.value("topology", std::string("metamesh")));
    opt.glb.keys = request.value("glb_keys", opt.glb.keys);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("run request: ") + e.what());
  }
  if (opt.frames < 0 || opt.frames > 1000) throw InputError("frames must be within 0..1000");
  if (opt.glb.keys == 1 || opt.glb.keys < 0 || opt.glb.keys > 256)
    throw InputError("glb_keys must be 0 (auto) or within 2..256");
  nlohmann::json features = request.value("features", nlohmann::json::object());
  if (!features.is_object()) throw InputError("features must be a JSON object with \"pairs\"");
  features["source"] = src->name;
  features["target"] = tgt->name;

  auto j = std::make_shared<Job>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    int32_t running = 0;
    for (const auto& [id, other] : jobs_) {
      std::lock_guard<std::mutex> jl(other->mu);
      running += other->state == "running";
    }
    if (running >= limits_.jobs)
      throw BusyError(std::to_string(running) + " morph(s) running, the limit is " + std::to_string(limits_.jobs) +
                      ": wait for it to finish or cancel it");
    j->id = next_id("j");
    jobs_[j->id] = j;
    job_order_.push_back(j->id);
    // Drop the oldest finished jobs past the limit.
    for (size_t i = 0; int32_t(job_order_.size()) > limits_.kept_jobs && i < job_order_.size();) {
      auto& old = jobs_[job_order_[i]];
      bool finished;
      {
        std::lock_guard<std::mutex> jl(old->mu);
        finished = old->state != "running";
      }
      if (!finished) {
        ++i;
        continue;
      }
      if (old->thread.joinable()) old->thread.join();
      fs::remove_all(old->dir);
      jobs_.erase(job_order_[i]);
      job_order_.erase(job_order_.begin() + long(i));
    }
  }
  j->dir = dir_ / "jobs" / j->id;
  j->source_name = src->name;
  j->target_name = tgt->name;
  fs::create_directories(j->dir);
  {
    std::ofstream f(j->dir / "features.json");
    f << features.dump(2) << "\n";
  }
  opt.features = features.contains("pairs") ? (j->dir / "features.json").string() : "";
  j->thread = std::thread([this, j, s = src->path.string(), t = tgt->path.string(), opt] { run(j, s, t, opt); });
  return j->id;
}

void Workbench::run(std::shared_ptr<Job> j, std::string source, std::string target, MorphOptions opt) {
  auto progress = [&](const std::string& stage) {
    if (j->cancel) throw Cancelled();
    j->update("running", stage, stage_start_fraction(stage));
  };
  auto computed = [&](const MorphComputation& c) {
    std::map<std::string, std::string> v;
    v["coarse_source"] = mesh_blob(c.src.sphere.coarse.V, c.src.sphere.coarse.F, c.src.sphere.coarse_to_input);
    v["coarse_target"] = mesh_blob(c.tgt.sphere.coarse.V, c.tgt.sphere.coarse.F, c.tgt.sphere.coarse_to_input);
    v["unwarped_source"] = mesh_blob(c.src.unwarped, c.src.in.mesh.F, {});
    v["unwarped_target"] = mesh_blob(c.tgt.unwarped, c.tgt.in.mesh.F, {});
    v["sphere_source"] = mesh_blob(c.src.sphere.S, c.src.in.mesh.F, {});
    v["sphere_target"] = mesh_blob(c.tgt.sphere.S, c.tgt.in.mesh.F, {});
    v["morph"] = mesh_blob(c.start.V, c.start.F, {});
    std::lock_guard<std::mutex> lock(j->mu);
    j->views = std::move(v);
  };
  try {
    morph_files(source, target, opt, exec_, j->dir / "out", progress, computed);
    j->update("done", "done", 1.0);
  } catch (const Cancelled&) {
    j->update("cancelled", "cancelled", 0.0, "cancelled");
  } catch (const std::exception& e) {
    j->update("failed", "failed", 0.0,
              replace_all(replace_all(e.what(), source, j->source_name), target, j->target_name));
  }
}

nlohmann::json Workbench::job_status(const std::string& id) const {
  const auto j = job(id);
  std::lock_guard<std::mutex> lock(j->mu);
  return j->status();
}

nlohmann::json Workbench::wait_job(const std::string& id, const nlohmann::json& seen, int timeout_ms) const {
  const auto j = job(id);
  std::unique_lock<std::mutex> lock(j->mu);
  const int64_t v = seen.value("version", int64_t(-1));
  j->cv.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return j->version != v; });
  return j->status();
}

void Workbench::cancel_job(const std::string& id) { job(id)->cancel = true; }

std::string Workbench::job_view(const std::string& id, const std::string& view) const {
  const auto j = job(id);
  std::lock_guard<std::mutex> lock(j->mu);
  auto it = j->views.find(view);
  if (it == j->views.end()) throw InputError("job " + id + ": no view '" + view + "' (yet)");
  return it->second;
}

fs::path Workbench::job_file(const std::string& id, const std::string& name) {
  const auto j = job(id);
  std::lock_guard<std::mutex> lock(j->mu);
  if (name == "features.json") return j->dir / "features.json";
  if (j->state != "done") throw InputError("job " + id + " has no results (it is " + j->state + ")");
  const fs::path out = j->dir / "out";
  if (name == "frames.zip") {
    const fs::path zip = j->dir / "frames.zip";
    if (!fs::exists(zip)) {
      if (!fs::is_directory(out / "frames")) throw InputError("job " + id + " wrote no frames");
      zip_frames(out / "frames", zip);
    }
    return zip;
  }
  if (name == "morph.glb" || name == "report.json" || name == "meta_target.obj" || name == "meta_source.obj") {
    if (!fs::exists(out / name)) throw InputError("job " + id + " wrote no " + name);
    return out / name;
  }
  throw InputError("job " + id + ": no file '" + name + "'");
}

}  // namespace mm
