// The interface between cad_face.cpp (in medmesh_core) and the Gmsh module medmesh_cad
// (cad_face_gmsh.cpp), which exports `extern "C" const CadBackend* medmesh_cad_backend()`.
// Internal: only these two files include it.
#pragma once
#include <string>
#include <vector>

#include "io/cad_face.hpp"

namespace medmesh::detail {

struct CadBackend {
  Face (*read_cad_face)(const std::string& path, int face_tag, const CadFaceOptions& options,
                        std::vector<double>* frame);
  std::vector<int> (*planar_face_tags)(const std::string& path);
};

/// Name of the entry point of the module.
inline constexpr const char* kCadBackendSymbol = "medmesh_cad_backend";

}  // namespace medmesh::detail
