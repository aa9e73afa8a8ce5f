// The in-memory box fixture is itself a valid solid: closed, outward, exact volume.
#include <gtest/gtest.h>

#include <map>

#include "support/analytic_solids.hpp"

using namespace medmesh;

TEST(AnalyticSolids, BoxBoundaryIsClosedOutwardAndHasTheBoxVolume) {
  auto s = test::make_box_solid(4, 3, 1, 3);
  const auto& m = s->boundary;
  ASSERT_EQ(m.triangles.size(), 6u * 2 * 9);
  std::map<std::pair<int, int>, int> directed;
  double vol6 = 0;
  for (auto t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
    Vec3 a = m.nodes[t[0]], b = m.nodes[t[1]], c = m.nodes[t[2]];
    vol6 += dot(a, cross(b, c));
  }
  for (auto [e, count] : directed) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(directed.count({e.second, e.first}), 1u) << "open edge";
  }
  EXPECT_NEAR(vol6 / 6, s->volume, 1e-12);
  // Normals from the geometry agree with the triangles' orientation.
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    auto t = m.triangles[i];
    Vec3 a = m.nodes[t[0]], b = m.nodes[t[1]], c = m.nodes[t[2]];
    Vec3 centre = (a + b + c) / 3;
    auto cp = s->geometry->closest_point(m.triangle_face[i], centre);
    EXPECT_NEAR(cp.distance, 0, 1e-12);
    EXPECT_GT(dot(cross(b - a, c - a), cp.normal), 0);
  }
  EXPECT_EQ(s->edges.size(), 12u);
  for (const auto& f : s->faces) EXPECT_EQ(f.edges.size(), 4u);
}
