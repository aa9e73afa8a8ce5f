// The medial object toolkit: the six low-level and three intermediate-level functions of
// Price, Stops & Butlin, "A medial object toolkit for meshing and other applications" (IMR 1995),
// plus the topology traversal helpers the paper assumes.
//
// Medial entities are named by MedialRef {kind, index}; object entities by ObjectRef {kind, id}.
// Every function throws InvalidArgument for an index out of range or an entity of the wrong kind.
//
// The same functions work on the medial axis of a face (dimension 2, MedialObject::face) and on
// the medial surface of a solid (dimension 3, MedialObject::solid). In 3D:
// - exact radius: the radius at a point that is not a stored node is the mean distance from the
//   point to the entity's defining object entities (faces through Solid::geometry, exact; object
//   edges and vertices through their polyline and point). Stored nodes (edge geometry, face points)
//   are on the exact medial surface by the data structure's contract, so their stored radius is
//   used as is. Without a solid (or its geometry), radii are interpolated from the nodes.
// - a point off the medial surface by delta (a chord of a curved medial edge, a flat triangle of a
//   curved sheet) gets a radius within O(delta) of the true one (O(delta^2) on a sheet between two
//   faces, where the first-order terms of the two distances cancel); delta is O(step^2 curvature).
#pragma once
#include <vector>

#include "medial/medial_object.hpp"

namespace medmesh::toolkit {

// ------------------------------------------------------------------ low level (paper 1-6)

/// (1) Radius of the maximal disc/ball at a point of the medial object.
/// The point is projected onto `on` (or onto the nearest medial entity when `on.id < 0`): onto the
/// polyline of a medial edge, onto the nearest triangle of a medial face (3D). The radius there is
/// evaluated exactly as the distance to the defining object entities (2D: the face; 3D: the
/// solid's SurfaceGeometry), or interpolated from the nodes when the object is not attached.
/// \pre p lies on the medial object (it is projected if slightly off).
/// \param off_distance if not null, receives |p - projection|, so callers can check the premise.
double radius_at(const MedialObject& mo, Vec3 p, MedialRef on = {EntityKind::Edge, -1},
                 double* off_distance = nullptr);

/// (2) True length of a medial edge (curve length, not chord).
double edge_length(const MedialObject& mo, int edge);

/// (3) Area of a medial face. \throw InvalidArgument in 2D (a medial axis has no faces).
double face_area(const MedialObject& mo, int face);

/// (4) Object entities that define a medial vertex, edge or face.
std::vector<ObjectRef> defining_entities(const MedialObject& mo, MedialRef m);

/// (5) Medial entities that an object vertex, edge or face helps define.
std::vector<MedialRef> medial_entities(const MedialObject& mo, ObjectRef o);

/// (6) Touching points of the maximal disc (ball) centred at p on medial entity m: one per
/// defining entity. p is first projected onto m (as in radius_at). 2D: the parameter on the
/// touched object edge. 3D: the closest point on each defining object face with its (u, v) in
/// TouchingPoint::parameter / parameter_v (SurfaceGeometry::closest_point); on a defining object
/// edge the arc length along its polyline in `parameter`. For a vertex, p is ignored and the
/// stored touching points are returned (computed from the defining entities in 3D if none are
/// stored).
/// \throw InvalidArgument for an edge or face without the object model (2D face / 3D solid
///        geometry), or a defining entity the object lacks.
std::vector<TouchingPoint> touching_points(const MedialObject& mo, MedialRef m, Vec3 p);

// ------------------------------------------------------------------ intermediate (paper 1-3)

/// A radius extreme on a medial edge: the radius, where, and its arc length from v0.
struct RadiusExtreme {
  double radius = 0;
  Vec3 point;
  double s = 0;
};
/// (1) Minimum / maximum radius along a medial edge (or across a face in 3D).
/// Edge: searched on the curve (fine samples, then a golden-section refinement with the exact
/// radius). Face (3D): over the nodes of its triangulation (radius linear on each triangle between
/// them; `s` is the node index). Vertex: its radius.
RadiusExtreme min_radius(const MedialObject& mo, MedialRef m);
RadiusExtreme max_radius(const MedialObject& mo, MedialRef m);
/// Local minima of the radius strictly inside a medial edge: the constrictions.
std::vector<RadiusExtreme> constrictions(const MedialObject& mo, int edge);

enum class AspectVariant {
  Average,  ///< mean radius (by arc length) / length
  Maximum,  ///< max radius / length
  Minimum,  ///< min radius / length
};
/// (2) Aspect ratio of a medial edge: radius / length. Infinite for a zero-length edge.
double aspect_ratio(const MedialObject& mo, int edge, AspectVariant v = AspectVariant::Average);
/// (2) Aspect ratio of an object edge: the radius of the medial edges it defines / its length.
/// \return 0 if the object edge defines no medial edge.
double object_edge_aspect_ratio(const MedialObject& mo, int object_edge_id,
                                AspectVariant v = AspectVariant::Average);

/// The size of a medial or object face for its aspect ratio.
enum class FaceSize {
  SqrtArea,       ///< sqrt(area)
  LongestExtent,  ///< the largest distance between two of its points (its diameter)
};
/// Area-weighted mean radius of a medial face (3D): exact for a radius linear on each triangle.
double mean_radius(const MedialObject& mo, int face);
/// Largest distance between two nodes of a medial face: exact for up to 4096 nodes, above that
/// the largest width over 400 directions of a hemisphere (a lower bound within 0.5%).
double face_extent(const MedialObject& mo, int face);
/// (2) Aspect ratio of a medial face (3D): radius (variant: area-weighted mean, max, min) over its
/// size (sqrt(area) or longest extent). Small for a thin wide sheet. Infinite for zero size.
double face_aspect_ratio(const MedialObject& mo, int face, FaceSize size = FaceSize::SqrtArea,
                         AspectVariant v = AspectVariant::Average);
/// (2) Aspect ratio of an object face (3D): the radius of the medial faces it defines (variant:
/// mean weighted by their areas, max, min) over the object face's size (sqrt of SolidFace::area,
/// or the longest extent of its boundary-mesh triangles).
/// \return 0 if the object face defines no medial face.
/// \throw InvalidArgument without a solid or if the solid has no face with this id.
double object_face_aspect_ratio(const MedialObject& mo, int object_face_id, FaceSize size = FaceSize::SqrtArea,
                                AspectVariant v = AspectVariant::Average);

struct Taper {
  double end_ratio = 1;    ///< min(r0, r1) / max(r0, r1) of the end radii (1 = no taper; 0 at a corner)
  double max_rate = 0;     ///< largest |dr/ds| along the edge
  Vec3 max_rate_at;        ///< where it occurs
};
/// (3) Taper along a medial edge.
Taper taper(const MedialObject& mo, int edge);

/// Taper across a medial face (3D), from the radius linear on each triangle of its triangulation.
struct FaceTaper {
  double ratio = 1;          ///< min radius / max radius over the nodes (1 = uniform, 0 = reaches r = 0)
  double max_gradient = 0;   ///< largest |grad r| on a triangle (in the triangle's plane; <= 1 on a true
                             ///< medial surface: e.g. sin of the half-angle between the defining faces)
  Vec3 max_gradient_at;      ///< centroid of that triangle
  int max_gradient_triangle = -1;
};
/// (3) Taper across a medial face. \throw InvalidArgument in 2D, for a bad id or a face without points.
FaceTaper face_taper(const MedialObject& mo, int face);

// ------------------------------------------------------------------ traversal helpers

/// Medial edges at a medial vertex.
const std::vector<int>& edges_at_vertex(const MedialObject& mo, int vertex);
/// The vertex at the other end of `edge` from `vertex`. \throw InvalidArgument if not an end.
int other_end(const MedialObject& mo, int edge, int vertex);
/// Point and radius at arc length s from v0 (clamped to [0, length]).
MedialSample point_at_length(const MedialObject& mo, int edge, double s);
/// Unit tangent at arc length s from v0, pointing towards v1.
Vec3 tangent(const MedialObject& mo, int edge, double s);
/// Unit tangent leaving `vertex` along `edge`.
Vec3 tangent_at_vertex(const MedialObject& mo, int edge, int vertex);
/// Samples along the edge with spacing at most `step` (both ends included), on the exact curve.
std::vector<MedialSample> resample(const MedialObject& mo, int edge, double step);

}  // namespace medmesh::toolkit
