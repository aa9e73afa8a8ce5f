// Mesh file writers: Gmsh MSH (4.1 or 2.2 ASCII), VTK XML UnstructuredGrid (.vtu, ASCII) and
// Abaqus/CalculiX input (.inp). Our own code (no gmsh library call), every file written through
// write_file_atomic so that a failure leaves no partial file.
//
// Groups written by every format:
//  - one group per kernel id k present in the cells: Gmsh physical group of the mesh dimension with
//    tag k + 1 named "kernel_<k>"; Abaqus ELSET=KERNEL_<k>; VTK cell data `kernel`;
//  - one group per boundary (CAD) entity id e of the facets: Gmsh physical group of dimension
//    mesh dimension - 1 named "edge_<e>" (2D) / "face_<e>" (3D) (or options.entity_names[e]) with tag
//    (largest kernel id + 2 + index of e among the sorted entity ids), so that no physical tag
//    repeats; Abaqus NSET=EDGE_<e> / FACE_<e> and, in 3D, an element-face *SURFACE of that name.
#pragma once
#include <string>
#include <vector>

#include "meshing/mesh.hpp"

namespace medmesh::meshing {

struct MeshWriteOptions {
  /// Gmsh format version: 4.1 (default) or 2.2.
  double msh_version = 4.1;
  /// Optional physical names of the boundary entities: entity_names[e] for CAD entity e when
  /// present and not empty, else "edge_<e>"/"face_<e>". Used by .msh only (Abaqus names must
  /// stay plain identifiers).
  std::vector<std::string> entity_names;
  /// Significant digits of coordinates; 0 (default) writes the shortest text that reads back to
  /// the same double.
  int precision = 0;
  /// .inp, 3D: also write one element-face *SURFACE per boundary entity (default on).
  bool inp_surfaces = true;
};

/// Writes m to path; the format is chosen by the extension (case-insensitive): .msh, .vtu, .inp.
/// \pre m is consistent: cell_kernel/facet_entity sized like the cells/facets, kernels and entity
///      ids >= 0, node ids in range, every cell of dimension m.dimension and every facet of
///      dimension m.dimension - 1.
/// \throw UsageError for another extension (the message names it) or an unsupported msh_version.
/// \throw InvalidArgument if m violates the precondition.
/// \throw InputError if the file cannot be written (missing or read-only folder); no file is left.
void write_mesh(const std::string& path, const Mesh& m, const MeshWriteOptions& options = {});

/// The individual formats, same contracts as write_mesh (without the extension check).
void write_msh(const std::string& path, const Mesh& m, const MeshWriteOptions& options = {});
void write_vtu(const std::string& path, const Mesh& m, const MeshWriteOptions& options = {});
void write_inp(const std::string& path, const Mesh& m, const MeshWriteOptions& options = {});

/// Checks the precondition of write_mesh. \throw InvalidArgument naming the first violation.
void validate_mesh_for_writing(const Mesh& m);

}  // namespace medmesh::meshing
