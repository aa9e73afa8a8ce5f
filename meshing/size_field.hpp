// A mesh size field from the medial radius (--grading): thin regions get at least `layers`
// elements across their thickness, thick ones the global size.
#pragma once
#include <functional>

#include "medial/medial_object.hpp"

namespace medmesh::meshing {

struct MedialSizeOptions {
  double size = 1.0;   ///< the global (largest) size
  double layers = 4;   ///< elements across the local thickness 2 r. Default 4.
  double min_fraction = 0.1;  ///< sizes never go below this fraction of `size`. Default 0.1.
};

/// h(p) = clamp(2 r(p) / layers, min_fraction * size, size), with r the radius of the nearest
/// medial sample (primary edges and vertices). The object keeps a copy of the samples.
std::function<double(Vec2)> medial_size_field(const MedialObject& mo, const MedialSizeOptions& options);

}  // namespace medmesh::meshing
