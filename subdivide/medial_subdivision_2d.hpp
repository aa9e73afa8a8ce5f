// Subdivision of a face into meshable kernels from its medial axis, after Tam & Armstrong,
// "2D finite element mesh generation by medial axis subdivision" (1991), and the kernel
// subdivision of Price, Stops & Butlin's medial object paper (IMR 1995).
//
// Cuts, each a chord between the two touching points of the maximal disc at a point of a primary
// medial edge (so it crosses the medial axis at right angles where the boundary is symmetric):
//  - branch cuts: at every medial vertex of degree >= 3, one radius along each primary edge
//    leaving it (continued through degree-2 vertices);
//  - reflex cuts: at the medial vertices where the disc touches a reflex corner and the edge
//    beyond it (the corner's normal cuts), which take the place of a branch cut between them and
//    the branch vertex;
//  - constriction cuts: at local minima of the radius along a primary edge (toolkit
//    `constrictions`), where the radius dips by more than `constriction_dip`;
//  - end cuts: across the disc at a leaf with positive radius whose disc touches the boundary at
//    both ends of its diameter (the ends of a slot);
//  - turning cuts: along a primary edge whose direction turns by more than `max_turning` between
//    two cuts (annuli, bends), so kernels stay simple and well shaped;
//  - sharp cuts: across the flap of a sharp convex corner at geometrically shrinking radii, so the
//    wedge becomes mapped strips and a small tip.
// Cuts closer than `merge_distance` radii along the medial axis are merged. The regions of the
// resulting planar graph are traced; a region with a hole or a repeated cut gets a cut in the
// middle of its longest medial edge piece, and a region with fewer than three usable corners
// (a disc, a half disc) gets a core: a quadrilateral inside joined by four spokes to its
// boundary (an O-grid). Logical corners are chosen per kernel among its nodes to best match the
// ideal angle of its scheme (4 sides mapped, 3, 5, 6 midpoint subdivision).
#pragma once
#include <functional>
#include <string>

#include "medial/medial_object.hpp"
#include "subdivide/kernels_2d.hpp"

namespace medmesh::subdivide {

struct MedialSubdivision2DOptions {
  /// Branch cuts sit this many vertex radii along the medial edges. Default 1 (the paper's rule).
  double branch_offset = 1.0;
  /// Cuts closer than this many (smaller) radii along the medial axis are merged into one.
  /// Default 0.75.
  double merge_distance = 0.75;
  /// A radius minimum is a constriction when it is below this fraction of the smaller end
  /// radius of its medial edge. Default 0.9.
  double constriction_dip = 0.9;
  /// Largest turning (radians) of a medial edge inside one kernel before a turning cut. Default
  /// 100 degrees.
  double max_turning = 100.0 * 3.14159265358979323846 / 180.0;
  /// Cut reflex corners along their normals (below). If false, no cut may continue an edge of a
  /// reflex corner, and each reflex corner is cut later, by the region repair, once along the medial
  /// edge that best bisects its angle. Default true.
  bool reflex_normal_cuts = true;
  /// Reflex corners with an interior angle (degrees) at least this get two cuts, along the normals
  /// of their two edges; milder ones get one cut between the normals. Default 250.
  double two_cut_reflex_angle = 250.0;
  /// A reflex corner whose angle (degrees) inside a kernel exceeds this gets a repair cut. Default 220
  /// (milder ones stay on a side: its quads share the angle).
  double max_reflex_angle = 220.0;
  /// Cuts meeting the boundary at less than this angle (degrees) are refused. Default 25.
  double min_cut_angle = 25.0;
  /// A cut whose ends are together closer to an existing cut's ends than this fraction of the
  /// shorter one's length is refused (it would leave a sliver). Default 0.4.
  double sliver_ratio = 0.4;
  /// Cuts run along the two spokes of the disc (from its centre to the touching points, each
  /// normal to its boundary entity) instead of the straight chord. Default false.
  bool spokes = false;
  /// A cut end closer to an object vertex than this fraction of the cut's length moves onto the
  /// vertex. Default 0.05.
  double vertex_snap = 0.05;
  /// Convex corners sharper than this (degrees) get cuts across their flap where the radius is
  /// sharp_ratio^k times the radius at the flap's other end, down to sharp_tip. Defaults 25, 0.55, 0.12.
  double sharp_corner_angle = 25.0;
  double sharp_ratio = 0.55;
  double sharp_tip = 0.12;
  /// A region whose logical corners include one at or above this angle (degrees) while fewer than
  /// three of its nodes are below it gets an O-grid core instead. Default 140.
  double good_corner_angle = 140.0;
  /// Interior angles (degrees) at or above this are never logical corners. Default 160.
  double max_corner_angle = 160.0;
  /// Rounds of region repair (extra cuts, cores) before giving up. Default 8.
  int max_repair_rounds = 8;
};

/// Statistics for reports.
struct MedialSubdivision2DStats {
  int branch_cuts = 0, reflex_cuts = 0, constriction_cuts = 0, end_cuts = 0, turning_cuts = 0;
  int repair_cuts = 0, cores = 0, sharp_cuts = 0;
};

/// Subdivides the face of a 2D medial object into kernels with 3 to 6 logical sides.
/// \pre `mo` is the full medial axis of a valid face (compute_medial_axis_2d), mo.face set.
/// \throw InternalError if the regions cannot be made simple kernels (names the region).
Subdivision2D subdivide_face(const MedialObject& mo, const MedialSubdivision2DOptions& options = {},
                             MedialSubdivision2DStats* stats = nullptr);

}  // namespace medmesh::subdivide
