// Recognition of mappable solids (issue 5, item 1: "mappable ones (six logical sides, near-right
// corners)"): a solid whose topology is a cube's (8 vertices of three edges each, 12 edges, 6 faces of
// four edges each) and whose corners are close enough to right angles for a transfinite map of the
// unit cube onto it to give good hexes. This is the "mapping" scheme of the hex-meshing literature
// (e.g. the mapped/submapped schemes of Cubit; transfinite interpolation after Gordon & Hall,
// "Construction of curvilinear co-ordinate systems and applications to mesh generation", IJNME 1973).
//
// Works on the Solid data structure only (topology and edge polylines). No Gmsh type appears here.
#pragma once
#include <array>
#include <string>

#include "geometry/solid.hpp"

namespace medmesh::subdivide {

struct MappedRecognitionOptions {
  /// Largest deviation from 90 degrees allowed for the angle between two edges at a corner and for
  /// the dihedral angle along an edge, in degrees. Default 45 (corners between 45 and 135 degrees).
  double max_corner_deviation_degrees = 45;
};

/// The logical cube of a mappable solid. Corners are numbered as the nodes of a Gmsh hex: corner
/// (i, j, k) of the unit cube, 0 = (0,0,0), 1 = (1,0,0), 2 = (1,1,0), 3 = (0,1,0), 4..7 the same at
/// k = 1; right-handed in space ((c1 - c0) x (c3 - c0) points into the solid, towards c4).
struct MappedSpec {
  std::array<int, 8> corners{};    ///< object vertex id at each corner
  /// Object edge id of each logical edge: 0-3 along i (j, k) = (0,0), (1,0), (0,1), (1,1);
  /// 4-7 along j (i, k) = (0,0), (1,0), (0,1), (1,1); 8-11 along k (i, j) = (0,0), (1,0), (0,1), (1,1).
  std::array<int, 12> edges{};
  /// Object face id of each logical side: i = 0, i = 1, j = 0, j = 1, k = 0, k = 1.
  std::array<int, 6> faces{};
  double worst_corner_deviation_degrees = 0;  ///< the largest deviation from 90 degrees measured
};

struct MappedRecognition {
  bool mappable = false;
  MappedSpec spec;       ///< valid when mappable
  std::string reason;    ///< when not mappable: why, on one line
};

/// Finds the logical cube of `solid`, if it has one.
/// \pre solid's topology filled as read_solids gives it (edge polylines from v0 to v1).
MappedRecognition recognise_mapped(const Solid& solid, const MappedRecognitionOptions& options = {});

}  // namespace medmesh::subdivide
