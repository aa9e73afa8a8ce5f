// The straight edges of a face snapped to the int32 grid exactly as compute_medial_axis_2d does
// (src/medial/medial_axis_2d.cpp): centre of the bounding box at 0, half the larger extent at
// 2^30, rounding to nearest; pieces that snap to a point are dropped. Shared by the benchmarks so
// that every backend is timed on the same input.
#pragma once
#include <algorithm>
#include <boost/polygon/point_data.hpp>
#include <boost/polygon/segment_data.hpp>
#include <cmath>
#include <vector>

#include "geometry/face.hpp"

namespace medmesh::bench {

using ISegment = boost::polygon::segment_data<int>;
using IPoint = boost::polygon::point_data<int>;

inline std::vector<ISegment> snapped_segments(const Face& face) {
  Box2 box = face.bbox();
  Vec2 centre = (box.lo + box.hi) * 0.5;
  double half = 0.5 * std::max(box.hi.x - box.lo.x, box.hi.y - box.lo.y);
  const double scale = double(1 << 30) / half;
  auto snap = [&](Vec2 p) {
    return IPoint(static_cast<int>(std::llround((p.x - centre.x) * scale)),
                  static_cast<int>(std::llround((p.y - centre.y) * scale)));
  };
  std::vector<ISegment> segs;
  segs.reserve(face.edges.size());
  for (const Loop& loop : face.loops) {
    for (int ei : loop.edges) {
      const ObjectEdge& e = face.edges[ei];
      IPoint a = snap(face.vertices[e.v0].p), b = snap(face.vertices[e.v1].p);
      if (a != b) segs.emplace_back(a, b);
    }
  }
  return segs;
}

}  // namespace medmesh::bench
