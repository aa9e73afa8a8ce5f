// Recognition of sweepable solids (issue 5, item 1: "whole sweepable kernels"): a planar source
// face, a planar target face that is the source translated along the sweep direction, and every
// other face a linking face that contains the sweep direction (planar or cylindrical walls, or any
// surface extruded along it), each linking face running from the source to the target. This is the
// one-to-one sweep of the sweeping literature (e.g. Blacker, "The Cooper Tool", 1996; Roca & Sarrate,
// "An automatic and general least-squares projection procedure for sweep meshing", 2010) restricted
// to translational and rotational sweeps (a rigid motion of the source: along a direction, or about
// an axis in the source's plane), with the source side allowed to be several coplanar faces (a side
// that a neighbouring kernel imprints) when the target is one face.
//
// Works on the Solid data structure only: the face kinds, the topology (Gmsh tags for CAD files), the
// boundary triangulation and the exact surface normals of SurfaceGeometry (OpenCASCADE for CAD
// files, through the CAD module). No Gmsh type appears here.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "core/vec.hpp"
#include "geometry/solid.hpp"

namespace medmesh::subdivide {

struct SweepRecognitionOptions {
  /// Angular tolerance (radians) on "parallel" and "contains the direction": |n . d| below this
  /// at every sampled point of a linking face, and n_source = -n_target within it. Default 1e-6.
  double angle_tolerance = 1e-6;
  /// Distance tolerance relative to the solid's bounding-box diagonal for "the target is the
  /// source translated" (vertex positions). Default 1e-6.
  double distance_tolerance = 1e-6;
};

/// A sweep of a solid: translational (the source moves along `direction` by `height`) or
/// rotational (the source turns about an axis in its plane by `angle`, as a pipe bend or a
/// revolved section; the recognition prefers a translation where both exist).
struct SweepSpec {
  int source_face = -1;      ///< object face id of the source (planar; the first of source_faces)
  /// Every face of the source side, in one plane: one face in a one-to-one sweep; several where
  /// that side is split (say imprinted by a neighbouring kernel) while the target is one face.
  /// The sweep mesher meshes each and joins them.
  std::vector<int> source_faces;
  int target_face = -1;      ///< object face id of the target (planar, source + height * direction)
  Vec3 direction;            ///< unit sweep direction: into the solid from the source face
  double height = 0;         ///< distance from source to target along `direction` (> 0)
  double source_area = 0;
  std::vector<int> linking_faces;           ///< every other face of the solid
  std::map<int, int> linking_face_of_edge;  ///< source-boundary object edge id -> its linking face
                                            ///< (edges between two source faces are not in it)
  /// Source-side vertices with no image among the target's vertices (their images lie on target
  /// edges, which the sweep then grades by the source curves swept onto them). 0: one to one.
  int unmatched_vertices = 0;
  /// Target vertices that are no source vertex's image (one source face): each lies between two
  /// target edges of one linking face, its preimage on a source edge, which the sweep then grades
  /// so that a node lands there (a neighbour's seam vertex on a shared end). 0: one to one.
  int unmatched_target_vertices = 0;

  /// A point of the source side's plane (the origin of progress()).
  Vec3 source_point;
  /// Rotational sweeps: the source turns right-handedly about the line through axis_point along
  /// the unit `axis` (which lies in the source plane) by `angle` radians (0 < angle < 2 pi) onto
  /// the target. `direction` is then the motion at the source (its inward normal) and `height`
  /// the arc length through the source face's centroid (the layer count comes from it).
  bool rotational = false;
  Vec3 axis_point, axis;
  double angle = 0;

  /// The source-side point p moved by the fraction f of the sweep (f = 1: onto the target).
  Vec3 moved(const Vec3& p, double f) const;
  /// How far p lies along the sweep, in units of `height`: 0 on the source plane, height on
  /// the target's (rotational: the angle about the axis from the source plane, scaled).
  double progress(const Vec3& p) const;
};

struct SweepRecognition {
  bool sweepable = false;
  SweepSpec sweep;           ///< valid when sweepable
  /// When not sweepable: why, on one line (the reason for the rejected candidate pair with the
  /// largest faces, or that the solid has no pair of parallel opposite planar faces).
  std::string reason;
  int candidates = 0;        ///< pairs of opposite parallel planar faces examined
};

/// Finds a sweep of `solid`: a translational one first (below); where there is none, a rotational
/// one, between two planar sides whose planes meet in a line that no source point touches, every
/// other face containing the direction of rotation at every sampled point (a torus, a plane
/// normal to the axis, a cylinder or cone about it), the target the source turned about that
/// line, with the same vertex rules. Translational: Planar faces in one plane form one side; a pair of
/// opposite sides where at most one is split into several faces is a candidate. Among all valid
/// pairs it prefers one-to-one ends (no unmatched_vertices), then the smallest height (fewest
/// layers), then the largest source area; the split
/// side is the source, and of two single faces the one with the smaller id (the other if only that
/// way is valid). A source-side vertex with no image on the target is allowed where it lies between
/// two source edges of one linking face and its image lies on a target edge (a neighbour's corner
/// imprinted on that edge: the mesh puts a node there).
/// \pre solid.geometry set, solid.boundary tagged by face (as read_solids gives).
/// \throw InvalidArgument if solid.geometry is null.
SweepRecognition recognise_sweep(const Solid& solid, const SweepRecognitionOptions& options = {});

/// The same sweep the other way round: the target face as the source (e.g. so that a face shared
/// with a neighbouring kernel is the one meshed in 2D).
/// \pre sweep is a sweep of `solid` with a single source face.
/// \throw InvalidArgument if the sweep's source side has several faces.
SweepSpec reversed_sweep(const Solid& solid, const SweepSpec& sweep);

}  // namespace medmesh::subdivide
