// Checks of an assembled 3D mesh (issue 5, item 6): one node numbering without duplicates, every
// interior face shared by exactly two cells, the boundary faces of the cells exactly the boundary
// facets, every cell in a kernel. Faces are matched by their sorted node ids (cell_topology.hpp),
// so a hanging node or a quad meeting two triangles shows up as open faces.
#pragma once
#include <cstddef>

#include "meshing/mesh.hpp"

namespace medmesh::meshing {

struct AssemblyCheck {
  std::size_t duplicate_nodes = 0;    ///< nodes within the tolerance of an earlier node
  std::size_t unused_nodes = 0;       ///< nodes used by no cell
  std::size_t interior_faces = 0;     ///< cell faces shared by exactly two cells
  std::size_t boundary_faces = 0;     ///< cell faces of exactly one cell
  std::size_t non_manifold_faces = 0; ///< cell faces of more than two cells
  std::size_t open_faces = 0;         ///< boundary faces with no facet on them
  std::size_t stray_facets = 0;       ///< facets that are not a boundary face (interior or no face)
  std::size_t duplicate_facets = 0;   ///< facets on a face already covered by another facet
  std::size_t cells_without_kernel = 0;  ///< cell_kernel missing or negative
  bool valid() const {
    return duplicate_nodes == 0 && unused_nodes == 0 && non_manifold_faces == 0 && open_faces == 0 &&
           stray_facets == 0 && duplicate_facets == 0 && cells_without_kernel == 0;
  }
};

/// Checks `m` as described above; nodes closer than `node_tolerance` count as duplicates.
/// \pre m.dimension == 3. \throw InvalidArgument otherwise or for a cell that is not a volume.
AssemblyCheck check_assembly(const Mesh& m, double node_tolerance);

}  // namespace medmesh::meshing
