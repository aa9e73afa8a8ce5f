// Shared by the two files of the CAD module (cad_face_gmsh.cpp, cad_solid_gmsh.cpp): the one
// mutex around Gmsh (a process-wide singleton whose API is not thread-safe), silent
// initialisation, silencing OpenCASCADE's terminal output, checks of a file before OpenCASCADE
// sees it, and Gmsh's exceptions turned into one-line InputErrors. Internal to the module.
#pragma once
#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <vector>

#include <gmsh.h>
#include <omp.h>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "io/input_file.hpp"
#include "io/solid_reader.hpp"

namespace medmesh::gmsh_io {

inline std::recursive_mutex& gmsh_mutex() {
  static std::recursive_mutex m;  // recursive: the solid reader queries its own geometry while reading
  return m;
}

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

inline std::string extension(const std::string& path) { return lower(std::filesystem::path(path).extension().string()); }

// OpenCASCADE's readers print straight to the terminal (syntax errors of a STEP file, version
// notes of a BREP file), whatever Gmsh's own verbosity. Their output goes to /dev/null while a
// file is imported.
class QuietTerminal {
 public:
  QuietTerminal() {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    int null = ::open("/dev/null", O_WRONLY);
    if (null < 0) return;
    out_ = ::dup(1);
    err_ = ::dup(2);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::close(null);
  }
  ~QuietTerminal() {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    if (out_ >= 0) {
      ::dup2(out_, 1);
      ::close(out_);
    }
    if (err_ >= 0) {
      ::dup2(err_, 2);
      ::close(err_);
    }
  }
  QuietTerminal(const QuietTerminal&) = delete;
  QuietTerminal& operator=(const QuietTerminal&) = delete;

 private:
  int out_ = -1, err_ = -1;
};

// Gmsh sets OpenMP's thread count for the whole process (omp_set_num_threads) when it
// initialises and whenever General.NumThreads is set (1 by default, and we ask for 1 while it
// meshes): the count the process had is put back when this goes out of scope, so that medmesh's
// own parallel loops (the medial surface, the 2D medial axis) keep every core after a CAD read.
class KeepOpenMPThreads {
 public:
  KeepOpenMPThreads() : threads_(omp_get_max_threads()) {}
  ~KeepOpenMPThreads() { omp_set_num_threads(threads_); }
  KeepOpenMPThreads(const KeepOpenMPThreads&) = delete;
  KeepOpenMPThreads& operator=(const KeepOpenMPThreads&) = delete;

 private:
  int threads_;
};

// Gmsh 4.8 has no gmsh::isInitialized; initialize() on an initialised Gmsh only warns, and the
// warning is not printed with General.Terminal = 0 (options can be set before initialising).
inline void ensure_gmsh() {
  KeepOpenMPThreads keep;
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 0);
}

[[noreturn]] inline void rethrow_as_input_error(const std::string& path, const std::string& doing) {
  try {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const std::string& e) {
    throw InputError(path + ": " + doing + " (" + one_line(e) + ")");
  } catch (const std::exception& e) {
    throw InputError(path + ": " + doing + " (" + one_line(e.what()) + ")");
  } catch (...) {
    throw InputError(path + ": " + doing);
  }
}

// Checks the file itself before OpenCASCADE sees it: missing, a directory, unreadable, or
// obviously not the format its extension claims.
inline void check_file(const std::string& path) {
  if (!is_cad_file(path)) {
    std::string ext = extension(path);
    throw InputError(path + ": unknown CAD file extension " + (ext.empty() ? std::string("(none)") : "\"" + ext + "\"") +
                     " (expected .step, .stp, .brep, .brp, .igs or .iges)");
  }
  std::ifstream in = open_input_file(path);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.empty()) throw InputError(path + ": the file is empty");
  std::string ext = extension(path);
  if ((ext == ".step" || ext == ".stp") && head.find("ISO-10303-21") == std::string::npos)
    throw InputError(path + ": not a STEP file (no ISO-10303-21 header)");
  if ((ext == ".brep" || ext == ".brp") && head.find("CASCADE Topology") == std::string::npos)
    throw InputError(path + ": not an OpenCASCADE BREP file (no \"CASCADE Topology\" header)");
}

// The file import_file loaded last (path and bytes) and the named model holding it: reading
// several faces of one file (a sweep reads each source face, the interval assignment each sweep's)
// imports it once. A model removed since (gmsh::clear by the solid reader) is imported again.
struct ImportedFile {
  std::string path, bytes, model;
  long count = 0;
};
inline ImportedFile& last_import() {
  static ImportedFile f;  // guarded by gmsh_mutex()
  return f;
}

/// Makes the shapes of `path` Gmsh's current model, importing them unless the file (same bytes)
/// is the one imported last and its model is still there. \pre the caller holds gmsh_mutex().
inline void import_file(const std::string& path) {
  check_file(path);
  std::string bytes = read_input_file(path);
  ImportedFile& last = last_import();
  try {
    ensure_gmsh();
    if (!last.model.empty() && last.path == path && last.bytes == bytes) {
      std::string current;
      try {
        gmsh::model::setCurrent(last.model);
        gmsh::model::getCurrent(current);
      } catch (...) {
      }
      if (current == last.model) return;
    }
    last.path.clear(), last.bytes.clear(), last.model.clear();
    gmsh::clear();
    const std::string model = "medmesh-file-" + std::to_string(++last.count);
    gmsh::model::add(model);
    gmsh::vectorpair out;
    {
      QuietTerminal quiet;
      gmsh::model::occ::importShapes(path, out, false);
      gmsh::model::occ::synchronize();
    }
    last.path = path;
    last.bytes = std::move(bytes);
    last.model = model;
  } catch (...) {
    last.path.clear(), last.bytes.clear(), last.model.clear();
    rethrow_as_input_error(path, "cannot read the CAD file");
  }
  gmsh::vectorpair all;
  gmsh::model::getEntities(all);
  if (all.empty()) throw InputError(path + ": no shapes could be read from the file");
}


/// read_solids for CAD files (cad_solid_gmsh.cpp).
std::vector<Solid> read_cad_solids(const std::string& path, const SolidReadOptions& options);

}  // namespace medmesh::gmsh_io
