// `metamorph serve`: the workbench (engine/serve/workbench.hpp) over HTTP (cpp-httplib), with the page in
// engine/serve/web/ and three.js from node_modules/three. The routes (README, "metamorph serve"):
//   GET  /                          the page; /vendor/three/... three.js
//   GET  /api/info                  limits and whether --root is set
//   GET  /api/files?dir=REL         model files and folders under --root
//   POST /api/models/open           {"path": REL}: open a model under --root
//   POST /api/models?name=FILE      body: the file's bytes (at most --max-upload bytes)
//   GET  /api/models/ID/mesh        the validated mesh (mesh_blob)
//   POST /api/jobs                  {"source", "target", "features", "frames", ...}: start a morph
//   GET  /api/jobs/ID               status; /events: the same as server-sent events until it ends
//   POST /api/jobs/ID/cancel
//   GET  /api/jobs/ID/view/NAME     a stage view (mesh_blob)
//   GET  /api/jobs/ID/files/NAME    morph.glb, report.json, features.json, frames.zip, meta_*.obj
// Every error is a JSON object {"error": message} with a 4xx or 5xx status.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "engine/core/exec.hpp"
#include "engine/serve/workbench.hpp"

namespace mm {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                         // 0: any free port
  std::filesystem::path root;              // empty: no files are opened from disk
  std::filesystem::path web_dir;           // the page (index.html, app.js, style.css)
  std::filesystem::path three_dir;         // node_modules/three
  std::filesystem::path work_dir;          // uploads and job outputs (created; the caller removes it)
  int64_t max_upload_bytes = 256ll << 20;  // larger uploads get 413
  WorkbenchLimits limits;
};

// Serves until stop() is called (from another thread). `ready(port)` is called once listening.
class Server {
 public:
  Server(const ServeOptions& opt, const Exec& exec);
  ~Server();
  void run(const std::function<void(int port)>& ready);
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mm
