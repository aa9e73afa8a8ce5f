// Element quality metrics and mesh-level quality/conformity reports.
//
// Scaled Jacobians follow the definitions of the Verdict library (Stimpson, Ernst, Knupp, Pébay,
// Thompson, "The Verdict Geometric Quality Library", SAND2007-1751): at each corner the
// determinant of the edge vectors leaving it, divided by the product of their lengths, normalised
// so that the ideal element scores 1; the element's value is the minimum over its corners. Values
// are signed: <= 0 means a degenerate or inverted corner. 2D elements are measured in the xy plane
// (2D meshes lie in z = 0), so a counter-clockwise quad/tri is positive.
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/vec.hpp"
#include "meshing/mesh.hpp"

namespace medmesh::meshing {

/// Quad (nodes counter-clockwise): min over the 4 corners of cross(e_next, e_prev) / (|e_next| |e_prev|)
/// with e_next = p[i+1] - p[i], e_prev = p[i-1] - p[i]. 1 for a rectangle, sin(angle) for a
/// parallelogram, negative when a corner is reflex or the quad is inverted. 0 if an edge has zero length.
double quad_scaled_jacobian(std::span<const Vec3, 4> p);
/// Triangle: min corner value as for quads times 2/sqrt(3), so 1 for an equilateral triangle.
double tri_scaled_jacobian(std::span<const Vec3, 3> p);
/// Tetrahedron (Gmsh order, positive when (p1-p0, p2-p0, p3-p0) is right-handed): Verdict's
/// sqrt(2) det / (max over corners of the product of the 3 edge lengths there); 1 for a regular tet.
double tet_scaled_jacobian(std::span<const Vec3, 4> p);
/// Hexahedron (bottom quad then top quad): min over the 8 corners of the triple product of the
/// three unit edge vectors there (right-handed order). 1 for a box. (Verdict also takes the
/// centroid's principal axes into account; this corner-only variant is never larger at the
/// corners and equals it for parallelepipeds.)
double hex_scaled_jacobian(std::span<const Vec3, 8> p);
/// Prism (bottom triangle counter-clockwise seen from the top, then top triangle): min over the
/// 6 corners of the unit triple product times 2/sqrt(3); 1 for a right prism on an equilateral triangle.
double prism_scaled_jacobian(std::span<const Vec3, 6> p);
/// Pyramid (base quad, normal towards the apex, then apex): min over the 4 base corners of the unit
/// triple product (next base edge, previous base edge, edge to apex) times sqrt(2), capped at 1;
/// 1 for the pyramid with all edges of equal length.
double pyramid_scaled_jacobian(std::span<const Vec3, 5> p);
/// Smallest of the 6 dihedral angles of a tetrahedron, in radians (acos(1/3) for a regular tet,
/// 0 for a flat one). Orientation independent.
double tet_min_dihedral_angle(std::span<const Vec3, 4> p);

/// Scaled Jacobian of cell c of m, dispatching on its type.
/// \pre c < m.num_cells()
/// \throw InvalidArgument for a Line2 cell (no area/volume measure).
double cell_scaled_jacobian(const Mesh& m, std::size_t c);

/// Volume (3D cells) or area (2D cells, in the xy plane) of cell c, signed (positive for a positively
/// oriented cell): the divergence theorem over its faces, each face split into triangles at its
/// centroid (exact for tets, prisms and pyramids with planar faces; for hexes with non-planar faces,
/// the volume of that polyhedron, which neighbouring cells share).
/// \pre c < m.num_cells() \throw InvalidArgument for a Line2 cell.
double signed_cell_volume(const Mesh& m, std::size_t c);

/// Shared edges (2D) / faces (3D) of a mesh's cells, found by sorting facet keys (O(n log n)).
struct ConformityReport {
  std::size_t num_facets = 0;           ///< distinct edges (2D) or faces (3D) of the cells
  std::size_t boundary_facets = 0;      ///< used by exactly one cell
  std::size_t non_manifold_facets = 0;  ///< used by more than two cells
  /// Every edge/face shared by at most two cells.
  bool conforming() const { return non_manifold_facets == 0; }
};

/// Conformity of the cells of m: edges of 2D cells, faces of 3D cells (a quad face meeting two
/// triangles, or a hanging node, shows up as boundary facets).
/// \throw InvalidArgument if a cell's dimension differs from m.dimension.
ConformityReport check_conformity(const Mesh& m);

/// Histogram binning of QualityReport: `bins` equal bins over [lo, hi]; bin i holds values in
/// [lo + i w, lo + (i + 1) w), the last bin also holds hi; values outside go to the end bins.
struct QualityHistogram {
  double lo = -1.0, hi = 1.0;
  std::vector<std::size_t> counts = std::vector<std::size_t>(10, 0);
};

struct QualityReport {
  int dimension = 2;
  std::size_t num_cells = 0;
  std::vector<double> scaled_jacobian;      ///< per cell
  double min_scaled_jacobian = 0;           ///< 0 for an empty mesh
  double mean_scaled_jacobian = 0;
  QualityHistogram histogram;               ///< 10 bins over [-1, 1]
  std::size_t non_positive = 0;             ///< cells with scaled Jacobian <= 0 (or NaN)
  std::size_t boundary_nodes = 0;           ///< nodes on an edge (2D) / face (3D) used by one cell
  /// 2D only: interior nodes (used by a cell, not on the boundary) whose number of incident cells
  /// is not 4 (the irregular vertices of a quad mesh). Empty for 3D meshes.
  std::optional<std::size_t> irregular_interior_nodes;
  ConformityReport conformity;
};

/// Quality of every cell plus the mesh-level summary.
/// \throw InvalidArgument if a cell's dimension differs from m.dimension.
QualityReport quality_report(const Mesh& m);

/// Summary as JSON: {"dimension", "cells", "scaled_jacobian": {"min", "mean", "non_positive",
/// "histogram": {"lo", "hi", "counts"}}, "boundary_nodes", "irregular_interior_nodes" (null in 3D),
/// "conformity": {"facets", "boundary_facets", "non_manifold_facets", "conforming"}}.
/// The per-cell values are left out (they can be millions; the .vtu writer stores them).
nlohmann::json to_json(const QualityReport& r);

}  // namespace medmesh::meshing
