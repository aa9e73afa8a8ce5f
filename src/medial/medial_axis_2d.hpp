// Medial axis of a planar face bounded by lines and circular arcs (and polylines for other
// curves), from the segment Voronoi diagram of Boost.Polygon.
//
// Method: the boundary is cut into sites (points and segments; an arc becomes the polygon
// circumscribed about it, tangent at points at most 5 degrees and 1e-4 of the diagonal apart and at
// its ends, graded towards ends that are sharp corners or cusps; other curves their polyline)
// snapped to a 2^30 integer grid; Boost.Polygon builds the exact
// Voronoi diagram of the snapped sites; the inner primary Voronoi edges are kept, their
// sites mapped back to the object entities (an arc's chords and joints map to the arc);
// branches whose two exact touching points coincide (collinear points, tangent joints,
// the joints of a discretised arc) are removed; consecutive pieces between the same two
// entities are merged into one medial edge; finally every vertex and edge point is refined
// onto the exact bisector of the original (unsnapped) object entities in double precision,
// so the accuracy does not depend on the grid or the chords.
#pragma once
#include <functional>
#include <string>

#include "medial/medial_object.hpp"

namespace medmesh {

struct MedialAxis2DOptions {
  /// Largest angle (radians) spanned by one piece of an arc's circumscribed polygon (pieces also
  /// stay within 1e-4 of the diagonal of the arc). Only the topology depends on it; geometry is
  /// refined onto the exact curves. Default 5 degrees.
  double arc_chord_angle = 5.0 * 3.14159265358979323846 / 180.0;
  /// Accuracy of the stored edge geometry polylines, relative to the face diagonal. Default 1e-6.
  /// (Points handed out by the toolkit are projected onto the exact curve, whatever this is.)
  double curve_tolerance = 1e-6;
  /// Called with a stage name and a fraction in [0, 1] on long runs; may be empty.
  std::function<void(const std::string& stage, double fraction)> progress;
};

/// Seconds per stage and sizes, for --summary and benchmarks.
struct MedialAxis2DStats {
  std::size_t sites = 0;            ///< Voronoi input sites (points + segments)
  std::size_t voronoi_edges = 0;    ///< edges of the raw diagram
  double seconds_sites = 0;         ///< discretisation and snapping
  double seconds_voronoi = 0;       ///< Boost.Polygon construction
  double seconds_extract = 0;       ///< inner primary edges, mapping, merging
  double seconds_refine = 0;        ///< exact refinement of vertices and edges
  /// Passes run again with finer pieces on the arcs of a near-tie whose disc was not empty (0-2).
  int arc_retries = 0;
};

/// Computes the full medial axis (with flaps to convex corners) of a valid face.
/// On faces with arcs, the maximal discs at the vertices and edge samples are checked against the
/// entities of the neighbouring vertices; where one is not empty (a near-tie closer than the arc
/// pieces' sagitta), the pass is repeated with the arcs involved cut 100x finer (twice at most).
/// \pre `face` passed validate_face (geometry/face_validation.hpp).
/// \throw InternalError if the Voronoi diagram cannot be built or is inconsistent.
MedialObject compute_medial_axis_2d(const FacePtr& face, const MedialAxis2DOptions& options = {},
                                    MedialAxis2DStats* stats = nullptr);

}  // namespace medmesh
