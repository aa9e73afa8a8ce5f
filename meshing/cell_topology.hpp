// Local topology of the linear cell types in Gmsh node order (see mesh.hpp): the edges of 2D cells
// and the faces of 3D cells, and sorted keys that identify a shared edge/face independently of the
// cell it is seen from. Used by the quality/conformity checks and by the writers.
#pragma once
#include <array>
#include <cstdint>
#include <span>

#include "meshing/mesh.hpp"

namespace medmesh::meshing {

/// A face (or an edge, n = 2) of a cell given by local node indices, oriented so that its
/// right-hand normal points out of a positively oriented cell.
struct LocalFacet {
  int n = 0;                   ///< number of nodes: 2 (edge), 3 or 4
  std::array<int, 4> v{};      ///< local node indices, the first n used
};

/// The boundary facets of a cell type: edges of Tri3/Quad4 (edge i runs from node i to i+1),
/// faces of the volume types; for Line2 its two end points as 1-node facets are not provided
/// (empty span).
std::span<const LocalFacet> local_facets(CellType t);

/// Identifies a facet by its sorted global node ids (unused slots -1), so that the same edge or
/// face seen from two cells compares equal. Ordered lexicographically.
struct FacetKey {
  std::array<int, 4> v{-1, -1, -1, -1};
  auto operator<=>(const FacetKey&) const = default;
};

/// The key of a facet with global node ids `ids` (size 1..4).
FacetKey facet_key(std::span<const int> ids);

}  // namespace medmesh::meshing
