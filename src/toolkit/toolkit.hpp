// The medial object toolkit: the six low-level and three intermediate-level functions of
// Price, Stops & Butlin, "A medial object toolkit for meshing and other applications" (IMR 1995),
// plus the topology traversal helpers the paper assumes.
//
// Medial entities are named by MedialRef {kind, index}; object entities by ObjectRef {kind, id}.
// Every function throws InvalidArgument for an index out of range or an entity of the wrong kind.
#pragma once
#include <vector>

#include "medial/medial_object.hpp"

namespace medmesh::toolkit {

// ------------------------------------------------------------------ low level (paper 1-6)

/// (1) Radius of the maximal disc/ball at a point of the medial object.
/// The point is projected onto `on` (or onto the nearest medial entity when `on.id < 0`) and the
/// radius there is evaluated exactly as the distance to the defining object entities.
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

/// (6) Touching points of the maximal disc centred at p on medial entity m: one per defining
/// entity, with the parameter on the touched edge. For a vertex, p is ignored.
std::vector<TouchingPoint> touching_points(const MedialObject& mo, MedialRef m, Vec3 p);

// ------------------------------------------------------------------ intermediate (paper 1-3)

/// A radius extreme on a medial edge: the radius, where, and its arc length from v0.
struct RadiusExtreme {
  double radius = 0;
  Vec3 point;
  double s = 0;
};
/// (1) Minimum / maximum radius along a medial edge (or across a face in 3D).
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

struct Taper {
  double end_ratio = 1;    ///< min(r0, r1) / max(r0, r1) of the end radii (1 = no taper; 0 at a corner)
  double max_rate = 0;     ///< largest |dr/ds| along the edge
  Vec3 max_rate_at;        ///< where it occurs
};
/// (3) Taper along a medial edge.
Taper taper(const MedialObject& mo, int edge);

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
