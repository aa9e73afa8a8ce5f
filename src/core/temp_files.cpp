#include "core/temp_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/errors.hpp"

namespace medmesh {
namespace {

constexpr std::size_t kPathBytes = 4096;
constexpr int kWatchSlots = 64;

// What the signal handler reads: fixed buffers published through atomics (a state written last
// on set-up, first on tear-down), so that it never sees a half-written path.
struct Folder {
  std::atomic<pid_t> owner{0};  // 0: none
  char path[kPathBytes] = {};
};
Folder g_folder;
std::mutex g_folder_mutex;

struct WatchSlot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 in use
  pid_t owner = 0;
  char path[kPathBytes] = {};
};
WatchSlot g_watch[kWatchSlots];

// Unlinks the entries of the folder (plain files: the folder has no subfolders) and the folder.
void remove_folder_raw(const char* path) noexcept {
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    alignas(8) char buf[4096];
    // Unlinking while reading may skip entries: read again from the start until a pass finds none.
    for (int pass = 0; pass < 8; ++pass) {
      if (::lseek(fd, 0, SEEK_SET) != 0) break;
      int removed = 0;
      for (;;) {
        const ssize_t n = ::getdents64(fd, buf, sizeof buf);
        if (n <= 0) break;
        for (ssize_t off = 0; off < n;) {
          const auto* d = reinterpret_cast<const struct dirent64*>(buf + off);
          off += d->d_reclen;
          const char* name = d->d_name;
          if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
          if (::unlinkat(fd, name, 0) == 0) ++removed;
        }
      }
      if (removed == 0) break;
    }
    ::close(fd);
  }
  ::rmdir(path);
}

void remove_folder_at_exit() {
  if (g_folder.owner.load() != ::getpid()) return;
  std::lock_guard<std::mutex> lock(g_folder_mutex);
  std::error_code ec;
  std::filesystem::remove_all(g_folder.path, ec);
  g_folder.owner.store(0);
}

}  // namespace

std::string temp_file_path(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos)
    throw InvalidArgument("temp_file_path: '" + name + "' is not a plain file name");
  std::lock_guard<std::mutex> lock(g_folder_mutex);
  const pid_t me = ::getpid();
  std::error_code ec;
  if (g_folder.owner.load() != me || !std::filesystem::is_directory(g_folder.path, ec)) {
    g_folder.owner.store(0);
    std::string pattern;
    try {
      pattern = (std::filesystem::temp_directory_path() / ("medmesh-" + std::to_string(me) + "-XXXXXX")).string();
    } catch (const std::exception& e) {
      throw InternalError(std::string("no temporary directory: ") + e.what());
    }
    if (pattern.size() >= kPathBytes) throw InternalError("the temporary directory's path is too long: " + pattern);
    char buf[kPathBytes];
    std::memcpy(buf, pattern.c_str(), pattern.size() + 1);
    // Signals wait from the folder's creation until it is published: one in between would find
    // no folder to remove and leave it behind.
    sigset_t block, before;
    sigemptyset(&block);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
    pthread_sigmask(SIG_BLOCK, &block, &before);
    const bool made = ::mkdtemp(buf) != nullptr;
    const int err = errno;
    if (made) {
      std::memcpy(g_folder.path, buf, std::strlen(buf) + 1);
      g_folder.owner.store(me);
    }
    pthread_sigmask(SIG_SETMASK, &before, nullptr);
    if (!made) throw InternalError("cannot create a temporary folder " + pattern + ": " + std::strerror(err));
    static const bool registered = std::atexit(remove_folder_at_exit) == 0;
    (void)registered;
  }
  return std::string(g_folder.path) + "/" + name;
}

TempFileWatch::TempFileWatch(const std::string& path) {
  if (path.size() >= kPathBytes) return;
  for (int k = 0; k < kWatchSlots; ++k) {
    int expected = 0;
    if (!g_watch[k].state.compare_exchange_strong(expected, 1)) continue;
    g_watch[k].owner = ::getpid();
    std::memcpy(g_watch[k].path, path.c_str(), path.size() + 1);
    g_watch[k].state.store(2);
    slot_ = k;
    return;
  }
}

TempFileWatch::~TempFileWatch() {
  if (slot_ >= 0) g_watch[slot_].state.store(0);
}

void remove_temp_files_now() noexcept {
  const pid_t me = ::getpid();
  for (auto& w : g_watch)
    if (w.state.load() == 2 && w.owner == me) ::unlink(w.path);
  if (g_folder.owner.load() == me) {
    remove_folder_raw(g_folder.path);
    g_folder.owner.store(0);
  }
}

}  // namespace medmesh
