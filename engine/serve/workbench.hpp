// The state behind `metamorph serve` (the paper's §4 GUI, Fig. 9, as a local web page): the models a
// client opened or uploaded, validated as `metamorph morph` validates them, and the morph jobs run on
// them, with their progress, cancellation, stage views and output files. No HTTP here
// (engine/serve/server.cpp maps requests onto it); every refusal is an mm::Error whose message the
// client sees.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/exec.hpp"
#include "engine/core/mesh.hpp"
#include "engine/morph/morph.hpp"

namespace mm {

// A job refused because `WorkbenchLimits::jobs` morphs are running (HTTP 429).
struct BusyError : Error {
  using Error::Error;
};

struct WorkbenchLimits {
  int32_t jobs = 1;      // morphs running at once; more are refused (the page asks to wait)
  int32_t models = 64;   // models kept; the oldest is dropped past that
  int32_t kept_jobs = 16;  // finished jobs kept with their files; the oldest is dropped past that
};

// A mesh for the page: positions as float32, faces as uint32, and an index map (a model's vertices to
// its file's vertex ids; a sphere's to its model's vertices), as one little-endian buffer:
// uint32 V, F, M; float32 x, y, z per vertex; uint32 a, b, c per face; uint32 per map entry.
std::string mesh_blob(const std::vector<Vec3>& V, const std::vector<Tri>& F, const std::vector<int32_t>& map);

class Workbench {
 public:
  Workbench(std::filesystem::path work_dir, WorkbenchLimits limits, Exec exec);
  ~Workbench();  // cancels running jobs and waits for them

  // Reads and validates a model. Throws mm::ReadError / mm::InputError with the CLI's message (`name` in
  // place of the stored path). Returns {id, name, vertices, faces, warnings}.
  nlohmann::json open_model(const std::filesystem::path& path, const std::string& name);
  // Stores an uploaded file (its name reduced by safe_file_name; the extension picks the reader) and
  // opens it.
  nlohmann::json upload_model(const std::string& name, const std::string& bytes);
  std::string model_mesh(const std::string& id) const;  // mesh_blob of the validated mesh, map to file ids

  // Starts a morph of two models with a feature JSON ({"pairs": [...]}, file vertex ids) and options
  // (frames, interpolation, topology, glb_keys). Returns the job id. Throws mm::InputError when a model
  // is unknown, an option is bad, or `limits.jobs` jobs are running.
  std::string start_job(const nlohmann::json& request);
  // {id, state: running|done|failed|cancelled, stage, fraction, error}. Throws for an unknown id.
  nlohmann::json job_status(const std::string& id) const;
  // Waits until the job's status differs from `seen` (a previous job_status) or `timeout_ms` pass.
  nlohmann::json wait_job(const std::string& id, const nlohmann::json& seen, int timeout_ms) const;
  void cancel_job(const std::string& id);
  // A stage view (mesh_blob): coarse_source, coarse_target, unwarped_source, unwarped_target,
  // sphere_source, sphere_target (after the warp), morph (the morph mesh at t = 0).
  std::string job_view(const std::string& id, const std::string& view) const;
  // An output file of a finished job: morph.glb, report.json, features.json, meta_target.obj, or
  // frames.zip (the OBJ frames, archived on first request).
  std::filesystem::path job_file(const std::string& id, const std::string& name);

 private:
  struct Model {
    std::string name;
    std::filesystem::path path;
    TriMesh mesh;
    std::vector<int32_t> to_file;
  };
  struct Job;
  void run(std::shared_ptr<Job> job, std::string source, std::string target, MorphOptions opt);
  std::shared_ptr<const Model> model(const std::string& id) const;
  std::shared_ptr<Job> job(const std::string& id) const;
  std::string next_id(const char* prefix);

  std::filesystem::path dir_;
  WorkbenchLimits limits_;
  Exec exec_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<const Model>> models_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::vector<std::string> model_order_, job_order_;
  int64_t counter_ = 0;
};

}  // namespace mm
