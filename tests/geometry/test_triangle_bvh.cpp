// TriangleBVH: the nearest-point query against brute force, and `within` against `distance`.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace medmesh
