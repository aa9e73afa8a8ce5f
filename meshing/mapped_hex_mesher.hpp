// All-hex meshing of a mappable solid (issue 5, item 4: "Mapped hex: transfinite interpolation on
// logical cubes"). The solid's logical cube (subdivide/mapped_recognition.hpp) gets n_i x n_j x n_k
// hexes: nodes along the 12 edges at equal arc-length steps of their polylines, nodes on the 6 sides
// by a Coons patch (bilinearly blended transfinite interpolation of the side's four edges) projected
// onto the exact face, and interior nodes by the trilinearly blended transfinite interpolation of
// the six sides (Gordon & Hall, "Construction of curvilinear co-ordinate systems and applications to
// mesh generation", IJNME 7, 1973; Thompson, Soni & Weatherill, "Handbook of grid generation", ch. 3).
#pragma once
#include <array>
#include <map>
#include <vector>

#include "geometry/solid.hpp"
#include "meshing/mesh.hpp"
#include "subdivide/mapped_recognition.hpp"

namespace medmesh::meshing {

struct MappedHexOptions {
  /// Target element size. \pre > 0. Each logical direction gets max(1, round(L / size)) intervals,
  /// L the mean length of its four edges, unless `intervals` fixes them.
  double size = 1.0;
  /// Intervals along the logical i, j, k directions; 0 (default): from `size`.
  std::array<int, 3> intervals{0, 0, 0};
  /// Kernel id given to every hex. Default 0.
  int kernel = 0;
  /// If > 0 (default 0.0025): while the mesh's volume misses the solid's by more than this
  /// (relative; chords of curved edges and faces cut material off), the logical directions whose
  /// count is free (not fixed by `intervals` or `edge_nodes`) get more intervals, those along which
  /// an edge turns first; at most four rounds. 0: the counts from `size` as they are.
  double volume_tolerance = 0.0025;
  /// Nodes given on some edges (object edge id -> points from the edge's v0 to its v1, ends
  /// included), e.g. those a neighbouring kernel's mesh has there, so that a shared face can agree:
  /// they are used as they are and set the interval count of their logical direction. Default none.
  std::map<int, std::vector<Vec3>> edge_nodes;
};

struct MappedHexStats {
  std::array<int, 3> intervals{};
  double min_scaled_jacobian = 0;
};

/// Maps the logical cube `spec` of `solid` with hexes. Hex8 cells carry options.kernel; boundary
/// Quad4 facets, oriented outwards, carry the object face they lie on.
/// \pre spec = recognise_mapped(solid).spec with mappable true; solid.geometry set.
/// \throw InvalidArgument for size <= 0, a negative interval count or volume tolerance.
/// \throw InputError if given edge nodes (or intervals) of one logical direction disagree on its
///        interval count, or give fewer than 2 points.
/// \throw InternalError if a hex comes out inverted (the caller falls back to tets).
Mesh mapped_hex_mesh(const Solid& solid, const subdivide::MappedSpec& spec, const MappedHexOptions& options = {},
                     MappedHexStats* stats = nullptr);

}  // namespace medmesh::meshing
