// The mesh data structure shared by the 2D and 3D meshers and by every writer.
//
// Linear elements only. Node ordering of every cell type is Gmsh's (which equals VTK's for the
// linear types used here except the prism, whose VTK wedge order is 0 2 1 3 5 4): quads counter-clockwise seen from +z in 2D; hexes bottom face then
// top face; prisms bottom triangle then top; pyramids base quad then apex; tets as in Gmsh.
// Cells carry the kernel they belong to (the physical group of the volume/surface); boundary
// facets (line segments in 2D, triangles/quads in 3D) carry the object (CAD) entity they lie on.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec.hpp"

namespace medmesh::meshing {

/// Name of this library layer (used by the CLI's --version).
std::string_view layer_name();

enum class CellType : std::uint8_t { Line2, Tri3, Quad4, Tet4, Hex8, Prism6, Pyramid5 };
/// Number of nodes of a cell type.
int node_count(CellType t);
/// Topological dimension of a cell type (1 for lines, 2 for tris/quads, 3 for volumes).
int cell_dimension(CellType t);
std::string_view to_string(CellType t);

/// How the cells of a kernel were made (3D meshes): written as the .vtu cell data `scheme`
/// (the numeric value) and in reports (to_string).
enum class MeshScheme : std::uint8_t { Unspecified = 0, Sweep = 1, Mapped = 2, Tet = 3 };
std::string_view to_string(MeshScheme s);

/// An unstructured mixed mesh: nodes, cells (the elements of the mesh's own dimension) and
/// boundary facets. Connectivity is stored flat: cell c uses cell_nodes[cell_offsets[c] ..
/// cell_offsets[c + 1]).
struct Mesh {
  int dimension = 2;                  ///< 2: cells are quads/tris in the z = 0 plane; 3: volumes
  std::vector<Vec3> nodes;

  std::vector<CellType> cell_types;
  std::vector<int> cell_offsets{0};
  std::vector<int> cell_nodes;
  std::vector<int> cell_kernel;       ///< kernel id (>= 0) of every cell

  std::vector<CellType> facet_types;
  std::vector<int> facet_offsets{0};
  std::vector<int> facet_nodes;
  std::vector<int> facet_entity;      ///< object (CAD) entity id of every boundary facet

  /// Optional names: kernel_names[k] for kernel k (e.g. "kernel 3 (mapped)"); may be empty.
  std::vector<std::string> kernel_names;
  /// Optional: kernel_schemes[k] for kernel k (Unspecified where absent).
  std::vector<MeshScheme> kernel_schemes;
  MeshScheme scheme_of_kernel(int k) const {
    return k >= 0 && static_cast<std::size_t>(k) < kernel_schemes.size() ? kernel_schemes[static_cast<std::size_t>(k)]
                                                                          : MeshScheme::Unspecified;
  }

  int add_node(Vec3 p) { nodes.push_back(p); return static_cast<int>(nodes.size()) - 1; }
  /// \pre nodes.size() == node_count(t), every id a valid node.
  int add_cell(CellType t, std::span<const int> ids, int kernel);
  int add_facet(CellType t, std::span<const int> ids, int entity);

  std::size_t num_cells() const { return cell_types.size(); }
  std::size_t num_facets() const { return facet_types.size(); }
  std::span<const int> cell(std::size_t c) const {
    return {cell_nodes.data() + cell_offsets[c], cell_nodes.data() + cell_offsets[c + 1]};
  }
  std::span<const int> facet(std::size_t f) const {
    return {facet_nodes.data() + facet_offsets[f], facet_nodes.data() + facet_offsets[f + 1]};
  }
  /// Number of distinct kernel ids (max + 1).
  int num_kernels() const;
  /// Sorted distinct object entity ids of the facets.
  std::vector<int> facet_entities() const;
};

}  // namespace medmesh::meshing
