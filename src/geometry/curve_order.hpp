// The order of points that lie along one curve (a medial axis sampled by unordered cells): along
// their principal axis where they lie near a line, else by angle round their mean (a circle or
// an arc of one, such as a torus's core).
#pragma once
#include <cstddef>
#include <vector>

#include "core/vec.hpp"

namespace medmesh {

struct CurveOrder {
  std::vector<int> order;      ///< indices into the points, sorted along the curve (ties by index)
  Vec3 axis;                   ///< the points' principal axis
  bool straight = true;        ///< ordered along the axis; false: by angle round the mean
  double widest_gap = 0;       ///< the largest distance between neighbours in `order`, cyclically,
  std::size_t gap_after = 0;   ///< between order[gap_after] and the next one (an arc opens there)
};

/// Straight when every point is within max(1e-4 diag, 5% of the points' extent from their mean)
/// of the principal axis. \pre at least one point; diag > 0 (the solid's diagonal).
CurveOrder order_along_curve(const std::vector<Vec3>& points, double diag);

}  // namespace medmesh
