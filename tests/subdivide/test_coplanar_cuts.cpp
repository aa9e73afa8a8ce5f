// Coplanar cut merging (subdivide/coplanar_cuts.hpp) on hand-made straight cuts: which cuts merge,
// the merged polygon (its corners and area), snapping of close parallel cuts, and what is left alone.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.hpp"
#include "subdivide/coplanar_cuts.hpp"

namespace {

using namespace medmesh;
using namespace medmesh::subdivide;

// A straight cut in the plane z = z0: the segment (x0, y0) - (x1, y1) extruded by `e` (in the plane).
PlannedCut horizontal(double x0, double y0, double x1, double y1, Vec3 e, double z0, double radius) {
  PlannedCut c;
  c.sheet.straight = true;
  c.sheet.directrix = {Vec3{x0, y0, z0}, Vec3{x1, y1, z0}};
  c.sheet.extrusion = e;
  c.radius = radius;
  return c;
}

// Area of a planar polygon (shoelace in x, y).
double area_xy(const std::vector<Vec3>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 &u = p[i], &v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return std::abs(a) / 2;
}

const auto everywhere = [](const Vec3&) { return true; };

TEST(CoplanarCuts, CrossOfTwoStripsBecomesOneTwelveCornerSection) {
  // Strip A: x in [2.7, 3.3], y in [0, 6]; strip B: y in [2.7, 3.3], x in [0, 6]; both at z = 0.75.
  std::vector<PlannedCut> cuts = {horizontal(2.7, 0, 2.7, 6, {0.6, 0, 0}, 0.75, 0.25),
                                  horizontal(0, 3.3, 6, 3.3, {0, -0.6, 0}, 0.75, 0.25)};
  const CoplanarCutResult r = merge_coplanar_cuts(cuts, everywhere, CoplanarCutOptions{});
  ASSERT_EQ(r.cuts.size(), 1u);
  EXPECT_EQ(r.sections, 1);
  EXPECT_EQ(r.merged, 2);
  EXPECT_EQ(r.snapped, 0);
  ASSERT_EQ(r.members.size(), 1u);
  EXPECT_EQ(r.members.front(), (std::vector<std::size_t>{0, 1}));
  const CutSheet& s = r.cuts.front();
  EXPECT_TRUE(s.section);
  ASSERT_EQ(s.directrix.size(), 12u);  // a cross: no points in line with their neighbours
  for (const Vec3& p : s.directrix) EXPECT_NEAR(p.z, 0.75, 1e-12);
  EXPECT_NEAR(area_xy(s.directrix), 2 * 6 * 0.6 - 0.6 * 0.6, 1e-9);
}

TEST(CoplanarCuts, DisjointOrNonParallelCutsAreLeftAsTheyAre) {
  std::vector<PlannedCut> cuts = {
      horizontal(0, 0, 1, 0, {0, 1, 0}, 0, 0.25),            // z = 0, [0, 1] x [0, 1]
      horizontal(3, 0, 4, 0, {0, 1, 0}, 0, 0.25),            // z = 0, apart from the first
      horizontal(0, 0, 1, 0, {0, 0, 1}, 0, 0.25)};           // the plane y = 0 (not parallel)
  const CoplanarCutResult r = merge_coplanar_cuts(cuts, everywhere, CoplanarCutOptions{});
  ASSERT_EQ(r.cuts.size(), 3u);
  ASSERT_EQ(r.members.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(r.members[i], std::vector<std::size_t>{i});
  EXPECT_EQ(r.sections, 0);
  EXPECT_EQ(r.snapped, 0);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(r.cuts[i].section);
    EXPECT_EQ(r.cuts[i].directrix.front().x, cuts[i].sheet.directrix.front().x);
    EXPECT_EQ(r.cuts[i].directrix.front().z, cuts[i].sheet.directrix.front().z);
  }
}

TEST(CoplanarCuts, CloseParallelCutMovesOntoTheThickerRegionsPlane) {
  // Radius 0.25 at z = 0.75 and radius 0.4 at z = 0.9, crossing seen from above: the first moves up
  // by 0.15 (less than 0.4) and both merge. 1.0 apart (more than either radius) they stay apart.
  std::vector<PlannedCut> cuts = {horizontal(2.7, 0, 2.7, 6, {0.6, 0, 0}, 0.75, 0.25),
                                  horizontal(0, 3.45, 6, 3.45, {0, -0.9, 0}, 0.9, 0.4)};
  const CoplanarCutResult r = merge_coplanar_cuts(cuts, everywhere, CoplanarCutOptions{});
  EXPECT_EQ(r.snapped, 1);
  ASSERT_EQ(r.cuts.size(), 1u);
  for (const Vec3& p : r.cuts.front().directrix) EXPECT_NEAR(p.z, 0.9, 1e-12);
  EXPECT_NEAR(area_xy(r.cuts.front().directrix), 6 * 0.6 + 6 * 0.9 - 0.6 * 0.9, 1e-9);

  cuts[1] = horizontal(0, 3.45, 6, 3.45, {0, -0.9, 0}, 1.75, 0.4);
  const CoplanarCutResult far = merge_coplanar_cuts(cuts, everywhere, CoplanarCutOptions{});
  EXPECT_EQ(far.snapped, 0);
  EXPECT_EQ(far.cuts.size(), 2u);
  // Not moved when its centre would leave the solid.
  cuts[1] = horizontal(0, 3.45, 6, 3.45, {0, -0.9, 0}, 0.9, 0.4);
  const CoplanarCutResult kept = merge_coplanar_cuts(cuts, [](const Vec3& p) { return p.z < 0.8; }, CoplanarCutOptions{});
  EXPECT_EQ(kept.snapped, 0);
  EXPECT_EQ(kept.cuts.size(), 2u);
  CoplanarCutOptions no_snap;
  no_snap.snap = false;
  EXPECT_EQ(merge_coplanar_cuts(cuts, everywhere, no_snap).snapped, 0);
}

TEST(CoplanarCuts, RingOfStripsBecomesOneSectionWithAHole) {
  // Four strips round a square (the feet cuts of a box's four walls): one section, the square
  // [0, 4]^2 with the hole [1, 3]^2. Left as four cuts, each would imprint its ends on the others'
  // kernels as strips as narrow as the overlap.
  std::vector<PlannedCut> cuts = {horizontal(0, 0, 4, 0, {0, 1, 0}, 0, 0.25), horizontal(0, 3, 4, 3, {0, 1, 0}, 0, 0.25),
                                  horizontal(0, 0, 0, 4, {1, 0, 0}, 0, 0.25), horizontal(3, 0, 3, 4, {1, 0, 0}, 0, 0.25)};
  const CoplanarCutResult r = merge_coplanar_cuts(cuts, everywhere, CoplanarCutOptions{});
  EXPECT_EQ(r.sections, 1);
  EXPECT_EQ(r.merged, 4);
  ASSERT_EQ(r.cuts.size(), 1u);
  const CutSheet& s = r.cuts.front();
  EXPECT_TRUE(s.section);
  ASSERT_EQ(s.directrix.size(), 4u);
  EXPECT_NEAR(area_xy(s.directrix), 16, 1e-9);
  ASSERT_EQ(s.holes.size(), 1u);
  ASSERT_EQ(s.holes.front().size(), 4u);
  EXPECT_NEAR(area_xy(s.holes.front()), 4, 1e-9);
  for (const Vec3& p : s.holes.front()) {  // the exact corners (1 or 3 in x and y)
    EXPECT_NEAR(std::min(std::fabs(p.x - 1), std::fabs(p.x - 3)), 0, 1e-12);
    EXPECT_NEAR(std::min(std::fabs(p.y - 1), std::fabs(p.y - 3)), 0, 1e-12);
    EXPECT_NEAR(p.z, 0, 1e-12);
  }
}

TEST(CoplanarCuts, SideContactMergesCornerContactDoesNot) {
  // [0, 1] x [0, 1] and [1, 2] x [0, 1] share a side: one section, the rectangle [0, 2] x [0, 1].
  std::vector<PlannedCut> side = {horizontal(0, 0, 1, 0, {0, 1, 0}, 0, 0.25), horizontal(1, 0, 2, 0, {0, 1, 0}, 0, 0.25)};
  const CoplanarCutResult r = merge_coplanar_cuts(side, everywhere, CoplanarCutOptions{});
  ASSERT_EQ(r.cuts.size(), 1u);
  ASSERT_EQ(r.cuts.front().directrix.size(), 4u);
  EXPECT_NEAR(area_xy(r.cuts.front().directrix), 2.0, 1e-12);
  // [1, 2] x [1, 2] meets the first only at the corner (1, 1): left apart.
  std::vector<PlannedCut> corner = {horizontal(0, 0, 1, 0, {0, 1, 0}, 0, 0.25), horizontal(1, 1, 2, 1, {0, 1, 0}, 0, 0.25)};
  EXPECT_EQ(merge_coplanar_cuts(corner, everywhere, CoplanarCutOptions{}).sections, 0);
}

TEST(CoplanarCuts, BadOptions) {
  CoplanarCutOptions o;
  o.distance_tolerance = 0;
  EXPECT_THROW(merge_coplanar_cuts({}, everywhere, o), InvalidArgument);
}

}  // namespace
