// Reproducers of bugs reported against segment Voronoi / segment Delaunay graph libraries, run
// through compute_medial_axis_2d. The inputs are the exact coordinates posted in the issues; where
// the issue gives open polylines or a segment tree, the face is the smallest simple polygon that has
// the reported segments as boundary pieces (the comment above each test says how it was closed).
//
// Every test asserts the same invariants: the computation runs clean (no exception, well under the
// time limit, no hang), the medial object passes validate(), it is a tree (these faces are simply
// connected), every medial vertex and every edge sample lies in the face at distance r from the
// boundary (within 1e-9 of the diagonal: the faces are straight, so the geometry is exact), each
// convex corner ends a flap (a medial vertex on it with r = 0) and every boundary edge and reflex
// vertex defines at least one medial edge (no missing Voronoi edges).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "geometry/face_builder.hpp"
#include "geometry/face_validation.hpp"
#include "medial/medial_axis_2d.hpp"

namespace medmesh {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kTimeLimit = std::chrono::seconds(10);

Face polygon(const std::vector<Vec2>& points, const std::string& source) {
  return build_face({LoopInput{points, {}}}, source);
}

// Runs the algorithm on its own thread so that a hang is reported instead of waiting for the
// ctest timeout. A run that does not finish in time cannot be cancelled: the test process is
// ended after the failure is printed.
MedialObject compute_with_deadline(const FacePtr& face, MedialAxis2DStats* stats, double* seconds) {
  auto task = std::make_shared<std::packaged_task<MedialObject()>>(
      [face, stats] { return compute_medial_axis_2d(face, {}, stats); });
  std::future<MedialObject> result = task->get_future();
  auto t0 = Clock::now();
  std::thread([task] { (*task)(); }).detach();
  if (result.wait_for(kTimeLimit) != std::future_status::ready) {
    ADD_FAILURE() << face->source << ": compute_medial_axis_2d did not finish within "
                  << kTimeLimit.count() << " s (hang)";
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(1);
  }
  *seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result.get();  // rethrows what the algorithm threw
}

// The checks shared by every reproducer.
void check_medial_axis(const Face& input) {
  SCOPED_TRACE(input.source);
  auto face = std::make_shared<const Face>(input);
  ASSERT_NO_THROW(validate_face(*face)) << "the reproducer face itself must be valid";

  const double diag = face->diagonal();
  const double tol = 1e-9 * diag;
  MedialAxis2DStats stats;
  double seconds = 0;
  MedialObject mo;
  try {
    mo = compute_with_deadline(face, &stats, &seconds);
  } catch (const std::exception& e) {
    FAIL() << "compute_medial_axis_2d threw: " << e.what();
  }
  EXPECT_LT(seconds, std::chrono::duration<double>(kTimeLimit).count());
  ASSERT_NO_THROW(mo.validate());
  ASSERT_FALSE(mo.vertices.empty());
  ASSERT_FALSE(mo.edges.empty());

  // Simply connected face: the medial axis is a tree (connected, E = V - 1).
  EXPECT_EQ(mo.edges.size() + 1, mo.vertices.size()) << "not a tree: a missing or extra edge";
  {
    std::vector<bool> seen(mo.vertices.size(), false);
    std::vector<int> stack{0};
    seen[0] = true;
    std::size_t reached = 1;
    while (!stack.empty()) {
      int v = stack.back();
      stack.pop_back();
      for (int ei : mo.vertices[v].edges) {
        const MedialEdge& e = mo.edges[ei];
        for (int w : {e.v0, e.v1}) {
          if (!seen[w]) {
            seen[w] = true;
            ++reached;
            stack.push_back(w);
          }
        }
      }
    }
    EXPECT_EQ(reached, mo.vertices.size()) << "the medial axis is not connected";
  }

  // Every point is inside the face and at distance r from the boundary. Points within the
  // tolerance of the boundary (the r = 0 ends of the flaps) count as inside.
  std::size_t checked = 0, outside = 0, off_radius = 0;
  double worst = 0;
  std::string worst_where;
  auto check_point = [&](Vec2 p, double r, const std::string& where) {
    ++checked;
    double d = face->closest_boundary(p).distance;
    if (!face->contains(p) && d > tol) {
      if (outside++ == 0) ADD_FAILURE() << where << " at (" << p.x << ", " << p.y << ") is outside the face";
    }
    double err = std::fabs(d - r);
    if (err > worst) {
      worst = err;
      std::ostringstream m;
      m.precision(17);
      m << where << " at (" << p.x << ", " << p.y << ") r = " << r << ", boundary distance " << d;
      worst_where = m.str();
    }
    if (err > tol) ++off_radius;
    EXPECT_GE(r, -tol) << where;
  };
  for (std::size_t i = 0; i < mo.vertices.size(); ++i)
    check_point(mo.vertices[i].point.xy(), mo.vertices[i].radius, "vertex " + std::to_string(i));
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const MedialEdge& e = mo.edges[i];
    EXPECT_GE(e.geometry.size(), 2u) << "edge " << i;
    for (std::size_t k = 0; k < e.geometry.size(); ++k)
      check_point(e.geometry[k].p.xy(), e.geometry[k].r,
                  "edge " + std::to_string(i) + " sample " + std::to_string(k));
  }
  EXPECT_EQ(outside, 0u) << "of " << checked << " points";
  EXPECT_EQ(off_radius, 0u) << "of " << checked << " points are not at distance r (tolerance " << tol
                            << "); worst error " << worst << ": " << worst_where;

  // No missing Voronoi edges: every boundary edge and every reflex vertex defines a medial edge,
  // every convex corner ends a flap.
  std::set<ObjectRef> defining;
  for (const MedialEdge& e : mo.edges) defining.insert(e.defining.begin(), e.defining.end());
  for (const ObjectEdge& oe : face->edges)
    EXPECT_TRUE(defining.count({EntityKind::Edge, oe.id})) << "boundary edge " << oe.id << " defines no medial edge";
  constexpr double kPi = std::numbers::pi;
  for (const ObjectVertex& ov : face->vertices) {
    double angle = face->interior_angle(ov.id);
    if (angle > kPi + 1e-6) {
      EXPECT_TRUE(defining.count({EntityKind::Vertex, ov.id}))
          << "reflex vertex " << ov.id << " (" << ov.p.x << ", " << ov.p.y << ") defines no medial edge";
    } else if (angle < kPi - 1e-6) {
      bool flap_end = false;
      for (const MedialVertex& mv : mo.vertices)
        flap_end = flap_end || (dist(mv.point.xy(), ov.p) <= tol && mv.radius <= tol);
      EXPECT_TRUE(flap_end) << "no medial vertex with r = 0 on convex corner " << ov.id << " (" << ov.p.x << ", "
                            << ov.p.y << ")";
    }
  }
}

// https://github.com/CGAL/cgal/issues/4030
// Segment_Delaunay_graph_2 raised CGAL::Assertion_exception (is_finite()) in draw_dual() for a
// 5-segment tree (a chain P1..P5 plus a branch P3-P6) with a sqrt-less exact number type (Gmpq):
// a negative number reached a square root (fixed by CGAL PR #4035). The tree has a vertex of
// degree 3, so no simple polygon has all five segments on its boundary: this face is the chain
// P1-P2-P3-P4-P5 closed by P5-P1 (a convex pentagon with 4 of the 5 segments, and the 3 segments
// of the maintainers' first reduction s P1 P2, s P2 P3, s P4 P5); the next test has the branch.
TEST(Reproducers, Cgal4030Chain) {
  check_medial_axis(polygon({{1641019.0, 563174.7},
                             {1640997.5, 563175.9},
                             {1640954.5, 563173.5},
                             {1640948.0, 563161.5},
                             {1640946.5, 563141.2}},
                            "CGAL issue 4030 chain"));
}

// https://github.com/CGAL/cgal/issues/4030
// Same issue; the remaining segment P3-P6 of the tree with the chain P1-P2-P3, closed by P6-P1:
// a thin convex quadrilateral (P2 and P3 are about 2.3 units from the 108-unit closing side).
TEST(Reproducers, Cgal4030Branch) {
  check_medial_axis(polygon({{1641019.0, 563174.7},
                             {1640997.5, 563175.9},
                             {1640954.5, 563173.5},
                             {1640910.6, 563168.9}},
                            "CGAL issue 4030 branch"));
}

// https://github.com/CGAL/cgal/issues/4030
// Same issue, the maintainers' second 3-segment reduction of the reporter's larger data set:
// s Q1 Q2, s Q2 Q3 (collinear in decimal: both steps are (-10, 38.5)) and s R1 R2, closed into
// the convex polygon Q1 Q2 Q3 R2 R1 (Q2 is a straight-angle vertex).
TEST(Reproducers, Cgal4030SecondReduction) {
  check_medial_axis(polygon({{1752872.9, 520449.5},
                             {1752862.9, 520488.0},
                             {1752852.9, 520526.5},
                             {1753159.5, 520466.4},
                             {1753162.3, 520452.6}},
                            "CGAL issue 4030 second reduction"));
}

// https://github.com/CGAL/cgal/issues/7978
// Segment_Delaunay_graph_2::insert hit an assertion violation when the open polyline A-B-C-D-E was
// inserted segment by segment with Segment_Delaunay_graph_traits_2 on the inexact-constructions
// kernel (labelled "Not a bug": that traits class needs exact arithmetic, the filtered traits
// must be used). A, B, C are collinear in decimal (equal steps (-0.09133047, 1.19204055)), so B
// is a nearly straight vertex in double. Face: the polyline closed by E-A (convex pentagon).
TEST(Reproducers, Cgal7978NearlyCollinearPolyline) {
  check_medial_axis(polygon({{379.64508315, 597.52865773999997},
                             {379.55375268, 598.72069828999997},
                             {379.46242221, 599.91273883999997},
                             {379.65931647000002, 601.10477938999998},
                             {379.85739683999998, 601.73934823999991}},
                            "CGAL issue 7978"));
}

// https://github.com/boostorg/polygon/issues/43
// Boost.Polygon's segment Voronoi diagram of this 6-point polygon (the smallest distilled from
// Boost trac ticket 12707) missed edges: no Voronoi vertex was placed at a concave corner, because
// imprecise circle events changed the topology (the reporter: the second point needs y = 1;
// 0, -1 or larger values give a correct diagram).
TEST(Reproducers, BoostPolygon43Hexagon) {
  check_medial_axis(polygon({{0, 10000000},
                             {700000, 1},
                             {700000, 9000000},
                             {9100000, 9000000},
                             {9100000, 0},
                             {10000000, 10000000}},
                            "Boost.Polygon issue 43 hexagon"));
}

// https://github.com/boostorg/polygon/issues/43
// Same issue, the reporter's quad with three collinear vertices on x = a + 35058881: the diagram
// was wrong for a = -4..0 (a secondary Voronoi edge not connected to an input vertex) and right
// for a <= -5 and a >= 1. All of a = -5..1 are run.
TEST(Reproducers, BoostPolygon43CollinearQuad) {
  const double shift = 35058881;
  for (int a = -5; a <= 1; ++a) {
    check_medial_axis(polygon({{a + shift, -35000000},
                               {a + shift, -25732145},
                               {a + shift, -19586070},
                               {-66716086 + shift, -35000000}},
                              "Boost.Polygon issue 43 quad a = " + std::to_string(a)));
  }
}

}  // namespace
}  // namespace medmesh
