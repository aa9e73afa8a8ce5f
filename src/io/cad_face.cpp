// Planar faces of CAD files: the extension test here, the reading in the Gmsh module medmesh_cad
// (cad_face_gmsh.cpp), loaded with dlopen on the first call. Linking Gmsh into every program
// would load OpenCASCADE, FLTK and about 90 shared libraries at each start, also for JSON faces.
//
// The module is looked for next to the running executable (libmedmesh_cad.so), then at the path
// where the build put it (MEDMESH_CAD_MODULE).
#include "io/cad_face.hpp"

#include "core/module_loader.hpp"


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
  // The module's entry point returns the table of functions.
  using Entry = const detail::CadBackend* (*)();
  const ModuleSymbol m = load_module_symbol(MEDMESH_CAD_MODULE, detail::kCadBackendSymbol);
  LoadedBackend out;
  if (m.symbol) out.backend = reinterpret_cast<Entry>(m.symbol)();
  else out.error = m.error;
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
