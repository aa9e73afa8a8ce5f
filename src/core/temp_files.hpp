// The process's temporary files: its own folder under the system's temporary directory (the
// kernels' and solids' BREP files of a decomposition, the STEP text of named kernels), plus the
// partial output files written beside their targets, so that an interrupted run (Ctrl-C, a job
// scheduler's SIGTERM) leaves none behind: the command's signal handler calls
// remove_temp_files_now().
#pragma once
#include <string>

namespace medmesh {

/// A path for a temporary file `name` (a plain file name, no folder) in this process's own folder
/// under the system's temporary directory, `medmesh-<pid>-XXXXXX` (mode 0700), created on first use
/// (and again if it was removed). The folder and the files in it are removed at the normal exit of
/// the process that created it, and by remove_temp_files_now().
/// \pre a forked child uses the folder its parent created before the fork, or none: one it creates
///      itself is not removed at its `_exit`.
/// \throw InternalError if the folder cannot be created.
std::string temp_file_path(const std::string& name);

/// While it lives, `path` (a temporary file outside that folder, such as an output's partial file
/// beside its target) is on the list of files remove_temp_files_now() deletes. At most 64 at a
/// time; beyond that, or for a path longer than 4095 bytes, it is not watched.
class TempFileWatch {
 public:
  explicit TempFileWatch(const std::string& path);
  ~TempFileWatch();
  TempFileWatch(const TempFileWatch&) = delete;
  TempFileWatch& operator=(const TempFileWatch&) = delete;

 private:
  int slot_ = -1;
};

/// Deletes the files of the temporary folder, the folder, and the watched files, of this process
/// only (a forked child's call leaves its parent's alone). Async-signal-safe: system calls on fixed
/// buffers only, no allocation and no lock (for a signal handler).
void remove_temp_files_now() noexcept;

}  // namespace medmesh
