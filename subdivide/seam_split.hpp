// Seams of a sweep path (issue 5, items 1-2): where a solid that is no sweep as a whole is a chain
// of sweeps, as a pipe run (straight, bend, straight) is, the pieces meet at planar cross-sections
// whose boundary is a set of smooth seams: curves between two faces that are tangent there (the
// straight pipe's cylinder and the bend's torus), all in one plane that the faces cross at right
// angles. Cutting the solid by those sections (occ_cuts.hpp, as "section" cuts: the part of a
// polygon in that plane inside the solid, bounded exactly by the solid's surface) leaves pieces
// that sweep_recognition.hpp recognises one by one (translational or rotational), and the kernel
// mesher stacks their meshes. This is the decomposition of a swept volume along its path of the
// sweeping literature (e.g. the "sub-volume" splitting before sweeping in Blacker, "The Cooper
// Tool", 1996), found here from the CAD topology alone.
#pragma once
#include <vector>

#include "geometry/solid.hpp"
#include "subdivide/occ_cuts.hpp"

namespace medmesh::subdivide {

struct SeamSplitOptions {
  /// Two faces are tangent across a seam when their normals agree within this angle (radians) at
  /// every point of the curve, and the faces cross the seam's plane at right angles within it.
  /// Default 1e-3.
  double angle_tolerance = 1e-3;
  /// A curve is planar, and two curves share a plane, within this fraction of the solid's
  /// bounding-box diagonal. Default 1e-6.
  double distance_tolerance = 1e-6;
  /// The section polygon is the convex hull of the seams in their plane grown by this fraction of
  /// its size (so that it holds the curves between their polyline points). Default 0.05.
  double margin = 0.05;
};

/// The section cuts at the smooth planar seams of `solid`, one per plane whose seams form closed
/// loops (the section's whole boundary is seams: no cut across a face), each a CutSheet::section
/// with the grown hull as its directrix, in the order of their first curve; empty if there is none.
/// \pre solid.geometry set (as read_solids gives).
/// \throw InvalidArgument if solid.geometry is null or an option is negative.
std::vector<CutSheet> seam_sections(const Solid& solid, const SeamSplitOptions& options = {});

/// Levels of a prism with steps (a stepped shaft, a shaft with a keyway that runs part of its
/// length, a block with a blind slot): a direction d such that every face of `solid` either is
/// planar across d (normal along d: the ends and the steps) or contains d (its normal across d at
/// every boundary node: the sides), the normals of planar faces tried in order of their total
/// area. The cuts are the sections across d at the heights of the planar faces across d strictly
/// between the two ends (CutSheet::section, a rectangle over the solid's extent grown by `margin`),
/// lowest first: the pieces between them are prisms. Empty if no direction qualifies or it has no
/// such height; at most 16 levels (more: empty).
/// \pre solid.geometry set (as read_solids gives).
/// \throw InvalidArgument if solid.geometry is null or an option is negative.
std::vector<CutSheet> level_sections(const Solid& solid, const SeamSplitOptions& options = {});

}  // namespace medmesh::subdivide
