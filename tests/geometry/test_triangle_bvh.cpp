// TriangleBVH: the nearest-point query against brute force, and `within` against `distance`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/triangle_bvh.hpp"

namespace medmesh {
namespace {

// A bumpy sphere of n x m quads split into triangles, and random points around it.
struct Soup {
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
};

Soup bumpy_sphere(int n, int m) {
  Soup s;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < m; ++j) {
      double th = M_PI * i / n, ph = 2 * M_PI * j / m;
      double r = 1 + 0.1 * std::sin(5 * th) * std::cos(3 * ph);
      s.nodes.push_back({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th)});
    }
  auto id = [&](int i, int j) { return i * m + (j % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      s.tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

TEST(TriangleBVH, ClosestIsTheBruteForceMinimum) {
  Soup s = bumpy_sphere(24, 32);
  TriangleBVH bvh(s.nodes, s.tris);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (int k = 0; k < 300; ++k) {
    Vec3 p{U(rng), U(rng), U(rng)};
    double best = INFINITY;
    for (const auto& t : s.tris)
      best = std::min(best, dist(p, closest_point_on_triangle(p, s.nodes[t[0]], s.nodes[t[1]], s.nodes[t[2]])));
    EXPECT_NEAR(bvh.distance(p), best, 1e-12);
  }
}

TEST(TriangleBVH, WithinAgreesWithDistanceWithAndWithoutHints) {
  Soup s = bumpy_sphere(24, 32);
  TriangleBVH bvh(s.nodes, s.tris);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.3, 1.3), T(0, 0.05);
  int hint = -1, near = 0, far = 0;
  for (int k = 0; k < 3000; ++k) {
    Vec3 p{U(rng), U(rng), U(rng)};
    // Half the points close to the surface (on a node, moved a little), where the answer turns.
    if (k % 2) p = s.nodes[static_cast<std::size_t>(k) % s.nodes.size()] + Vec3{T(rng), T(rng), T(rng)} * 0.5;
    const double tol = T(rng);
    const bool expected = bvh.distance(p) <= tol;
    (expected ? near : far)++;
    EXPECT_EQ(bvh.within(p, tol), expected) << k;
    EXPECT_EQ(bvh.within(p, tol, &hint), expected) << k;  // hint from the previous query
  }
  EXPECT_GT(near, 300);  // both answers are exercised
  EXPECT_GT(far, 300);
  EXPECT_FALSE(bvh.within({NAN, 0, 0}, 1.0));
  EXPECT_FALSE(TriangleBVH().within({0, 0, 0}, 1.0));
}

// A square of 4 x 4 quads (two triangles each): its border is the 16 unit edges of its sides,
// each once, in its triangle's direction (counter-clockwise here).
TEST(TriangleBVH, BorderEdgesAreTheEdgesOfOneTriangle) {
  const int n = 4;
  std::vector<std::array<int, 3>> tris;
  auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  const auto border = TriangleBVH::border_edges(tris);
  ASSERT_EQ(border.size(), 16u);
  for (const auto& e : border) {
    const int ia = e[0] / (n + 1), ja = e[0] % (n + 1), ib = e[1] / (n + 1), jb = e[1] % (n + 1);
    EXPECT_EQ(std::abs(ia - ib) + std::abs(ja - jb), 1);  // a unit edge
    const bool side = (ia == ib && (ia == 0 || ia == n)) || (ja == jb && (ja == 0 || ja == n));
    EXPECT_TRUE(side) << e[0] << " " << e[1];
    // Counter-clockwise round the square (i along x, j along y): the inside on the left.
    const double cx = 0.5 * (ia + ib) - 0.5 * n, cy = 0.5 * (ja + jb) - 0.5 * n;
    EXPECT_GT(cx * (jb - ja) - cy * (ib - ia), 0);
  }
  // A closed surface (a tetrahedron) has none.
  EXPECT_TRUE(TriangleBVH::border_edges({{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}}).empty());
}

TEST(TriangleBVH, SegmentsGiveTheNearestPointOfTheSegments) {
  // A zigzag polyline in space and random points: the brute-force nearest segment point.
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 2>> segs;
  for (int k = 0; k <= 40; ++k) nodes.push_back({0.1 * k, 0.3 * std::sin(0.7 * k), 0.2 * (k % 3)});
  for (int k = 0; k < 40; ++k) segs.push_back({k, k + 1});
  const TriangleBVH bvh = TriangleBVH::of_segments(nodes, segs);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 5);
  for (int q = 0; q < 300; ++q) {
    const Vec3 p{U(rng), 0.3 * U(rng), 0.2 * U(rng)};
    double best = INFINITY;
    for (const auto& s : segs) {
      const Vec3 a = nodes[s[0]], d = nodes[s[1]] - a;
      const double t = std::clamp(dot(p - a, d) / dot(d, d), 0.0, 1.0);
      best = std::min(best, dist(p, a + d * t));
    }
    const TriangleBVH::Hit h = bvh.closest(p);
    EXPECT_NEAR(h.distance, best, 1e-12) << q;
    EXPECT_NEAR(dist(p, h.point), h.distance, 1e-12);
  }
}

}  // namespace
}  // namespace medmesh
