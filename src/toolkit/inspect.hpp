// `medmesh inspect`: a thickness report built on the toolkit (minimum thickness and where,
// constrictions, edges of highest aspect ratio, counts). Computation only; the CLI prints it.
#pragma once
#include <string>
#include <vector>

#include "toolkit/toolkit.hpp"

namespace medmesh {

struct InspectOptions {
  int top_aspect = 5;  ///< how many medial edges of highest aspect ratio to list
};

struct InspectReport {
  std::size_t medial_vertices = 0, medial_edges = 0, primary_edges = 0, flaps = 0;
  std::size_t object_vertices = 0, object_edges = 0, holes = 0;
  double min_thickness = 0;       ///< 2 x min radius over primary edges (if none: 2 x the least
                                  ///< of the edges' max radii, each flap at its thickest)
  Vec3 min_thickness_at;          ///< where
  std::vector<ObjectRef> min_thickness_between;  ///< defining entities there
  double max_thickness = 0;       ///< 2 x max radius
  struct Constriction { int edge; toolkit::RadiusExtreme at; };
  std::vector<Constriction> constrictions;
  struct Aspect { int edge; double ratio; double length; double mean_radius; };
  std::vector<Aspect> highest_aspect;
};

InspectReport inspect(const MedialObject& mo, const InspectOptions& options = {});
/// Human-readable multi-line text of the report.
std::string format_inspect_report(const InspectReport& r, const MedialObject& mo);

// ------------------------------------------------------------------ solids (issue 4, item 6)

struct SolidInspectOptions {
  int top = 5;              ///< how many thin regions / constrictions to list (all are counted)
  /// A medial face is a thin region when its max radius / longest extent is below this: a wall
  /// more than 1 / (2 x 0.1) = 5 times as wide as it is thick. Default 0.1.
  double thin_ratio = 0.1;
};

struct SolidInspectReport {
  int solid_id = -1;
  std::string source;
  double volume = 0;
  std::size_t object_vertices = 0, object_edges = 0, object_faces = 0;
  std::size_t medial_vertices = 0, medial_edges = 0, medial_faces = 0, primary_faces = 0, flaps = 0;
  double medial_area = 0;
  /// 2 x min radius over the primary medial faces where they are walls (their two touches at
  /// least 120 degrees apart: not a sheet running from a fillet's or chamfer's axis between two
  /// faces it joins) and the axes (primary medial edges of one face, bounding no medial face: a
  /// cylinder's or a boss's axis, a torus segment's core). With neither (a block, a box with
  /// rounded edges):
  /// each flap at its thickest (its max radius, where it meets the rest: a cube's side). With no
  /// faces: the edges (primary first), else the vertices (a sphere's centre).
  double min_wall_thickness = 0;
  Vec3 min_wall_at;
  MedialRef min_wall_on{EntityKind::Face, -1};
  std::vector<ObjectRef> min_wall_between;
  double max_thickness = 0;  ///< 2 x max radius over everything
  /// Medial faces with max radius / longest extent below thin_ratio (ascending ratio).
  struct Thin {
    int face;
    double ratio, max_radius, extent, area;
    bool primary;
    std::vector<ObjectRef> between;
  };
  std::vector<Thin> thin;
  std::size_t thin_count = 0;  ///< all of them (thin lists at most `top`)
  /// Necks: interior local minima of the radius on primary medial edges (below both ends), and
  /// interior nodes of primary faces whose radius is a local minimum below the radius everywhere
  /// on the face's boundary (the deepest per face). Ascending radius.
  struct Constriction {
    MedialRef on;
    double radius;
    Vec3 point;
    std::vector<ObjectRef> between;
  };
  std::vector<Constriction> constrictions;
  std::size_t constriction_count = 0;
};

/// The report of one solid's medial object. \pre mo.dimension == 3.
/// \throw InvalidArgument for a medial object of dimension 2.
SolidInspectReport inspect_solid(const MedialObject& mo, const SolidInspectOptions& options = {});
/// Human-readable multi-line text of the report.
std::string format_solid_inspect_report(const SolidInspectReport& r);

}  // namespace medmesh
