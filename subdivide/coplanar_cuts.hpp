// Coplanar cut merging for the medial decomposition (solid_decomposition.hpp): planar cuts planned
// for different regions that lie in one plane and overlap (the feet of two ribs that cross on a
// plate: each rib's cut one radius above the plate runs on through the crossing, a little wider
// than its rib) become one planar face, their union. Applied one by one, the overlapping faces
// imprint each other's edges on the kernels' faces: strips as narrow as the cuts' overshoot
// (5% of the thickness) that no source face of a sweep can be quad-meshed on.
// Before that, parallel cuts whose planes are closer than the larger of their two radii and that
// overlap seen along their normal are moved onto one plane, that of the thicker region (ribs of
// different thickness crossing: their feet cuts would otherwise cross each other's region at two
// heights, a slab between them). A cut moved so is still at least its own radius inside its region.
// Merged cuts are sections (CutSheet::section): the polygon's part inside the solid.
#pragma once
#include <functional>
#include <vector>

#include "subdivide/occ_cuts.hpp"

namespace medmesh::subdivide {

struct CoplanarCutOptions {
  /// Two planes are parallel when their unit normals agree within this (1 - |cos|). Default 1e-9.
  double parallel_tolerance = 1e-9;
  /// Two parallel planes are one when their offsets differ by at most this (absolute). Must be > 0.
  double distance_tolerance = 1e-9;
  /// Move parallel overlapping cuts closer than the larger radius onto one plane. Default true.
  bool snap = true;
};

/// A planned cut with the radius of the region it isolates (half the region's thickness: the cut
/// lies that far inside the region's rim).
struct PlannedCut {
  CutSheet sheet;
  double radius = 0;
};

/// Result of merge_coplanar_cuts.
struct CoplanarCutResult {
  std::vector<CutSheet> cuts;  ///< the cuts after merging (unmerged ones unchanged, in their order)
  /// For each of `cuts`: the indices of the input cuts it stands for (one, or a merged group's).
  std::vector<std::vector<std::size_t>> members;
  int snapped = 0;             ///< cuts moved onto a parallel plane
  int merged = 0;              ///< input cuts that became part of a merged section
  int sections = 0;            ///< merged sections made
};

/// Merges the straight cuts (CutSheet::straight: a segment extruded, a planar rectangle) of `cuts`
/// that lie in one plane and overlap or touch into one section polygon per connected group (when
/// the group's union is one polygon without holes; else the group is left as it is). Curved and
/// closed cuts, caps and sections are passed through. `inside` says whether a point is inside the
/// solid: a snapped cut whose centre would leave the solid is not moved.
/// \pre options.distance_tolerance > 0; each straight cut has two distinct directrix points and an
///      extrusion not along them.
/// \throw InvalidArgument if options.distance_tolerance <= 0.
CoplanarCutResult merge_coplanar_cuts(const std::vector<PlannedCut>& cuts, const std::function<bool(const Vec3&)>& inside,
                                      const CoplanarCutOptions& options);

}  // namespace medmesh::subdivide
