#include "engine/serve/safe_path.hpp"

#include <cctype>

#include "engine/core/error.hpp"

namespace mm {

namespace fs = std::filesystem;

fs::path resolve_under_root(const fs::path& root, const std::string& rel) {
  const fs::path p(rel);
  if (rel.find('\0') != std::string::npos) throw InputError("path '" + rel + "': contains a NUL byte");
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
    throw InputError("path '" + rel + "': absolute paths are refused (give a path relative to --root)");
  for (const fs::path& part : p)
    if (part == "..") throw InputError("path '" + rel + "': '..' is refused (paths stay under --root)");
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) throw InputError("--root " + root.string() + ": " + ec.message());
  const fs::path full = fs::canonical(base / p, ec);
  if (ec) throw InputError("path '" + rel + "': not found under --root");
  // Under the root once every symlink is resolved: the canonical root is a prefix, component-wise.
  auto b = base.begin();
  auto f = full.begin();
  for (; b != base.end(); ++b, ++f)
    if (f == full.end() || *f != *b)
      throw InputError("path '" + rel + "': leads outside --root (through a symlink)");
  return full;
}

std::string safe_file_name(const std::string& name) {
  std::string base = name.substr(name.find_last_of("/\\") == std::string::npos ? 0 : name.find_last_of("/\\") + 1);
  for (char& ch : base)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '_')) ch = '_';
  while (!base.empty() && base[0] == '.') base.erase(0, 1);
  return base;
}

}  // namespace mm
