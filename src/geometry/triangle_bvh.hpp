// Closest points on a set of triangles: a bounding-volume hierarchy of axis-aligned boxes
// (median split on the longest axis), queried by best-first descent with box-distance pruning
// (Ericson, "Real-Time Collision Detection", 2005, ch. 5.1.5 and 6). Built once, then only read:
// queries are const and safe from several threads at once.
#pragma once
#include <array>
#include <vector>

#include "core/vec.hpp"

namespace medmesh {

/// The point of triangle (a, b, c) closest to p, with its barycentric weights in `bary` (optional).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                               std::array<double, 3>* bary = nullptr);

class TriangleBVH {
 public:
  struct Hit {
    Vec3 point;
    int triangle = -1;  ///< index into the triangles given to the constructor
    double distance = 0;
    std::array<double, 3> bary{};
  };

  TriangleBVH() = default;
  /// \pre every index of `triangles` is a valid index of `nodes`.
  TriangleBVH(std::vector<Vec3> nodes, std::vector<std::array<int, 3>> triangles);
  /// A hierarchy of segments (a, b): each is kept as the degenerate triangle (a, b, b), whose
  /// closest point closest_point_on_triangle finds on the segment. Only the nodes the segments
  /// use are kept (nodes() and triangles() are then renumbered).
  /// \pre every index of `segments` is a valid index of `nodes`.
  static TriangleBVH of_segments(const std::vector<Vec3>& nodes, const std::vector<std::array<int, 2>>& segments);
  /// The edges of `triangles` that only one of them has (the border of the surface they make),
  /// each once, (a, b) as in its triangle.
  static std::vector<std::array<int, 2>> border_edges(const std::vector<std::array<int, 3>>& triangles);

  bool empty() const { return tris_.empty(); }
  /// The closest point to p on the triangles. \pre !empty().
  Hit closest(const Vec3& p) const;
  /// Only the distance.
  double distance(const Vec3& p) const { return closest(p).distance; }
  /// Whether some triangle lies within `tol` of p: the same answer as distance(p) <= tol, found
  /// with less work (the first triangle near enough ends the search; boxes farther than tol are
  /// skipped). `hint`, if not null, is a triangle to try first and receives the one found: the
  /// queries of one caller come in runs near one place.
  bool within(const Vec3& p, double tol, int* hint = nullptr) const;

  const std::vector<Vec3>& nodes() const { return nodes_; }
  const std::vector<std::array<int, 3>>& triangles() const { return tris_; }

 private:
  struct Node {
    Vec3 lo, hi;
    int first = 0, count = 0;  // leaf: range of order_; inner: count = 0, first = left child
    int right = -1;
  };
  int build(int first, int count, std::vector<Vec3>& centroids);

  std::vector<Vec3> nodes_;
  std::vector<std::array<int, 3>> tris_;
  std::vector<int> order_;  // triangle indices, leaves are ranges of it
  std::vector<Node> tree_;
};

}  // namespace medmesh
