// metamorph serve [--host H] [--port P] [--root DIR] [--max-upload-mb N] [--jobs N]: the workbench page
// (engine/serve/server.hpp) on a local HTTP server, until Ctrl-C.
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include "cli/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/serve/server.hpp"

namespace mm::cli {
namespace {

namespace fs = std::filesystem;

struct ServeArgs {
  ServeOptions opt;
  std::string root, web = std::string(MM_SOURCE_DIR) + "/engine/serve/web",
                    three = std::string(MM_SOURCE_DIR) + "/node_modules/three";
  int64_t max_upload_mb = 256;
  Exec exec;
};

bool loopback(const std::string& host) { return host == "127.0.0.1" || host == "localhost" || host == "::1"; }

int run(ServeArgs& a) {
  ServeOptions opt = a.opt;
  if (!a.root.empty()) {
    if (!fs::is_directory(a.root)) throw OptionError("--root " + a.root + ": not a folder");
    opt.root = fs::canonical(a.root);
  }
  opt.web_dir = a.web;
  opt.three_dir = a.three;
  if (!fs::is_regular_file(opt.web_dir / "index.html")) throw Error("--web " + a.web + ": no index.html there");
  if (!fs::is_regular_file(opt.three_dir / "build/three.module.js"))
    throw Error("three.js not found in " + a.three + " (scripts/setup installs it with npm ci)");
  opt.max_upload_bytes = a.max_upload_mb << 20;
  std::string tmpl = (fs::temp_directory_path() / "metamorph-serve-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw Error("serve: cannot create a work folder in " + fs::temp_directory_path().string());
  opt.work_dir = tmpl;
  if (!loopback(opt.host))
    std::cerr << "metamorph serve: warning: listening on " << opt.host
              << ", not loopback: anyone who reaches it can upload files and run morphs (no authentication)\n";

  // Ctrl-C and SIGTERM stop the server from a thread that waits for them (blocked in every other thread).
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  int status = 0;
  {
    Server server(opt, a.exec);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&set, &sig);
      server.stop();
    });
    try {
      server.run([&](int port) {
        std::cout << "metamorph serve: http://" << opt.host << ":" << port << "/  (root: "
                  << (opt.root.empty() ? std::string("none") : opt.root.string()) << "; Ctrl-C stops)"
                  << std::endl;
      });
    } catch (const Error& e) {
      std::cerr << "metamorph: error: " << e.what() << "\n";
      status = 1;
    }
    pthread_kill(waiter.native_handle(), SIGUSR1);
    waiter.join();
  }
  fs::remove_all(opt.work_dir);
  return status;
}

Register reg(85, [](CLI::App& app, int* status) {
  auto a = std::make_shared<ServeArgs>();
  CLI::App* sub = app.add_subcommand("serve", "the workbench: a local web page to pick features, run and play morphs");
  sub->add_option("--host", a->opt.host, "address to listen on (anything but loopback draws a warning)")
      ->capture_default_str();
  sub->add_option("--port", a->opt.port, "port (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  sub->add_option("--root", a->root, "folder whose model files the page may open (nothing outside it is read)");
  sub->add_option("--max-upload-mb", a->max_upload_mb, "largest upload in MiB")->check(CLI::Range(1, 4096))->capture_default_str();
  sub->add_option("--jobs", a->opt.limits.jobs, "morphs running at once")->check(CLI::Range(1, 64))->capture_default_str();
  sub->add_option("--web", a->web, "folder of the page")->capture_default_str();
  sub->add_option("--three", a->three, "three.js package folder")->capture_default_str();
  add_exec_options(*sub, a->exec);
  sub->callback([a, status] { *status = run(*a); });
});

}  // namespace
}  // namespace mm::cli
