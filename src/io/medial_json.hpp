// The medial JSON output ("format": "medmesh-medial", "version": 1).
//
// Dimension 2: {"format", "version", "dimension": 2, "object": {vertices, edges, loops},
//   "medial": {vertices, edges}, "summary"}; points [x, y], edge samples [x, y, r].
// Dimension 3 (issue 4, item 6): the same shape with 3D points, plus
//   "solid": {"id", "source", "volume", "box": [[x, y, z], [x, y, z]]},
//   object "faces": [{"id", "kind", "area", "edges", "vertices"}] (object edges with their "faces",
//   "convex" and "dihedral"), medial edge samples [x, y, z, r] and adjacent "faces", and under
//   "medial" the "faces": [{"id", "defining": [{"kind": "face", "id"}], "primary", "area",
//   "min_radius", "max_radius", "mean_radius", "aspect_ratio" (mean radius / sqrt(area)),
//   "aspect_ratio_extent" (mean radius / longest extent), "taper" (min / max radius),
//   "max_radius_gradient", "edges", "points": [[x, y, z, r], ...], "triangles": [[i, j, k], ...]}].
// Several solids of one file: {"format", "version", "dimension": 3, "solids": [<the document of
//   each solid without format/version/dimension>, ...], "summary"}.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "medial/medial_object.hpp"

namespace medmesh {

struct MedialJsonOptions {
  /// Largest distance between consecutive written samples of a medial edge (absolute);
  /// <= 0 means 1% of the face's (solid's) bounding-box diagonal.
  double sample_step = 0;
};

/// The whole document: object (vertices, edges with polylines; faces in 3D), medial (vertices,
/// edges with length, min/max radius, aspect ratio, taper, defining entities, samples; faces in
/// 3D) and `summary` (passed in, may be null).
/// \throw InvalidArgument / InternalError from the toolkit on an inconsistent medial object.
std::string medial_to_json(const MedialObject& mo, const nlohmann::json& summary,
                           const MedialJsonOptions& options = {});

/// The document of several solids of one file (dimension 3), in the order given, each with its
/// own summary (`summaries[i]`, or null if missing), and the file's `summary`.
/// \throw InvalidArgument if a medial object is not of dimension 3.
std::string medial_solids_to_json(const std::vector<const MedialObject*>& mos,
                                  const std::vector<nlohmann::json>& summaries, const nlohmann::json& summary,
                                  const MedialJsonOptions& options = {});

}  // namespace medmesh
