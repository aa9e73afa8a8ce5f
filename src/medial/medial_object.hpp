// The medial object: the medial axis of a face (2D) or the medial surface of a solid (3D),
// as topology (vertices, edges, faces and their adjacency), geometry with the radius function,
// and the defining object entities of every medial entity in both directions.
//
// This is a plain data structure, independent of the algorithm that filled it
// (see medial_axis_2d.hpp). It keeps a pointer to the object model so that the toolkit
// (toolkit/toolkit.hpp) can answer exact geometric questions (touching points, radius).
#pragma once
#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/entity.hpp"
#include "core/vec.hpp"
#include "geometry/face.hpp"
#include "geometry/solid.hpp"

namespace medmesh {

/// The exact kind of the bisector that carries a medial edge.
enum class BisectorKind {
  Line,      ///< between two lines, or two points (perpendicular bisector)
  Parabola,  ///< between a point and a line
  Conic,     ///< between an arc and a line/point/arc: a conic, stored sampled on the exact curve
  Sampled,   ///< between other curves (discretised CAD curves): sampled on the exact bisector
};
std::string_view to_string(BisectorKind k);

/// Where the inscribed disc (ball) touches the boundary.
struct TouchingPoint {
  ObjectRef entity;      ///< the object entity touched
  Vec3 point;            ///< Cartesian position
  double parameter = 0;  ///< parameter on the touched edge (u on a face in 3D)
  double parameter_v = 0;///< v on a touched face (3D only)
};

/// A point of the medial object with its radius.
struct MedialSample {
  Vec3 p;
  double r = 0;
};

struct MedialVertex {
  Vec3 point;
  double radius = 0;
  std::vector<ObjectRef> defining;       ///< object entities the maximal disc touches
  std::vector<TouchingPoint> touching;   ///< one per touch
  std::vector<int> edges;                ///< incident medial edges (an edge appears twice if it is a loop)
};

struct MedialEdge {
  int v0 = -1, v1 = -1;                  ///< end vertices; geometry runs from v0 to v1
  bool primary = true;                   ///< false for a flap: a branch ending at a convex corner
  BisectorKind kind = BisectorKind::Line;
  std::vector<ObjectRef> defining;       ///< the object entities it is equidistant from (2 in 2D)
  /// Points on the exact bisector from v0 to v1 (both included), dense enough that the polyline
  /// is within MedialObject::tolerance of the curve; exact for Line edges with just the ends.
  std::vector<MedialSample> geometry;
  std::vector<int> faces;                ///< adjacent medial faces (3D)
};

struct MedialFace {
  bool primary = true;
  std::vector<ObjectRef> defining;       ///< the two object faces it is equidistant from
  std::vector<MedialSample> points;      ///< triangulation nodes with radius
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> edges;                ///< bounding medial edges
};

class MedialObject {
 public:
  int dimension = 2;
  std::vector<MedialVertex> vertices;
  std::vector<MedialEdge> edges;
  std::vector<MedialFace> faces;
  FacePtr face;             ///< the 2D object it was computed from (dimension 2)
  SolidPtr solid;           ///< the 3D object it was computed from (dimension 3)
  double tolerance = 0;     ///< geometric accuracy of stored points (absolute)

  /// Rebuild the object-to-medial index (call after filling or editing entities).
  void build_index();
  /// The medial entities that an object entity helps define (empty if none), sorted.
  std::span<const MedialRef> medial_of(ObjectRef object) const;
  /// Checks the topology (ids in range, vertex-edge incidence symmetric, edge ends at its
  /// geometry ends). \throw InternalError naming the first inconsistency.
  void validate() const;

 private:
  // Object-to-medial index in compressed rows: keys sorted, refs of key k in [offset[k], offset[k+1]).
  std::vector<ObjectRef> index_keys_;
  std::vector<std::size_t> index_offsets_;
  std::vector<MedialRef> index_refs_;
};

}  // namespace medmesh
