#include "engine/serve/server.hpp"

#include <httplib.h>

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/serve/safe_path.hpp"

namespace mm {

namespace fs = std::filesystem;

struct Server::Impl {
  ServeOptions opt;
  Workbench bench;
  httplib::Server http;

  Impl(const ServeOptions& o, const Exec& exec) : opt(o), bench(o.work_dir, o.limits, exec) {}
};

namespace {

void json_reply(httplib::Response& res, const nlohmann::json& j, int status = 200) {
  res.status = status;
  res.set_content(j.dump(), "application/json");
}

void error_reply(httplib::Response& res, int status, const std::string& message) {
  json_reply(res, {{"error", message}}, status);
}

// Runs a handler; mm errors become JSON answers (422 invalid input or option, 400 unreadable, 429 busy, 500
// else, an internal error included).
template <class F>
httplib::Server::Handler guarded(F f) {
  return [f](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const BusyError& e) {
      error_reply(res, 429, e.what());
    } catch (const InputError& e) {
      error_reply(res, 422, e.what());
    } catch (const OptionError& e) {
      error_reply(res, 422, e.what());
    } catch (const ReadError& e) {
      error_reply(res, 400, e.what());
    } catch (const nlohmann::json::exception& e) {
      error_reply(res, 400, std::string("malformed JSON request: ") + e.what());
    } catch (const std::exception& e) {
      error_reply(res, 500, e.what());
    }
  };
}

nlohmann::json body_json(const httplib::Request& req) {
  const nlohmann::json j = nlohmann::json::parse(req.body, nullptr, false);
  if (j.is_discarded()) throw InputError("the request body is not JSON");
  return j;
}

void send_file(httplib::Response& res, const fs::path& path, const std::string& type, const std::string& name) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(name + ": cannot be read");
  std::string data((std::istreambuf_iterator<char>(f)), {});
  res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
  res.set_content(std::move(data), type);
}

std::string content_type(const std::string& name) {
  if (name.size() > 4 && name.substr(name.size() - 4) == ".glb") return "model/gltf-binary";
  if (name.size() > 5 && name.substr(name.size() - 5) == ".json") return "application/json";
  if (name.size() > 4 && name.substr(name.size() - 4) == ".zip") return "application/zip";
  return "application/octet-stream";  // OBJ: not text/plain, which httplib would compress (slowly)
}

}  // namespace

Server::Server(const ServeOptions& opt, const Exec& exec) : impl_(std::make_unique<Impl>(opt, exec)) {
  Impl& s = *impl_;
  httplib::Server& h = s.http;
  Workbench& wb = s.bench;
  h.set_payload_max_length(size_t(opt.max_upload_bytes));
  h.set_read_timeout(60);
  // A status without a body (a route that does not exist, a payload over the limit, a bad request
  // line) still gets a JSON answer.
  h.set_error_handler([limit = opt.max_upload_bytes](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    std::string msg = "HTTP status " + std::to_string(res.status);
    if (res.status == 413)
      msg = req.get_header_value("Content-Type") == "application/x-www-form-urlencoded"
                ? "a form-encoded body is limited to 8 KiB: send the file as application/octet-stream"
                : "the upload is larger than the limit of " + std::to_string(limit) + " bytes";
    if (res.status == 404) msg = "no such resource: " + req.path;
    if (res.status == 400) msg = "bad request";
    error_reply(res, res.status, msg);
  });
  h.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string msg = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      msg = e.what();
    } catch (...) {
    }
    error_reply(res, 500, msg);
  });
  // httplib compresses text/* and application/javascript answers on the fly when the client accepts it,
  // with brotli at its slowest quality: three.js (1.5 MB) then took 10 s to arrive. The scripts go out as
  // application/x-javascript (a JavaScript MIME type that it leaves alone), and big files as binary.
  h.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
  h.set_mount_point("/", opt.web_dir.string());
  h.set_mount_point("/vendor/three", opt.three_dir.string());

  h.Get("/api/info", guarded([&s](const httplib::Request&, httplib::Response& res) {
          json_reply(res, {{"root", !s.opt.root.empty()},
                           {"max_upload_bytes", s.opt.max_upload_bytes},
                           {"jobs", s.opt.limits.jobs}});
        }));
  h.Get("/api/files", guarded([&s](const httplib::Request& req, httplib::Response& res) {
          if (s.opt.root.empty()) throw InputError("no --root was given: there are no files to open");
          const std::string rel = req.has_param("dir") ? req.get_param_value("dir") : "";
          const fs::path dir = rel.empty() ? fs::canonical(s.opt.root) : resolve_under_root(s.opt.root, rel);
          if (!fs::is_directory(dir)) throw InputError("path '" + rel + "': not a folder");
          nlohmann::json entries = nlohmann::json::array();
          for (const auto& e : fs::directory_iterator(dir)) {
            const std::string name = e.path().filename().string();
            if (name.empty() || name[0] == '.') continue;
            const std::string path = rel.empty() ? name : rel + "/" + name;
            try {
              resolve_under_root(s.opt.root, path);  // a symlink out of the root is not listed
            } catch (const InputError&) {
              continue;
            }
            const bool folder = e.is_directory();
            std::string ext = e.path().extension().string();
            std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
            if (!folder && ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl" && ext != ".json")
              continue;
            entries.push_back({{"name", name}, {"path", path}, {"folder", folder}});
          }
          std::sort(entries.begin(), entries.end(),
                    [](const nlohmann::json& a, const nlohmann::json& b) { return a["path"] < b["path"]; });
          json_reply(res, {{"dir", rel}, {"entries", entries}});
        }));
  h.Post("/api/models/open", guarded([&s, &wb](const httplib::Request& req, httplib::Response& res) {
           if (s.opt.root.empty()) throw InputError("no --root was given: files cannot be opened from disk");
           const std::string rel = body_json(req).value("path", std::string());
           const fs::path p = resolve_under_root(s.opt.root, rel);
           if (!fs::is_regular_file(p)) throw InputError("path '" + rel + "': not a file");
           json_reply(res, wb.open_model(p, rel));
         }));
  h.Get("/api/root-file", guarded([&s](const httplib::Request& req, httplib::Response& res) {
          if (s.opt.root.empty()) throw InputError("no --root was given");
          const std::string rel = req.get_param_value("path");
          const fs::path p = resolve_under_root(s.opt.root, rel);
          if (!fs::is_regular_file(p) || p.extension() != ".json") throw InputError("path '" + rel + "': not a JSON file");
          send_file(res, p, "application/json", p.filename().string());
        }));
  h.Post("/api/models", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
           if (!req.has_param("name")) throw InputError("upload: give the file name as ?name=FILE");
           json_reply(res, wb.upload_model(req.get_param_value("name"), req.body));
         }));
  h.Get(R"(/api/models/([A-Za-z0-9]+)/mesh)", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
          res.set_content(wb.model_mesh(req.matches[1]), "application/octet-stream");
        }));
  h.Post("/api/jobs", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
           json_reply(res, {{"id", wb.start_job(body_json(req))}}, 202);
         }));
  h.Get(R"(/api/jobs/([A-Za-z0-9]+))", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
          json_reply(res, wb.job_status(req.matches[1]));
        }));
  h.Post(R"(/api/jobs/([A-Za-z0-9]+)/cancel)", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
           wb.cancel_job(req.matches[1]);
           json_reply(res, wb.job_status(req.matches[1]));
         }));
  h.Get(R"(/api/jobs/([A-Za-z0-9]+)/events)", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
          const std::string id = req.matches[1];
          wb.job_status(id);  // throws for an unknown job: a JSON 422 answer
          auto seen = std::make_shared<nlohmann::json>(nlohmann::json::object());
          res.set_header("Cache-Control", "no-cache");
          res.set_chunked_content_provider("text/event-stream", [&wb, id, seen](size_t, httplib::DataSink& sink) {
            try {
              const nlohmann::json st = wb.wait_job(id, *seen, 15000);
              const bool same = st["version"] == seen->value("version", int64_t(-1));
              const std::string msg = same ? ": keep-alive\n\n" : "data: " + st.dump() + "\n\n";
              *seen = st;
              if (!sink.write(msg.data(), msg.size())) return false;
              if (st["state"] != "running") sink.done();
              return true;
            } catch (const std::exception&) {  // the job was dropped meanwhile
              return false;
            }
          });
        }));
  h.Get(R"(/api/jobs/([A-Za-z0-9]+)/view/([a-z_]+))", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
          res.set_content(wb.job_view(req.matches[1], req.matches[2]), "application/octet-stream");
        }));
  h.Get(R"(/api/jobs/([A-Za-z0-9]+)/files/([a-z_.]+))", guarded([&wb](const httplib::Request& req, httplib::Response& res) {
          const std::string name = req.matches[2];
          send_file(res, wb.job_file(req.matches[1], name), content_type(name), name);
        }));
}

Server::~Server() = default;

void Server::run(const std::function<void(int)>& ready) {
  Impl& s = *impl_;
  int port = s.opt.port;
  if (port == 0) {
    port = s.http.bind_to_any_port(s.opt.host);
    if (port < 0) throw Error("serve: cannot listen on " + s.opt.host);
  } else if (!s.http.bind_to_port(s.opt.host, port)) {
    throw Error("serve: cannot listen on " + s.opt.host + ":" + std::to_string(port) + " (in use?)");
  }
  if (ready) ready(port);
  s.http.listen_after_bind();
}

void Server::stop() { impl_->http.stop(); }

}  // namespace mm
