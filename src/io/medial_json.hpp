// The medial JSON output ("format": "medmesh-medial", "version": 1).
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "medial/medial_object.hpp"

namespace medmesh {

struct MedialJsonOptions {
  /// Largest distance between consecutive written samples of a medial edge (absolute);
  /// <= 0 means 1% of the face's bounding-box diagonal.
  double sample_step = 0;
};

/// The whole document: object (vertices, edges with polylines), medial (vertices, edges with
/// length, min/max radius, aspect ratio, taper, defining entities, samples [x, y, r]) and
/// `summary` (passed in, may be null).
std::string medial_to_json(const MedialObject& mo, const nlohmann::json& summary,
                           const MedialJsonOptions& options = {});

}  // namespace medmesh
