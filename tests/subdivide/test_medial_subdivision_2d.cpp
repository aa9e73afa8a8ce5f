// Kernel subdivision of faces from the medial axis: exact cases and invariants on random faces.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "geometry/face_builder.hpp"
#include "medial/medial_axis_2d.hpp"
#include "subdivide/medial_subdivision_2d.hpp"
#include "support/test_faces.hpp"

using namespace medmesh;
using namespace medmesh::subdivide;
namespace tf = medmesh::testing;

namespace {

Subdivision2D kernels_of(Face f, MedialSubdivision2DStats* st = nullptr) {
  auto fp = std::make_shared<const Face>(std::move(f));
  MedialObject mo = compute_medial_axis_2d(fp);
  return subdivide_face(mo, {}, st);
}

// Invariants every subdivision must satisfy: kernels tile the face (areas sum to its area and
// every curve is used once per side: boundary curves by one kernel, cuts by two), each kernel has
// 3..6 logical sides and a simple boundary.
void check_invariants(const Subdivision2D& sd, const std::string& what) {
  SCOPED_TRACE(what);
  const double A = sd.face->area();
  EXPECT_NEAR(sd.total_area(), A, 1e-9 * A);
  std::map<int, int> uses_fwd, uses_rev;
  for (std::size_t k = 0; k < sd.kernels.size(); ++k) {
    const Kernel& K = sd.kernels[k];
    EXPECT_GE(K.num_sides(), 3) << "kernel " << k;
    EXPECT_LE(K.num_sides(), 6) << "kernel " << k;
    EXPECT_GT(K.area, 0) << "kernel " << k;
    std::map<int, int> seen;
    for (const CurveUse& u : K.boundary) {
      EXPECT_EQ(++seen[u.curve], 1) << "kernel " << k << " uses curve " << u.curve << " twice";
      (u.reversed ? uses_rev : uses_fwd)[u.curve]++;
    }
    for (std::size_t i = 0; i < K.boundary.size(); ++i)  // a closed chain of curves
      EXPECT_EQ(sd.use_end(K.boundary[i]), sd.use_start(K.boundary[(i + 1) % K.boundary.size()]));
  }
  for (std::size_t c = 0; c < sd.curves.size(); ++c) {
    const KernelCurve& cu = sd.curves[c];
    EXPECT_EQ(uses_fwd[c], 1) << "curve " << c;
    EXPECT_EQ(uses_rev[c], cu.role == CurveRole::Cut ? 1 : 0) << "curve " << c;
  }
}

}  // namespace

TEST(MedialSubdivision2D, RectangleIsCutOneRadiusFromEachBranchVertex) {
  auto sd = kernels_of(tf::rectangle(6, 1));
  check_invariants(sd, "rectangle");
  ASSERT_EQ(sd.kernels.size(), 3u);
  ASSERT_EQ(sd.num_cuts(), 2);
  for (const auto& c : sd.curves)
    if (c.role == CurveRole::Cut) {  // at x = 1 and x = 5 (branch vertices at x = 0.5, 5.5, radius 0.5)
      double x = c.polyline.front().x;
      EXPECT_TRUE(std::abs(x - 1) < 1e-9 || std::abs(x - 5) < 1e-9) << x;
      EXPECT_NEAR(c.polyline.front().x, c.polyline.back().x, 1e-9);
      EXPECT_NEAR(c.length, 1.0, 1e-9);
    }
  for (const auto& k : sd.kernels) EXPECT_EQ(k.num_sides(), 4);
}

TEST(MedialSubdivision2D, SquareIsOneMappedKernel) {
  auto sd = kernels_of(tf::rectangle(1, 1));
  check_invariants(sd, "square");
  ASSERT_EQ(sd.kernels.size(), 1u);
  EXPECT_EQ(sd.kernels[0].num_sides(), 4);
}

TEST(MedialSubdivision2D, LShapeIsCutAtTheReflexCorner) {
  auto sd = kernels_of(tf::l_shape(2, 1));
  check_invariants(sd, "L");
  EXPECT_EQ(sd.kernels.size(), 3u);
  for (const auto& k : sd.kernels) EXPECT_EQ(k.num_sides(), 4);
}

TEST(MedialSubdivision2D, DiscGetsACore) {
  MedialSubdivision2DStats st;
  auto sd = kernels_of(tf::disc(1, 4), &st);
  check_invariants(sd, "disc");
  EXPECT_EQ(st.cores, 1);
  EXPECT_EQ(sd.kernels.size(), 5u);
  for (const auto& k : sd.kernels) EXPECT_EQ(k.num_sides(), 4);
}

TEST(MedialSubdivision2D, AnnulusIsCutIntoSimpleKernels) {
  auto sd = kernels_of(tf::annulus(1, 1.5, 4));
  check_invariants(sd, "annulus");
  EXPECT_GE(sd.kernels.size(), 4u);
  for (const auto& k : sd.kernels) EXPECT_EQ(k.num_sides(), 4);
}

TEST(MedialSubdivision2D, SlotEndsAreCut) {
  auto sd = kernels_of(tf::slot(4, 1));
  check_invariants(sd, "slot");
  EXPECT_GE(sd.kernels.size(), 3u);
}

TEST(MedialSubdivision2D, PlateWithHoles) {
  auto sd = kernels_of(tf::rectangle_with_holes(10, 3, 3, 1));
  check_invariants(sd, "plate");
}

TEST(MedialSubdivision2D, RandomFacesAreTiledByKernels) {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    for (bool arcs : {false, true}) {
      Face f = tf::random_face(seed, 3, arcs);
      Subdivision2D sd;
      try {
        sd = kernels_of(f);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "seed " << seed << " arcs " << arcs << ": " << e.what();
        continue;
      }
      check_invariants(sd, "seed " + std::to_string(seed) + (arcs ? " arcs" : ""));
    }
  }
}

TEST(MedialSubdivision2D, NeckGetsItsMinimumLengthCut) {
  // Two sides pinched towards x = 3: the radius along the medial axis is smallest between the two
  // pinch points, so a cut joins them there (length 1.8, the minimum width).
  LoopInput loop;
  loop.points = {{0, 0}, {3, 0.6}, {6, 0}, {6, 3}, {3, 2.4}, {0, 3}};
  MedialSubdivision2DStats st;
  auto sd = kernels_of(build_face({loop}, "neck"), &st);
  check_invariants(sd, "neck");
  bool found = false;
  for (const auto& c : sd.curves)
    if (c.role == CurveRole::Cut) {
      Vec2 a = c.polyline.front(), b = c.polyline.back();
      bool joins = (dist(a, {3, 0.6}) < 1e-9 && dist(b, {3, 2.4}) < 1e-9) || (dist(b, {3, 0.6}) < 1e-9 && dist(a, {3, 2.4}) < 1e-9);
      if (joins) {
        found = true;
        EXPECT_NEAR(c.length, 1.8, 1e-9);
      }
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(sd.kernels.size(), 2u);
}

TEST(MedialSubdivision2D, ConstrictionBetweenTwoHolesIsCut) {
  // Holes of radius 1 at (3, 2) and (6, 2): between them the radius is smallest on the line of
  // the centres, a local minimum inside the medial edge (toolkit constrictions): cut (4, 2)-(5, 2).
  LoopInput outer, h1, h2;
  outer.points = {{0, 0}, {9, 0}, {9, 4}, {0, 4}};
  h1.points = {{2, 2}, {4, 2}};
  h1.bulges = {1, 1};
  h2.points = {{5, 2}, {7, 2}};
  h2.bulges = {1, 1};
  MedialSubdivision2DStats st;
  auto sd = kernels_of(build_face({outer, h1, h2}, "two holes"), &st);
  check_invariants(sd, "two holes");
  EXPECT_GE(st.constriction_cuts, 1);
  bool found = false;
  for (const auto& c : sd.curves)
    if (c.role == CurveRole::Cut) {
      Vec2 a = c.polyline.front(), b = c.polyline.back();
      if ((dist(a, {4, 2}) < 1e-6 && dist(b, {5, 2}) < 1e-6) || (dist(b, {4, 2}) < 1e-6 && dist(a, {5, 2}) < 1e-6)) {
        found = true;
        EXPECT_NEAR(c.length, 1.0, 1e-6);
      }
    }
  EXPECT_TRUE(found);
}
