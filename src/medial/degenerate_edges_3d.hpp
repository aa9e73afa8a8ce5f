// Consolidation of the medial edges along a non-generic curve of a solid's medial surface: points
// equidistant from four or more object faces along a curve, as on the axis of a square bar (its
// four lateral faces) or from a square pyramid's largest ball to its apex. The domain-Delaunay
// construction (medial_surface_3d.hpp) sees three or four of those faces at a time in its cells,
// so such a curve comes out as many short edges with alternating three-face defining sets, spurs
// and four-face vertices between them (a 10 x 1 x 1 bar: 155 edges and 267 vertices, where the
// medial object has 9 and 10). Here each such curve becomes one edge defined by all its faces,
// between the vertices where it meets the rest of the medial object.
#pragma once
#include "medial/medial_object.hpp"

namespace medmesh {

struct DegenerateEdgeOptions {
  /// Sample spacing of the medial surface (also the reach within which fragments and the faces
  /// they may be equidistant from are gathered). \pre > 0.
  double step = 0;
  /// A face is one of a fragment's defining faces when every sample of the fragment is within
  /// this of the sample's radius from it (absolute). \pre > 0.
  double tolerance = 0;
};

struct DegenerateEdgeStats {
  int curves = 0;           ///< curves made into one edge each
  int edges_replaced = 0;   ///< fragments they replaced
  int vertices_removed = 0; ///< vertices between fragments that went with them
};

/// Replaces, in the 3D medial object `mo`, each chain of medial edges that are all equidistant
/// from the same four or more object faces (within options.tolerance, from the faces of the edges
/// and vertices around them) by one Sampled edge defined by those faces: its samples are the
/// fragments' samples ordered along the curve and thinned to about half a step; it ends at the
/// vertices where the fragments meet other edges (or at new vertices at free ends); the sheets
/// the fragments bounded are bounded by it. A group that meets the rest at more than two vertices
/// is left as it is. Vertices that only joined fragments are removed. Ids are renumbered; the
/// caller rebuilds the index (MedialObject::build_index).
/// \pre mo.dimension == 3 and mo.solid with its geometry; options as documented.
/// \throw InvalidArgument if the preconditions fail.
DegenerateEdgeStats merge_degenerate_edges(MedialObject& mo, const DegenerateEdgeOptions& options);

}  // namespace medmesh
