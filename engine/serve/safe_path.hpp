// Paths a client names, kept inside a root folder: the workbench server (metamorph serve) reads files only
// under its --root. A client path is relative, has no ".." component, and after every symlink is
// resolved it still lies under the root.
#pragma once
#include <filesystem>
#include <string>

namespace mm {

// The existing file or folder `rel` names under `root` (canonical). Throws mm::InputError naming the path
// and the reason: absolute, a ".." component, not found, or outside the root once symlinks are resolved.
std::filesystem::path resolve_under_root(const std::filesystem::path& root, const std::string& rel);

// A client-supplied file name reduced to a safe base name: its last path component, characters other
// than letters, digits, '.', '-' and '_' replaced by '_', no leading dot. Empty if nothing is left.
std::string safe_file_name(const std::string& name);

}  // namespace mm
