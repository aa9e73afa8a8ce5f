// All-hex meshing of a logical cube by transfinite interpolation (issue 5, item 4: "Mapped hex").
//
// A solid is a logical cube when it has 8 vertices with 3 edges each, 12 edges with two distinct
// end vertices, and 6 faces of 4 edges each (each face one side of the cube). The 4 parallel edges
// of each logical direction get the same interval count (their longest length / size); edge nodes
// are spaced evenly along the edge's polyline and pulled onto the curve (alternate projections on
// its two faces); each side is a 2D transfinite interpolation of its edges projected on its face;
// interior nodes are the 3D transfinite interpolation of the six sides (Gordon & Hall,
// "Construction of curvilinear co-ordinate systems and applications to mesh generation", IJNME
// 7, 1973: the Boolean sum of the face projectors).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "geometry/solid.hpp"
#include "meshing/mesh.hpp"

namespace medmesh::meshing {

struct MappedMeshOptions {
  /// Target element size. \pre > 0.
  double size = 1.0;
  /// Kernel id of every hex. Default 0.
  int kernel = 0;
  /// Nodes to put on given edges (edge id -> points from the edge's v0 to its v1, ends included),
  /// e.g. those of a neighbouring kernel's mesh, so that shared faces can agree: the logical
  /// direction of such an edge takes its interval count. Empty (default): even spacing everywhere.
  std::map<int, std::vector<Vec3>> edge_nodes;
};

/// Why `solid` is not a logical cube, or empty if it is.
std::string logical_cube_problem(const Solid& solid);

/// Hex8 cells of kernel options.kernel; Quad4 boundary facets oriented outward, tagged with the
/// solid's face ids.
/// \pre solid.geometry set (closest points on faces).
/// \throw InvalidArgument for a size <= 0.
/// \throw InputError if the solid is not a logical cube (the message says why).
/// \throw InternalError if a hex comes out inverted (the interpolation folds on a strongly curved side).
Mesh mapped_mesh(const Solid& solid, const MappedMeshOptions& options = {});

}  // namespace medmesh::meshing
