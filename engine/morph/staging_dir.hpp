// An output folder that appears whole or not at all: everything is written into a hidden sibling
// folder (.NAME.tmp-PID-N), which commit() renames onto the final path. Destroyed without commit(), it
// removes itself; what a killed process left (its pid no longer runs) is cleared by the next StagingDir
// for the same path.
#pragma once
#include <filesystem>
#include <string>

namespace mm {

class StagingDir {
 public:
  explicit StagingDir(const std::filesystem::path& final_path);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }
  // Renames the staging folder onto the final path, replacing a previous result there.
  void commit();

 private:
  std::filesystem::path final_, tmp_;
  bool committed_ = false;
};

}  // namespace mm
