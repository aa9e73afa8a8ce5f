// The result of subdividing a face into meshable kernels: a planar graph of curves (pieces of
// the face boundary and cuts) whose bounded regions are the kernels, each with its logical sides.
//
// This is a plain data structure (the algorithm that builds it is medial_subdivision_2d.hpp).
// Curves are shared: a cut curve borders the two kernels on its sides, a boundary curve one
// kernel. Meshers assign intervals per curve, so kernels sharing a cut share its mesh.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/vec.hpp"
#include "geometry/face.hpp"

namespace medmesh::subdivide {

/// A node of the subdivision graph: an object vertex, a point on an object edge where a cut
/// ends, or a free point inside the face (ends of cuts of a core).
struct KernelNode {
  Vec2 p;
  int object_vertex = -1;  ///< object vertex id if the node is one, else -1
  int object_edge = -1;    ///< object edge id if the node lies inside an object edge, else -1
};

enum class CurveRole { Boundary, Cut };

/// A curve of the graph, from node0 to node1.
struct KernelCurve {
  CurveRole role = CurveRole::Boundary;
  int node0 = -1, node1 = -1;
  /// Boundary curves: the object edge (index into Face::edges) and the range of its loop-order
  /// parameter t; the curve runs in loop order, so the face interior is on its left.
  int edge_index = -1;
  int object_edge = -1;  ///< the object (CAD) edge id
  double t0 = 0, t1 = 1;
  /// Cut curves: polyline from node0 to node1 (both ends included).
  std::vector<Vec2> polyline;
  /// Kernels on the left and right of the curve (-1: outside the face).
  std::array<int, 2> kernels{-1, -1};
  std::string reason;   ///< why a cut is there ("branch", "reflex", "constriction", "turning", "core"...)
  double length = 0;

  /// Point at fraction `u` of the curve's length (exact on object edges: on the circle for arcs).
  Vec2 point_at(const Face& face, double u) const;
};

/// One use of a curve by a kernel, in the kernel's counter-clockwise order.
struct CurveUse {
  int curve = -1;
  bool reversed = false;  ///< the kernel runs the curve from node1 to node0
};

enum class KernelSchemeHint { Mapped, Midpoint };

struct Kernel {
  /// The boundary, counter-clockwise (interior on the left), as curve uses.
  std::vector<CurveUse> boundary;
  /// Logical corners: indices into `boundary`; side j runs from the start of boundary[corners[j]]
  /// to the start of boundary[corners[j + 1]] (cyclically). 3 to 6 corners.
  std::vector<int> corners;
  /// Other choices of logical corners, next best first (a mesher may try them where the first
  /// choice gives poor elements).
  std::vector<std::vector<int>> alternatives;
  KernelSchemeHint scheme = KernelSchemeHint::Mapped;  ///< Mapped when 4 sides, else Midpoint
  double area = 0;           ///< exact for straight and arc boundaries
  /// A point well inside the kernel (the centre used by midpoint subdivision).
  Vec2 centre;

  int num_sides() const { return static_cast<int>(corners.size()); }
  /// The curve uses of side j.
  std::vector<CurveUse> side(int j) const;
};

struct Subdivision2D {
  FacePtr face;
  std::vector<KernelNode> nodes;
  std::vector<KernelCurve> curves;
  std::vector<Kernel> kernels;

  /// Start and end nodes of a curve use.
  int use_start(const CurveUse& u) const { return u.reversed ? curves[u.curve].node1 : curves[u.curve].node0; }
  int use_end(const CurveUse& u) const { return u.reversed ? curves[u.curve].node0 : curves[u.curve].node1; }
  /// The points of a curve use as a polyline with at least `min_points` points (exact ends).
  std::vector<Vec2> use_polyline(const CurveUse& u, int min_points = 2) const;
  /// A closed chain of curve uses (a kernel's boundary) as one polygon, each shared end once.
  std::vector<Vec2> boundary_polygon(const std::vector<CurveUse>& uses) const;
  /// Sum of the kernels' areas.
  double total_area() const;
  /// Number of cut curves.
  int num_cuts() const;
};

}  // namespace medmesh::subdivide
