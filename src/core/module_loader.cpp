#include "core/module_loader.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <vector>

namespace medmesh {

ModuleSymbol load_module_symbol(const std::string& built_path, const char* symbol, bool deep_bind) {
  namespace fs = std::filesystem;
  const fs::path built = built_path;
  std::vector<std::string> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / built.filename()).string());
  candidates.push_back(built.string());
  ModuleSymbol out;
  for (const std::string& path : candidates) {
    if (!fs::exists(path, ec)) continue;
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | (deep_bind ? RTLD_DEEPBIND : 0));
    if (!handle) {
      const char* why = ::dlerror();
      out.error = why ? why : path;
      continue;
    }
    if (void* sym = ::dlsym(handle, symbol)) {
      out.symbol = sym;
      out.error.clear();
      return out;
    }
    out.error = path + " has no " + symbol;
  }
  if (out.error.empty())
    out.error = "not found (looked for " + built.filename().string() + " next to the program and at " + built.string() + ")";
  return out;
}

}  // namespace medmesh
