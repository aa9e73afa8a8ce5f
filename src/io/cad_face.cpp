// Planar faces of CAD files: the extension test here, the reading in the Gmsh module medmesh_cad
// (cad_face_gmsh.cpp), loaded with dlopen on the first call. Linking Gmsh into every program
// would load OpenCASCADE, FLTK and about 90 shared libraries at each start, also for JSON faces.
//
// The module is looked for next to the running executable (libmedmesh_cad.so), then at the path
// where the build put it (MEDMESH_CAD_MODULE).
#include "io/cad_face.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>
#include <string>
#include <system_error>

#include "core/errors.hpp"
#include "io/cad_backend.hpp"

#ifndef MEDMESH_CAD_MODULE
#define MEDMESH_CAD_MODULE "libmedmesh_cad.so"
#endif

namespace medmesh {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct LoadedBackend {
  const detail::CadBackend* backend = nullptr;
  std::string error;  // why it could not be loaded
};

LoadedBackend load_backend() {
  namespace fs = std::filesystem;
  const fs::path built = MEDMESH_CAD_MODULE;
  std::vector<std::string> candidates;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / built.filename()).string());
  candidates.push_back(built.string());
  LoadedBackend out;
  for (const std::string& path : candidates) {
    if (!fs::exists(path, ec)) continue;
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      out.error = why ? why : path;
      continue;
    }
    using Entry = const detail::CadBackend* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, detail::kCadBackendSymbol));
    if (!entry) {
      out.error = path + " has no " + detail::kCadBackendSymbol;
      continue;
    }
    out.backend = entry();
    return out;
  }
  if (out.error.empty()) out.error = "not found (looked for " + built.filename().string() + " next to the program and at " + built.string() + ")";
  return out;
}

const detail::CadBackend& backend() { return detail::cad_backend(); }

}  // namespace

const detail::CadBackend& detail::cad_backend() {
  static const LoadedBackend loaded = load_backend();  // once, thread-safe
  if (!loaded.backend) throw InternalError("cannot load the CAD reader module (Gmsh): " + loaded.error);
  return *loaded.backend;
}

bool is_cad_file(const std::string& path) {
  static const char* const known[] = {".step", ".stp", ".brep", ".brp", ".igs", ".iges"};
  std::string ext = lower(std::filesystem::path(path).extension().string());
  return std::find(std::begin(known), std::end(known), ext) != std::end(known);
}

Face read_cad_face(const std::string& path, int face_tag, const CadFaceOptions& options, std::vector<double>* frame) {
  return backend().read_cad_face(path, face_tag, options, frame);
}

std::vector<int> planar_face_tags(const std::string& path) { return backend().planar_face_tags(path); }

}  // namespace medmesh
