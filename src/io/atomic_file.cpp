#include "io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include "core/errors.hpp"
#include "core/temp_files.hpp"

namespace medmesh {
namespace {

namespace fs = std::filesystem;

std::string temp_name(const std::string& path) {
  std::random_device rd;
  std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd());
  std::ostringstream s;
  s << path << ".tmp-" << ::getpid() << "-" << std::hex << gen();
  return s.str();
}

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw InputError("cannot write " + path + ": " + reason);
}

// Removes the temporary file unless released (after a successful rename).
struct TempGuard {
  std::string name;
  bool armed = true;
  ~TempGuard() {
    if (armed) {
      std::error_code ec;
      fs::remove(name, ec);
    }
  }
};

}  // namespace

void write_file_atomic(const std::string& path, const std::string& contents) {
  if (path.empty()) throw InputError("cannot write an output file with an empty name");
  const fs::path target(path);
  fs::path folder = target.parent_path();
  if (folder.empty()) folder = ".";

  std::error_code ec;
  if (!fs::exists(folder, ec)) fail(path, "folder " + folder.string() + " does not exist");
  if (!fs::is_directory(folder, ec)) fail(path, folder.string() + " is not a folder");
  if (fs::is_directory(target, ec)) fail(path, "it is a folder");

  TempGuard guard{temp_name(path)};
  const TempFileWatch watch(guard.name);  // gone if a signal ends the run before the rename
  {
    errno = 0;
    std::ofstream out(guard.name, std::ios::binary | std::ios::trunc);
    if (!out) {
      const int err = errno;
      fail(path, err ? std::strerror(err) : "cannot create a file in " + folder.string());
    }
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      const int err = errno;
      fail(path, std::string("write failed") + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
    }
    out.close();
    if (out.fail()) fail(path, "closing the file failed");
  }
  fs::rename(guard.name, target, ec);
  if (ec) fail(path, ec.message());
  guard.armed = false;
}

}  // namespace medmesh
