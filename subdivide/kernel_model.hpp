// A solid cut into kernels (issue 5): the data structure handed from the medial decomposition
// (subdivide/solid_decomposition.hpp) to the kernel meshers and the assembly (meshing/). Plain
// data; no Gmsh or OCC type appears here.
//
// The kernels live in one OpenCASCADE BREP file, one volume per kernel, fragmented (occ::fragment)
// so that a face shared by two kernels is one face of the file, bounded by shared curves: meshing
// that face once gives both kernels the same mesh. Entity tags are those Gmsh gives on
// `occ.importShapes(brep_path)` + `synchronize()` in a fresh model (so read_solids(brep_path) gives
// one Solid per kernel with the same face ids).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "core/vec.hpp"

namespace medmesh::subdivide {

/// The meshing scheme a kernel is meant for.
enum class KernelScheme { Sweep, Mapped, Tet };
inline const char* to_string(KernelScheme s) {
  return s == KernelScheme::Sweep ? "sweep" : s == KernelScheme::Mapped ? "mapped" : "tet";
}

struct SolidKernel {
  int volume = -1;                       ///< volume tag in brep_path
  KernelScheme scheme = KernelScheme::Tet;
  std::string name;                      ///< e.g. "kernel 2 (sweep)"; also its name in the STEP file
  /// Thin extruded region: the medial face it was isolated around, or -1 (thick/remaining region).
  int medial_face = -1;
  /// Sweep kernels: the two object faces of the input solid the region lies between (-1 if none).
  int source_face = -1, target_face = -1;
  double volume_value = 0;               ///< OCC mass-properties volume of the kernel
  std::string not_sweep;                 ///< why sweep recognition refused it (empty: it is a sweep)
};

struct KernelModel {
  std::string brep_path;                 ///< the fragmented kernels (owned by the caller; a temp file)
  int solid_id = -1;                     ///< volume tag of the input solid in its own file
  double solid_volume = 0;               ///< OCC volume of the input solid (kernels sum to it)
  std::vector<SolidKernel> kernels;
  /// Face tag in brep_path -> face tag of the input solid it is part of. Faces made by the cuts
  /// (interior, shared by two kernels) are absent.
  std::map<int, int> original_face;
};

}  // namespace medmesh::subdivide
