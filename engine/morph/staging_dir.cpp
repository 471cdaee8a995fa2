#include "engine/morph/staging_dir.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

#include "engine/core/error.hpp"

namespace mm {
namespace fs = std::filesystem;

namespace {

// parent/.NAME<suffix>, built piecewise: GCC 12 warns (-Wrestrict, a false positive) on "." + string.
fs::path hidden_sibling(const fs::path& p, const std::string& suffix) {
  std::string name = ".";
  name += p.filename().string();
  name += suffix;
  return p.parent_path() / name;
}

// The process id in NAME after `prefix` (digits, then '-' or the end), or 0.
pid_t owner(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return 0;
  const size_t at = prefix.size(), end = name.find_first_not_of("0123456789", at);
  if (end == at || (end != std::string::npos && name[end] != '-')) return 0;
  return static_cast<pid_t>(std::strtol(name.c_str() + at, nullptr, 10));
}

bool dead(pid_t pid) { return pid > 0 && kill(pid, 0) != 0 && errno == ESRCH; }

// What runs into the same folder left when they were killed (their process is gone): staging folders
// are removed, and a previous result that a commit had moved aside is put back if the folder is missing.
void clear_remains(const fs::path& final_path) {
  const std::string stem = hidden_sibling(final_path, "").filename().string();
  std::error_code ec;
  std::vector<fs::path> tmp, old;
  for (const fs::directory_entry& e : fs::directory_iterator(final_path.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (dead(owner(name, stem + ".tmp-"))) tmp.push_back(e.path());
    if (dead(owner(name, stem + ".old-"))) old.push_back(e.path());
  }
  for (const fs::path& p : tmp) fs::remove_all(p, ec);
  for (const fs::path& p : old) {
    if (!fs::exists(final_path, ec)) fs::rename(p, final_path, ec);
    if (fs::exists(p, ec)) fs::remove_all(p, ec);
  }
}

}  // namespace

StagingDir::StagingDir(const fs::path& final_path) : final_(fs::absolute(final_path)) {
  static std::atomic<int> counter{0};
  const fs::path parent = final_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
  clear_remains(final_);
  tmp_ = hidden_sibling(final_, ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(tmp_, ec);
  fs::create_directories(tmp_, ec);
  if (ec) throw Error(tmp_.string() + ": cannot create folder: " + ec.message());
}

StagingDir::~StagingDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void StagingDir::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(final_)) {
    old = hidden_sibling(final_, ".old-" + std::to_string(getpid()));
    fs::remove_all(old, ec);
    fs::rename(final_, old, ec);
    if (ec) throw Error(final_.string() + ": cannot replace the previous output: " + ec.message());
  }
  fs::rename(tmp_, final_, ec);
  if (ec) throw Error(final_.string() + ": cannot move the output into place: " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace mm
