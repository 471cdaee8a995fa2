#include "engine/morph/staging_dir.hpp"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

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

}  // namespace

StagingDir::StagingDir(const fs::path& final_path) : final_(fs::absolute(final_path)) {
  static std::atomic<int> counter{0};
  const fs::path parent = final_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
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
