// The plain call between meshing/kernel_mesher.cpp and the Gmsh surface-mesh module
// (meshing/gmsh_surface_module.cpp, libmedmesh_gmsh_surface.so). No Gmsh type here.
//
// The module meshes every face of a BREP file in 2D with Gmsh, with a fixed number of nodes on
// chosen curves (Gmsh's transfinite curves), in a forked child process with a timeout: Gmsh 4.8's
// mesher can crash or loop, and the caller's Gmsh state (the model its solids read) stays as it is.
#pragma once
#include <string>
#include <vector>

namespace medmesh::meshing::detail {

struct GmshSurfaceInput {
  std::string brep_path;        ///< fragmented kernels (subdivide::KernelModel::brep_path)
  double size = 1;              ///< Mesh.MeshSizeMax (absolute)
  std::vector<int> curves;      ///< curve tags with a fixed node count
  std::vector<int> curve_nodes; ///< distinct nodes on each of them, end vertices included
  int algorithm = 6;             ///< Mesh.Algorithm (6 Frontal-Delaunay, 5 Delaunay, 1 MeshAdapt)
  double curvature = 20;         ///< Mesh.MeshSizeFromCurvature: elements per 2 pi (0: off)
  /// > 0: sizes at the model's points from the curvature of the faces around them, 2 pi R / this
  /// (R from Gmsh's principal curvatures on a grid of each face; at least size / 50), used with
  /// Mesh.MeshSizeFromPoints. 0: off. (Gmsh 4.8's own curvature sizing crashes on some faces.)
  double points_per_circle = 0;
  /// With points_per_circle: > 0 takes the curved faces' chords from a volume budget instead (the
  /// faceted kernels keep their volume within this share; geometry/curvature_size.hpp), between
  /// min_points_per_circle and points_per_circle per circle. 0: points_per_circle alone.
  double volume_tolerance = 0;
  double min_points_per_circle = 8;
  double timeout_seconds = 120;
};

struct GmshSurfaceOutput {
  int code = 0;                      ///< 0 ok; otherwise `message` says why
  std::string message;
  std::vector<long> node_tags;       ///< Gmsh node tags
  std::vector<double> xyz;           ///< 3 per node
  std::vector<int> faces;            ///< face tags, each with its triangles:
  std::vector<std::vector<long>> face_triangles;  ///< 3 node tags per triangle (Gmsh's orientation)
  std::vector<int> curve_tags;       ///< every curve, each with its nodes in order along it:
  std::vector<std::vector<long>> curve_chain;     ///< distinct node tags, from one end to the other
  std::vector<int> curve_closed;     ///< 1 if the chain closes on itself (first node follows last)
};

/// Symbol of the module's entry point, a `void (*)(const GmshSurfaceInput&, GmshSurfaceOutput&)`
/// that never throws.
inline constexpr const char* kGmshSurfaceEntrySymbol = "medmesh_gmsh_surface_run";
using GmshSurfaceEntry = void (*)(const GmshSurfaceInput&, GmshSurfaceOutput&);

}  // namespace medmesh::meshing::detail
