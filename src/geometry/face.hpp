// A planar face: the 2D object whose medial axis medmesh computes.
//
// Boundary loops of object edges (lines, circular arcs, or polylines standing for other
// CAD curves), joined at object vertices. Loops are normalised on construction
// (Face::normalise): the outer loop counter-clockwise, holes clockwise, so the face interior is
// always on the left of every edge in loop order.
#pragma once
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/entity.hpp"
#include "core/vec.hpp"

namespace medmesh {

enum class CurveKind {
  Line,      ///< straight segment from v0 to v1
  Arc,       ///< circular arc (a full circle when v0 == v1 and |sweep| = 2 pi)
  Polyline,  ///< any other curve (B-spline, ellipse...), given by a fine polyline of its points
};

/// Closest point on an object entity.
struct ClosestPoint {
  Vec2 point;            ///< the closest point
  double t = 0;          ///< position along the edge in loop order, 0 at v0, 1 at v1
  double parameter = 0;  ///< the entity's own parameter there (JSON: 0..1 in file order; CAD: curve parameter)
  double distance = 0;   ///< |query - point|
};

struct ObjectVertex {
  int id = -1;  ///< object id (JSON: running index from 0; CAD: Gmsh point tag)
  Vec2 p;
};

struct ObjectEdge {
  int id = -1;          ///< object id (JSON: running index from 0; CAD: Gmsh curve tag)
  int v0 = -1, v1 = -1; ///< indices into Face::vertices of its start and end, in loop order
  CurveKind kind = CurveKind::Line;
  std::string curve_name = "line";  ///< "line", "arc", "circle", "bspline", ... (for output)

  // Arc geometry (kind == Arc): p(t) = center + radius * (cos, sin)(angle0 + t * sweep).
  Vec2 center;
  double radius = 0;
  double angle0 = 0;
  double sweep = 0;  ///< signed included angle, > 0 counter-clockwise

  /// Polyline geometry (kind == Polyline): points from v0 to v1 inclusive, with the entity's own
  /// parameter at each point in `polyline_params` (same size).
  std::vector<Vec2> polyline;
  std::vector<double> polyline_params;

  /// The entity's own parameter at v0 and v1 (linear in t for lines and arcs).
  double param0 = 0, param1 = 1;
  /// Lines and arcs read from a curve whose parameter is not linear in t (a B-spline that is a
  /// straight segment or a circular arc): the parameter at t = k / (n - 1), k = 0 .. n - 1 (n as
  /// the curve was sampled, at least 33), interpolated by parameter_at. Empty (default): linear
  /// from param0 to param1.
  std::vector<double> param_at_t;

  // Geometry queries; `face` is needed for vertex positions. \pre 0 <= t <= 1.
  Vec2 point_at(const struct Face& face, double t) const;
  /// Unit tangent in loop order.
  Vec2 tangent_at(const struct Face& face, double t) const;
  double length(const struct Face& face) const;
  ClosestPoint closest(const struct Face& face, Vec2 q) const;
  /// Sample points including both ends, no two consecutive farther apart than `max_step`
  /// and, for arcs, no more than `max_angle` radians apart.
  std::vector<Vec2> discretise(const struct Face& face, double max_step, double max_angle) const;
  double parameter_at(double t) const;
};

/// One closed boundary loop: indices into Face::edges, in order.
struct Loop {
  std::vector<int> edges;
};

struct Face {
  std::vector<ObjectVertex> vertices;
  std::vector<ObjectEdge> edges;
  std::vector<Loop> loops;     ///< loops[0] is the outer boundary, the rest are holes
  std::string source;          ///< where it came from (file name, "face 3 of part.step"), for messages

  /// Orient loops (outer CCW, holes CW) by reversing edges where needed, build the id maps and
  /// cache the bounding box. Call after filling (or changing) vertices/edges/loops.
  /// \throw InputError for an empty loop.
  void normalise();

  /// Index in `vertices`/`edges` of the entity with this object id. \throw InvalidArgument if absent.
  int vertex_index(int id) const;
  int edge_index(int id) const;
  bool has(ObjectRef r) const;

  /// Bounding box (cached by normalise(); computed on the fly before it).
  Box2 bbox() const { return bbox_valid_ ? bbox_ : compute_bbox(); }
  double diagonal() const { return bbox().diagonal(); }
  /// Signed area of one loop (positive for CCW), exact for arcs.
  double loop_area(int loop) const;
  /// Area of the face (outer minus holes).
  double area() const;
  /// Closest point of the whole boundary (linear scan). `which` receives the entity.
  ClosestPoint closest_boundary(Vec2 q, ObjectRef* which = nullptr) const;
  /// Closest point on one entity (an edge or a vertex).
  ClosestPoint closest(ObjectRef entity, Vec2 q) const;
  /// Point-in-face test (even-odd over all loops, arcs exact); boundary points count as inside.
  bool contains(Vec2 q) const;
  /// The edges incident to a vertex (object ids).
  std::vector<int> edges_at_vertex(int vertex_id) const;
  /// Interior angle of the face at an object vertex, in (0, 2 pi): < pi convex, > pi reflex.
  double interior_angle(int vertex_id) const;

 private:
  std::unordered_map<int, int> vertex_index_, edge_index_;  // empty where the ids are the indices
  bool dense_vertex_ids_ = false, dense_edge_ids_ = false;   // ids 0..n-1 in storage order
  std::vector<int> in_edge_, out_edge_;  // per vertex index: the edge ending / starting there
  Box2 bbox_;
  bool bbox_valid_ = false;
  Box2 compute_bbox() const;
};

/// The point at fraction u in [0, 1] (clamped) of the length of a polyline, linear on its segments.
Vec2 polyline_point_at(const std::vector<Vec2>& polyline, double u);

/// Shared, immutable face: the medial object keeps one to answer geometric queries.
using FacePtr = std::shared_ptr<const Face>;

}  // namespace medmesh
