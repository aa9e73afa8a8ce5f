// Tetrahedral meshing of a closed boundary (issue 5, item 4: "Tets"), with a layer of pyramids on
// its quad facets so that a tet region stays conformal with the hex regions it touches.
//
// The volume is meshed by TetGen 1.5 (H. Si, "TetGen, a Delaunay-based quality tetrahedral mesh
// generator", ACM TOMS 41(2), 2015): a constrained Delaunay tetrahedralization of the boundary as a
// piecewise linear complex (`p`), refined to the quality bounds (`q`: radius-edge ratio and minimum
// dihedral angle) and to a volume bound from the target size (`a`), with the boundary kept exactly
// (`Y`: no Steiner point on it). The adapter follows libigl's igl::copyleft::tetgen::tetrahedralize
// in three pieces: our mesh -> tetgenio, tetrahedralize, tetgenio -> our mesh. tetgen.h lives only in
// tetgen_module.cpp, a module (libmedmesh_tetgen.so) that tet_mesher.cpp opens with RTLD_DEEPBIND:
// libgmsh carries a different TetGen under the same symbol names (see detail/tetgen_call.hpp).
//
// Quad facets. TetGen meshes triangles only. Every Quad4 facet of the boundary gets one Pyramid5
// whose base is the quad and whose apex is a new interior node placed inward along the quad's
// normal; TetGen then meshes the volume bounded by the triangle facets and the pyramids' side
// triangles. The quad stays a facet of the result, so a hex mesh on the other side of it connects
// conformally.
//
// Faces shared with hex kernels: a caller that meshes a kernel with tets next to hex kernels passes
// the kernel's whole closed boundary, with the faces it shares with the hex kernels given as the hex
// meshes' Quad4 faces (same nodes, oriented outward from the tet kernel, tagged with any entity id,
// e.g. the shared interface's id). The pyramids sit on them. Those facets are interior to the
// assembled mesh: the caller drops them from the boundary facets when assembling (every interior
// face is then shared by exactly one pyramid and one hex).
#pragma once
#include <atomic>
#include <cstddef>

#include "geometry/solid.hpp"
#include "meshing/mesh.hpp"

namespace medmesh::meshing {

struct TetMeshOptions {
  /// Target edge length inside the volume. 0 (default): no volume bound, the sizes grade from the
  /// boundary facets (TetGen's quality refinement only). Otherwise TetGen bounds the tets' volume by
  /// volume_factor times that of the regular tet of this edge length (size^3 / (6 sqrt 2)); since
  /// the boundary is kept as it is, tets at boundary facets coarser than size stay as large as the
  /// facets require.
  double size = 0;
  /// TetGen's volume bound over the regular tet's volume of edge `size`, > 0. TetGen's tets fall
  /// well under the bound (mean volume about half of it): with 1 their edges average 0.91-0.93 of
  /// the size (a 10 x 6 x 4 box, a cube with a spherical cavity), with 1.4 (default) 1.00 of it,
  /// 0.7x the tets. (Gmsh's tets at the same size average 1.18 of it.)
  double volume_factor = 1.4;
  /// Bound on the radius-edge ratio of the tets (TetGen `q`), > 1. Default 1.5.
  double radius_edge_ratio = 1.5;
  /// Minimum dihedral angle TetGen aims for, in degrees (TetGen `q.../angle`). Default 10. A goal,
  /// not a guarantee: tets at sharp boundary angles can be worse; the stats report the measured minimum.
  double min_dihedral_degrees = 10;
  /// true (default): a pyramid on every Quad4 facet, the quads stay facets of the result.
  /// false: every Quad4 facet is split into two Tri3 facets along its shorter diagonal (the result
  /// then has no quad facet, so it does not connect to a hex mesh on that quad).
  bool pyramids = true;
  /// Kernel id given to every cell. Default 0.
  int kernel = 0;
  /// Safety bound on the number of nodes TetGen may add (TetGen `S`), so that refinement always
  /// ends. 0 (default): max(1e5, 20 times the number of nodes estimated from size and volume).
  long max_steiner_points = 0;
  /// If set (default: none), the caller may set it to true from another thread to withdraw the
  /// call: TetGen is stopped and the call throws Cancelled. It must outlive the call.
  const std::atomic<bool>* cancel = nullptr;
};

/// What one call did, measured on the result.
struct TetMeshStats {
  std::size_t tets = 0;
  std::size_t pyramids = 0;
  std::size_t boundary_nodes = 0;   ///< nodes of the input boundary (kept first, same ids)
  std::size_t added_nodes = 0;      ///< pyramid apexes plus TetGen's interior nodes
  double min_dihedral_degrees = 0;  ///< smallest tet dihedral angle
  double min_tet_scaled_jacobian = 0;
  double min_pyramid_scaled_jacobian = 0;  ///< 1 when there is no pyramid
  double volume = 0;                ///< sum of the cells' volumes
  double seconds = 0;               ///< wall time of the whole call
  double tetgen_seconds = 0;        ///< of which inside TetGen
};

/// Meshes the volume enclosed by boundary's facets with tets (plus one pyramid per quad facet).
/// \pre boundary.dimension == 3; its facets are Tri3 and Quad4 forming one or more closed, manifold,
///      outward-oriented shells (an inner shell, oriented outward from the material, i.e. towards
///      its cavity, bounds a hole); facet_entity holds the CAD face ids. Cells of `boundary`, if any,
///      are ignored.
/// \post The result has dimension 3; its first boundary.nodes.size() nodes are boundary.nodes
///       unchanged; its facets are boundary's facets (same order, nodes, entities; with
///       options.pyramids false the quads are split as documented); cells are Tet4 and Pyramid5 in
///       kernel options.kernel, positively oriented, each facet a face of exactly one cell.
/// \throw InvalidArgument for options out of range (size < 0, radius_edge_ratio <= 1, ...).
/// \throw InputError (one line naming the problem and a node/facet) for a boundary that is empty,
///        open (an edge used by one facet), non-manifold (an edge used by more than two facets),
///        inconsistently oriented, degenerate (repeated node, zero area), enclosing no positive volume,
///        or self-intersecting (found by TetGen), or where a quad's pyramid cannot be placed.
/// \throw InternalError when TetGen fails otherwise or does not keep the boundary.
/// \throw Cancelled when options.cancel turned true while TetGen ran.
/// Not thread safe with respect to other TetGen calls (TetGen keeps global state): one at a time.
Mesh mesh_volume_tets(const Mesh& boundary, const TetMeshOptions& options = {},
                      TetMeshStats* stats = nullptr);

/// Tet mesh of a whole solid from its boundary triangulation (solid.boundary, triangles tagged by
/// the solid's face ids): mesh_volume_tets with options.size = size. The boundary is used as it
/// is: read the solid with SolidReadOptions::mesh_size = size / solid.diagonal() to get boundary
/// triangles of that size.
/// \pre size > 0.
/// \throw as mesh_volume_tets; InvalidArgument for size <= 0.
Mesh mesh_solid_tets(const Solid& solid, double size, const TetMeshOptions& options = {},
                     TetMeshStats* stats = nullptr);

/// The boundary of a solid as a dimension-3 Mesh: solid.boundary.nodes and one Tri3 facet per
/// triangle, tagged with its face id; no cells.
Mesh solid_boundary_mesh(const Solid& solid);

}  // namespace medmesh::meshing
