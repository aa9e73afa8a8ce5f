// The interface between cad_face.cpp (in medmesh_core) and the Gmsh module medmesh_cad
// (cad_face_gmsh.cpp, cad_solid_gmsh.cpp), which exports
// `extern "C" const CadBackend* medmesh_cad_backend()`. Internal: included by cad_face.cpp (which
// loads the module), solid_reader.cpp and the module's own files.
#pragma once
#include <string>
#include <vector>

#include "io/cad_face.hpp"
#include "io/solid_reader.hpp"

namespace medmesh::detail {

struct CadBackend {
  Face (*read_cad_face)(const std::string& path, int face_tag, const CadFaceOptions& options,
                        std::vector<double>* frame);
  std::vector<int> (*planar_face_tags)(const std::string& path);
  /// Every solid of a STEP/BREP/IGES file (io/solid_reader.hpp, read_solids).
  std::vector<Solid> (*read_cad_solids)(const std::string& path, const SolidReadOptions& options);
};

/// The loaded module (dlopen on the first call). \throw InternalError if it cannot be loaded.
const CadBackend& cad_backend();

/// Name of the entry point of the module.
inline constexpr const char* kCadBackendSymbol = "medmesh_cad_backend";

}  // namespace medmesh::detail
