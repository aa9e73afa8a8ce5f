// The 2D medial axis: exact cases with known answers, and invariants on many random faces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>

#include "core/errors.hpp"
#include "geometry/face_validation.hpp"
#include "medial/medial_axis_2d.hpp"
#include "support/medial_checks.hpp"
#include "support/test_faces.hpp"
#include "toolkit/toolkit.hpp"

using namespace medmesh;
namespace tf = medmesh::testing;

namespace {

constexpr double kPi = std::numbers::pi;

MedialObject medial(Face f) { return compute_medial_axis_2d(std::make_shared<const Face>(std::move(f))); }

std::vector<int> leaves(const MedialObject& mo) {
  std::vector<int> out;
  for (std::size_t i = 0; i < mo.vertices.size(); ++i)
    if (mo.vertices[i].edges.size() == 1) out.push_back(static_cast<int>(i));
  return out;
}

using medmesh::testing::count_components;

bool has_defining(const std::vector<ObjectRef>& d, ObjectRef r) {
  return std::find(d.begin(), d.end(), r) != d.end();
}

// Every stored sample lies inside the face and at distance r from its boundary; each edge's two
// defining entities are at distance r too.
void expect_samples_on_medial_axis(const MedialObject& mo, double tol, const std::string& what) {
  const Face& f = *mo.face;
  for (std::size_t ei = 0; ei < mo.edges.size(); ++ei) {
    const MedialEdge& e = mo.edges[ei];
    for (const MedialSample& s : e.geometry) {
      Vec2 p = s.p.xy();
      ASSERT_TRUE(f.contains(p)) << what << ": edge " << ei << " sample (" << p.x << ", " << p.y << ") outside";
      double d = f.closest_boundary(p).distance;
      ASSERT_NEAR(d, s.r, tol) << what << ": edge " << ei << " at (" << p.x << ", " << p.y << ")";
      for (const ObjectRef& r : e.defining) ASSERT_NEAR(f.closest(r, p).distance, s.r, tol) << what << " edge " << ei;
    }
  }
  for (std::size_t vi = 0; vi < mo.vertices.size(); ++vi) {
    const MedialVertex& v = mo.vertices[vi];
    ASSERT_NEAR(f.closest_boundary(v.point.xy()).distance, v.radius, tol) << what << ": vertex " << vi;
  }
}

}  // namespace

// ------------------------------------------------------------------ exact cases

TEST(MedialAxis2D, RectangleHasOnePrimaryEdgeAndFourFlaps) {
  const double w = 4, h = 2;
  MedialObject mo = medial(tf::rectangle(w, h));
  ASSERT_NO_THROW(mo.validate());
  ASSERT_EQ(mo.vertices.size(), 6u);
  ASSERT_EQ(mo.edges.size(), 5u);
  int degree3 = 0;
  for (const auto& v : mo.vertices) {
    if (v.edges.size() == 3) {
      ++degree3;
      EXPECT_NEAR(v.radius, h / 2, 1e-14);
      EXPECT_NEAR(v.point.y, h / 2, 1e-14);
      EXPECT_TRUE(std::fabs(v.point.x - h / 2) < 1e-14 || std::fabs(v.point.x - (w - h / 2)) < 1e-14);
    }
  }
  EXPECT_EQ(degree3, 2);
  auto lv = leaves(mo);
  ASSERT_EQ(lv.size(), 4u);
  for (int l : lv) EXPECT_EQ(mo.vertices[l].radius, 0.0);
  int primary = 0;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const MedialEdge& e = mo.edges[i];
    EXPECT_EQ(e.kind, BisectorKind::Line);
    if (!e.primary) continue;
    ++primary;
    EXPECT_NEAR(toolkit::edge_length(mo, static_cast<int>(i)), w - h, 1e-13);
    EXPECT_NEAR(toolkit::min_radius(mo, {EntityKind::Edge, static_cast<int>(i)}).radius, h / 2, 1e-13);
    EXPECT_NEAR(toolkit::max_radius(mo, {EntityKind::Edge, static_cast<int>(i)}).radius, h / 2, 1e-13);
    // Defined by the bottom (edge 0) and top (edge 2) sides.
    EXPECT_TRUE(has_defining(e.defining, {EntityKind::Edge, 0}));
    EXPECT_TRUE(has_defining(e.defining, {EntityKind::Edge, 2}));
  }
  EXPECT_EQ(primary, 1);
}

TEST(MedialAxis2D, SquareHasOneDegreeFourVertex) {
  MedialObject mo = medial(tf::rectangle(3, 3));
  ASSERT_EQ(mo.vertices.size(), 5u);
  ASSERT_EQ(mo.edges.size(), 4u);
  int centre = -1;
  for (std::size_t i = 0; i < mo.vertices.size(); ++i)
    if (mo.vertices[i].edges.size() == 4) centre = static_cast<int>(i);
  ASSERT_GE(centre, 0);
  EXPECT_NEAR(mo.vertices[centre].point.x, 1.5, 1e-14);
  EXPECT_NEAR(mo.vertices[centre].point.y, 1.5, 1e-14);
  EXPECT_NEAR(mo.vertices[centre].radius, 1.5, 1e-14);
  EXPECT_EQ(mo.vertices[centre].defining.size(), 4u);
}

TEST(MedialAxis2D, LShapeHasParabolicEdgesAtTheReflexCorner) {
  // Reflex corner at (2, 2) is object vertex 3.
  MedialObject mo = medial(tf::l_shape(4, 2));
  ASSERT_NO_THROW(mo.validate());
  int parabolas = 0;
  for (const auto& e : mo.edges) {
    if (e.kind != BisectorKind::Parabola) continue;
    ++parabolas;
    EXPECT_TRUE(has_defining(e.defining, {EntityKind::Vertex, 3}));
    // Every point equidistant from the focus (2, 2) and the directrix edge, exactly.
    ASSERT_GT(e.geometry.size(), 8u);
    for (const auto& s : e.geometry) {
      double to_focus = dist(s.p.xy(), Vec2{2, 2});
      double to_line = mo.face->closest(e.defining[0].kind == EntityKind::Edge ? e.defining[0] : e.defining[1], s.p.xy()).distance;
      EXPECT_NEAR(to_focus, to_line, 1e-12);
      EXPECT_NEAR(to_focus, s.r, 1e-12);
    }
  }
  EXPECT_EQ(parabolas, 2);
  EXPECT_EQ(leaves(mo).size(), 5u);  // the five convex corners
}

TEST(MedialAxis2D, SlotHasOneSegmentBetweenTheArcCentres) {
  const double L = 4, R = 1;
  MedialObject mo = medial(tf::slot(L, R));
  ASSERT_NO_THROW(mo.validate());
  ASSERT_EQ(mo.edges.size(), 1u);
  ASSERT_EQ(mo.vertices.size(), 2u);
  const MedialEdge& e = mo.edges[0];
  EXPECT_EQ(e.kind, BisectorKind::Line);
  EXPECT_TRUE(e.primary);
  EXPECT_NEAR(toolkit::edge_length(mo, 0), L, 1e-12);
  for (const auto& v : mo.vertices) {
    EXPECT_NEAR(v.radius, R, 1e-12);
    EXPECT_NEAR(v.point.y, 0, 1e-12);
    EXPECT_TRUE(std::fabs(v.point.x) < 1e-12 || std::fabs(v.point.x - L) < 1e-12);
  }
}

TEST(MedialAxis2D, DiscFromArcsIsOneVertexAtTheCentre) {
  for (int arcs : {2, 3, 4, 7}) {
    MedialObject mo = medial(tf::disc(2.5, arcs));
    ASSERT_EQ(mo.vertices.size(), 1u) << arcs << " arcs";
    EXPECT_EQ(mo.edges.size(), 0u) << arcs << " arcs";
    EXPECT_NEAR(mo.vertices[0].point.x, 0, 1e-12);
    EXPECT_NEAR(mo.vertices[0].point.y, 0, 1e-12);
    EXPECT_NEAR(mo.vertices[0].radius, 2.5, 1e-12);
    std::size_t arc_entities = 0;  // the disc touches every arc (and the joints between them)
    for (const auto& d : mo.vertices[0].defining) arc_entities += d.kind == EntityKind::Edge;
    EXPECT_EQ(arc_entities, static_cast<std::size_t>(arcs));
  }
}

TEST(MedialAxis2D, AnnulusIsOneCycleOnTheMidCircle) {
  const double ri = 1, ro = 2;
  for (int arcs : {2, 3, 4}) {
    MedialObject mo = medial(tf::annulus(ri, ro, arcs));
    ASSERT_NO_THROW(mo.validate());
    EXPECT_EQ(mo.edges.size(), mo.vertices.size()) << arcs;  // one cycle: E - V + 1 = 1
    EXPECT_EQ(count_components(mo), 1);
    for (const auto& v : mo.vertices) EXPECT_EQ(v.edges.size(), 2u);
    double total = 0;
    for (std::size_t i = 0; i < mo.edges.size(); ++i) {
      EXPECT_EQ(mo.edges[i].kind, BisectorKind::Conic);
      total += toolkit::edge_length(mo, static_cast<int>(i));
      for (const auto& s : mo.edges[i].geometry) {
        EXPECT_NEAR(norm(s.p.xy()), 0.5 * (ri + ro), 1e-9);
        EXPECT_NEAR(s.r, 0.5 * (ro - ri), 1e-9);
      }
    }
    EXPECT_NEAR(total, kPi * (ri + ro), 1e-4);
  }
}

TEST(MedialAxis2D, FaceWithHolesHasOneCyclePerHole) {
  for (int holes : {1, 2, 3}) {
    MedialObject mo = medial(tf::rectangle_with_holes(12, 4, holes, 1));
    ASSERT_NO_THROW(mo.validate());
    EXPECT_EQ(count_components(mo), 1);
    EXPECT_EQ(static_cast<int>(mo.edges.size()) - static_cast<int>(mo.vertices.size()) + 1, holes);
    expect_samples_on_medial_axis(mo, 1e-9 * mo.face->diagonal(), "holes");
  }
}

TEST(MedialAxis2D, NoBranchesAtCollinearPoints) {
  // A rectangle whose sides have extra collinear points: same leaves as the plain rectangle.
  Face f = build_face({{{{0, 0}, {1, 0}, {2.5, 0}, {4, 0}, {4, 1}, {4, 2}, {3, 2}, {1.5, 2}, {0, 2}, {0, 0.7}}, {}}},
                      "collinear");
  MedialObject mo = medial(f);
  ASSERT_NO_THROW(mo.validate());
  auto lv = leaves(mo);
  EXPECT_EQ(lv.size(), 4u);
  for (int l : lv) EXPECT_EQ(mo.vertices[l].radius, 0.0);
  for (const auto& v : mo.vertices) EXPECT_LE(v.edges.size(), 3u);
  // The only vertices of degree 2 are where the touching point crosses a collinear point.
  for (const auto& v : mo.vertices) {
    if (v.edges.size() != 2) continue;
    bool touches_vertex = false;
    for (const auto& d : v.defining) touches_vertex = touches_vertex || d.kind == EntityKind::Vertex;
    EXPECT_TRUE(touches_vertex);
  }
  expect_samples_on_medial_axis(mo, 1e-12 * f.diagonal(), "collinear");
}

TEST(MedialAxis2D, NoBranchesAtJointsOfDiscretisedConvexArcs) {
  // Rounded rectangle (tangent fillets of radius 0.5): no convex corner, hence no leaf at the
  // boundary; the branches end at the fillet centres with radius 0.5.
  const double rho = 0.5, b = std::tan(kPi / 8);  // bulge of a quarter arc
  LoopInput l;
  l.points = {{rho, 0}, {6 - rho, 0}, {6, rho}, {6, 3 - rho}, {6 - rho, 3}, {rho, 3}, {0, 3 - rho}, {0, rho}};
  l.bulges = {0, b, 0, b, 0, b, 0, b};
  MedialObject mo = medial(build_face({l}, "rounded"));
  ASSERT_NO_THROW(mo.validate());
  auto lv = leaves(mo);
  ASSERT_EQ(lv.size(), 4u);
  std::vector<Vec2> centres{{rho, rho}, {6 - rho, rho}, {6 - rho, 3 - rho}, {rho, 3 - rho}};
  for (int i : lv) {
    const MedialVertex& v = mo.vertices[i];
    EXPECT_NEAR(v.radius, rho, 1e-9);
    double best = INFINITY;
    for (Vec2 c : centres) best = std::min(best, dist(c, v.point.xy()));
    EXPECT_LT(best, 1e-9);
  }
  EXPECT_EQ(mo.edges.size(), 5u);
}

TEST(MedialAxis2D, ArcFilletedLBracketSamplesAreExact) {
  // L-shape with a concave fillet arc at the inner corner: conic edges between the arc and the
  // opposite sides.
  const double b = std::tan(-kPi / 8);  // quarter arc turning clockwise (concave from inside)
  LoopInput l;
  l.points = {{0, 0}, {4, 0}, {4, 1}, {1.5, 1}, {1, 1.5}, {1, 4}, {0, 4}};
  l.bulges = {0, 0, 0, b, 0, 0, 0};
  Face f = build_face({l}, "fillet-L");
  MedialObject mo = medial(f);
  ASSERT_NO_THROW(mo.validate());
  int conics = 0;
  for (const auto& e : mo.edges) conics += e.kind == BisectorKind::Conic;
  EXPECT_GE(conics, 1);
  expect_samples_on_medial_axis(mo, 1e-7 * f.diagonal(), "fillet-L");
}

// ------------------------------------------------------------------ invariants on random faces

namespace {
void check_random_face(const Face& f, bool straight, const std::string& what) {
  MedialObject mo = compute_medial_axis_2d(std::make_shared<const Face>(f));
  ASSERT_NO_THROW(mo.validate()) << what;
  const double diag = f.diagonal();
  expect_samples_on_medial_axis(mo, (straight ? 1e-9 : 1e-6) * diag, what);
  // Connected, with one independent cycle per hole.
  EXPECT_EQ(count_components(mo), 1) << what;
  int holes = static_cast<int>(f.loops.size()) - 1;
  EXPECT_EQ(static_cast<int>(mo.edges.size()) - static_cast<int>(mo.vertices.size()) + 1, holes) << what;
  if (straight) {
    // Leaves are exactly the convex corners.
    std::set<int> convex;
    for (const auto& v : f.vertices)
      if (f.interior_angle(v.id) < kPi - 1e-9) convex.insert(v.id);
    std::set<int> leaf_corners;
    for (int l : leaves(mo)) {
      const MedialVertex& v = mo.vertices[l];
      EXPECT_EQ(v.radius, 0.0) << what;
      for (const auto& d : v.defining)
        if (d.kind == EntityKind::Vertex) leaf_corners.insert(d.id);
    }
    EXPECT_EQ(leaf_corners, convex) << what;
    EXPECT_EQ(leaves(mo).size(), convex.size()) << what;
  }
  // The union of the discs covers the face: random interior points lie in some disc.
  std::mt19937 rng(12345);
  Box2 b = f.bbox();
  std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y);
  std::vector<MedialSample> all;
  const double step = 0.002 * diag;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    auto s = toolkit::resample(mo, static_cast<int>(i), step);
    all.insert(all.end(), s.begin(), s.end());
  }
  for (const auto& v : mo.vertices) all.push_back({v.point, v.radius});
  int tested = 0;
  for (int k = 0; k < 4000 && tested < 200; ++k) {
    Vec2 q{ux(rng), uy(rng)};
    if (!f.contains(q)) continue;
    ++tested;
    bool covered = false;
    for (const auto& s : all)
      if (dist(q, s.p.xy()) <= s.r + step) { covered = true; break; }
    ASSERT_TRUE(covered) << what << ": (" << q.x << ", " << q.y << ") in no medial disc";
  }
}
}  // namespace

TEST(MedialAxis2D, InvariantsOnRandomPolygonsWithHoles) {
  int checked = 0;
  for (std::uint32_t seed = 1; seed <= 60; ++seed) {
    Face f = tf::random_face(seed, 3, false);
    try {
      validate_face(f);
    } catch (const InputError&) {
      continue;  // the generator made an invalid face: skip it
    }
    check_random_face(f, true, "random polygon " + std::to_string(seed));
    if (HasFatalFailure()) return;
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

TEST(MedialAxis2D, InvariantsOnRandomFacesWithArcs) {
  // MEDMESH_ARC_SEEDS="first-last" runs a wider sweep (the README quotes 101-600); default 101-140.
  std::uint32_t first = 101, last = 140;
  if (const char* env = std::getenv("MEDMESH_ARC_SEEDS")) std::sscanf(env, "%u-%u", &first, &last);
  int checked = 0;
  for (std::uint32_t seed = first; seed <= last; ++seed) {
    Face f = tf::random_face(seed, 3, true);
    try {
      validate_face(f);
    } catch (const InputError&) {
      continue;
    }
    check_random_face(f, false, "random face with arcs " + std::to_string(seed));
    if (HasFatalFailure()) return;
    ++checked;
  }
  EXPECT_GE(checked, 25);
}

TEST(MedialAxis2D, NearTiesCloserThanTheArcPiecesAreComputedAgainFiner) {
  // Two random faces (of seeds 101-600) where four entities almost share a disc, closer together
  // than the arcs' circumscribed pieces (1e-4 of the diagonal): the first pass orders the vertices
  // wrongly (an error of 1.3e-5 and 2.7e-5 of the diagonal, with a neighbour's entity inside a
  // disc); the retry with finer pieces on the arcs involved meets the invariants.
  for (std::uint32_t seed : {357u, 533u}) {
    Face f = tf::random_face(seed, 3, true);
    ASSERT_NO_THROW(validate_face(f));
    MedialAxis2DStats st;
    compute_medial_axis_2d(std::make_shared<const Face>(f), {}, &st);
    EXPECT_EQ(st.arc_retries, 1) << seed;
    check_random_face(f, false, "random face with arcs " + std::to_string(seed));
    if (HasFatalFailure()) return;
  }
  // A straight face is never computed again.
  MedialAxis2DStats st;
  compute_medial_axis_2d(std::make_shared<const Face>(tf::random_face(7, 3, false)), {}, &st);
  EXPECT_EQ(st.arc_retries, 0);
}

TEST(MedialAxis2D, StarPolygonsOfManySegments) {
  for (int n : {1000, 20000}) {
    Face f = tf::star_polygon(n, 3);
    MedialAxis2DStats st;
    MedialObject mo = compute_medial_axis_2d(std::make_shared<const Face>(f), {}, &st);
    ASSERT_NO_THROW(mo.validate());
    EXPECT_EQ(st.sites, static_cast<std::size_t>(n));
    EXPECT_EQ(count_components(mo), 1);
    EXPECT_EQ(mo.edges.size() + 1, mo.vertices.size());  // a tree
    // Spot-check samples exactly (a full check is quadratic).
    const double diag = f.diagonal();
    for (std::size_t i = 0; i < mo.edges.size(); i += std::max<std::size_t>(1, mo.edges.size() / 300))
      for (const auto& s : mo.edges[i].geometry)
        ASSERT_NEAR(f.closest_boundary(s.p.xy()).distance, s.r, 1e-9 * diag);
  }
}
