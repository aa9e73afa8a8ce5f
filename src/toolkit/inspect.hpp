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
  double min_thickness = 0;       ///< 2 x min radius over primary edges (all edges if none)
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

}  // namespace medmesh
