// A solid: the 3D object whose medial surface medmesh computes (issue 4).
//
// Topology of object faces, edges and vertices named by their ids (the Gmsh tags after
// occ.importShapes + synchronize for CAD files; running ids from 1 for STL patches), a closed,
// manifold, outward-oriented boundary triangulation tagged by object face (the sampling base),
// and exact surface queries behind SurfaceGeometry (OpenCASCADE for CAD, the triangles for STL).
//
// This is a plain data structure; readers fill it (io/solid_reader.hpp) and algorithms only read
// it. No Gmsh, OCC or CGAL type appears here.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/vec.hpp"

namespace medmesh {

/// Geometric kind of an object face.
enum class SurfaceKind { Plane, Cylinder, Cone, Sphere, Torus, BSpline, Other, Mesh };

/// The exact closest point on an object face.
struct SurfacePoint {
  Vec3 point;           ///< closest point on the face (trimmed face, not only its surface)
  double u = 0, v = 0;  ///< parameters there (CAD: the face's own (u, v); STL: barycentric-free
                        ///< local coordinates in the patch's best-fit plane)
  Vec3 normal;          ///< unit outward normal of the solid there
  double distance = 0;  ///< |query - point|
};

/// Exact queries on the object faces of one solid.
/// Implementations must be callable concurrently from several threads (const methods).
class SurfaceGeometry {
 public:
  virtual ~SurfaceGeometry() = default;
  /// The closest point to p on object face `face_id` (bounded by its edges).
  /// \throw InvalidArgument if the solid has no face with this id.
  virtual SurfacePoint closest_point(int face_id, const Vec3& p) const = 0;
  /// The point at parameters (u, v) of face `face_id`, with its outward normal in `normal`.
  virtual Vec3 point_at(int face_id, double u, double v, Vec3* normal = nullptr) const = 0;
  /// How far the closest points of face `face_id` may lie from the CAD surface (0: exact; a
  /// free-form face queried through a sampled approximation: that approximation's bound).
  /// Equal distances to a curved face (a ball touching it around a circle) hold only to it.
  virtual double accuracy(int face_id) const {
    (void)face_id;
    return 0;
  }
};

struct SolidVertex {
  int id = -1;
  Vec3 point;
};

struct SolidEdge {
  int id = -1;
  int v0 = -1, v1 = -1;        ///< object vertex ids at its ends (-1 for a closed curve without a vertex)
  std::vector<int> faces;      ///< object face ids on either side (2 in a manifold solid; the same id
                               ///< twice for a seam)
  std::vector<Vec3> polyline;  ///< points along the edge, v0 to v1, within the mesh tolerance
  /// Interior (material) angle between the two faces across the edge, in radians, averaged along
  /// the edge: < pi for a convex edge (where a medial flap ends), > pi for a concave (re-entrant) one.
  double dihedral = 0;
  bool convex() const { return dihedral < 3.14159265358979 - 1e-6; }
};

struct SolidFace {
  int id = -1;
  SurfaceKind kind = SurfaceKind::Other;
  std::vector<int> edges;      ///< bounding object edge ids
  std::vector<int> vertices;   ///< object vertex ids on its boundary
  double area = 0;
};

/// Closed, manifold, outward-oriented triangulation of the boundary.
struct BoundaryMesh {
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from outside
  std::vector<int> triangle_face;             ///< object face id of each triangle
};

class Solid {
 public:
  int id = -1;              ///< CAD volume tag, or 1 for an STL
  std::string source;       ///< file it was read from (for messages)
  std::vector<SolidVertex> vertices;
  std::vector<SolidEdge> edges;
  std::vector<SolidFace> faces;
  BoundaryMesh boundary;
  double volume = 0;        ///< > 0 (readers reject others)
  Vec3 box_lo, box_hi;      ///< axis-aligned bounding box
  std::shared_ptr<const SurfaceGeometry> geometry;

  double diagonal() const { return dist(box_lo, box_hi); }
  /// Index into `faces` / `edges` / `vertices` of the entity with this id, or -1.
  int face_index(int id) const;
  int edge_index(int id) const;
  int vertex_index(int id) const;
};

using SolidPtr = std::shared_ptr<const Solid>;

/// The boundary-mesh nodes of each object face in `faces` (all faces when empty), each node once
/// per face, from one pass over the triangles; a face without triangles has no entry.
std::map<int, std::vector<Vec3>> boundary_nodes_by_face(const Solid& s, const std::set<int>& faces = {});

}  // namespace medmesh
