// Tests of the medial object toolkit (Price, Stops & Butlin, IMR 1995) on medial objects built by
// hand over faces with known exact medial axes.
#include "toolkit/toolkit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "core/errors.hpp"
#include "geometry/face_builder.hpp"
#include "medial/medial_axis_2d.hpp"
#include "support/test_faces.hpp"
#include "toolkit/inspect.hpp"

namespace medmesh {
namespace {
std::vector<medmesh::MedialRef> as_vector(std::span<const medmesh::MedialRef> s) { return {s.begin(), s.end()}; }
}  // namespace

namespace {

using namespace medmesh::toolkit;
constexpr double kEps = 1e-12;
const double kSqrt2 = std::sqrt(2.0);

ObjectRef OE(int id) { return {EntityKind::Edge, id}; }
ObjectRef OV(int id) { return {EntityKind::Vertex, id}; }
MedialRef ME(int id) { return {EntityKind::Edge, id}; }
MedialRef MV(int id) { return {EntityKind::Vertex, id}; }
MedialRef MF(int id) { return {EntityKind::Face, id}; }

int add_vertex(MedialObject& mo, Vec2 p, double r, std::vector<ObjectRef> defining,
               std::vector<TouchingPoint> touching = {}) {
  MedialVertex v;
  v.point = Vec3(p);
  v.radius = r;
  v.defining = std::move(defining);
  v.touching = std::move(touching);
  mo.vertices.push_back(v);
  return static_cast<int>(mo.vertices.size()) - 1;
}

/// Adds an edge from v0 to v1 with the given interior geometry (ends are the vertices).
int add_edge(MedialObject& mo, int v0, int v1, std::vector<ObjectRef> defining, bool primary = true,
             BisectorKind kind = BisectorKind::Line, std::vector<MedialSample> interior = {}) {
  MedialEdge e;
  e.v0 = v0;
  e.v1 = v1;
  e.primary = primary;
  e.kind = kind;
  e.defining = std::move(defining);
  e.geometry.push_back({mo.vertices[v0].point, mo.vertices[v0].radius});
  for (const auto& s : interior) e.geometry.push_back(s);
  e.geometry.push_back({mo.vertices[v1].point, mo.vertices[v1].radius});
  int id = static_cast<int>(mo.edges.size());
  mo.edges.push_back(e);
  mo.vertices[v0].edges.push_back(id);
  mo.vertices[v1].edges.push_back(id);
  return id;
}

// Rectangle 0..4 x 0..2, points in file order (0,0) (4,0) (4,2) (0,2): object vertices 0..3 in that
// order; object edges 0 bottom (0,0)->(4,0), 1 right (4,0)->(4,2), 2 top (4,2)->(0,2), 3 left
// (0,2)->(0,0), each with parameter 0..1 in that direction.
// Medial axis: vertices 0 (1,1) and 1 (3,1) of radius 1, corners 2 (0,0), 3 (4,0), 4 (4,2), 5 (0,2);
// edge 0 primary (1,1)->(3,1) between bottom and top; flaps 1 (0,0)->(1,1), 2 (1,1)->(0,2),
// 3 (3,1)->(4,0), 4 (3,1)->(4,2).
MedialObject rectangle_medial() {
  MedialObject mo;
  mo.dimension = 2;
  mo.face = std::make_shared<const Face>(build_face({LoopInput{{{0, 0}, {4, 0}, {4, 2}, {0, 2}}, {}}}, "rect"));
  add_vertex(mo, {1, 1}, 1, {OE(0), OE(2), OE(3)},
             {{OE(0), Vec3(1, 0, 0), 0.25}, {OE(2), Vec3(1, 2, 0), 0.75}, {OE(3), Vec3(0, 1, 0), 0.5}});
  add_vertex(mo, {3, 1}, 1, {OE(0), OE(1), OE(2)},
             {{OE(0), Vec3(3, 0, 0), 0.75}, {OE(1), Vec3(4, 1, 0), 0.5}, {OE(2), Vec3(3, 2, 0), 0.25}});
  add_vertex(mo, {0, 0}, 0, {OV(0)}, {{OV(0), Vec3(0, 0, 0), 0}});
  add_vertex(mo, {4, 0}, 0, {OV(1)}, {{OV(1), Vec3(4, 0, 0), 0}});
  add_vertex(mo, {4, 2}, 0, {OV(2)}, {{OV(2), Vec3(4, 2, 0), 0}});
  add_vertex(mo, {0, 2}, 0, {OV(3)}, {{OV(3), Vec3(0, 2, 0), 0}});
  add_edge(mo, 0, 1, {OE(0), OE(2)});
  add_edge(mo, 2, 0, {OE(3), OE(0)}, false);
  add_edge(mo, 0, 5, {OE(2), OE(3)}, false);
  add_edge(mo, 1, 3, {OE(0), OE(1)}, false);
  add_edge(mo, 1, 4, {OE(1), OE(2)}, false);
  mo.build_index();
  return mo;
}

// A 6 x 4 rectangle with two triangular notches whose reflex tips (3,1) (object vertex 2) and
// (3,3) (object vertex 7) face each other. Between them the medial axis is their perpendicular
// bisector y = 2 for 2 <= x <= 4, radius sqrt((x-3)^2 + 1): a constriction of radius 1 at (3,2).
// Only that edge is modelled, stored as a Line edge with its two ends (radius sqrt 2 at both).
MedialObject notch_medial(bool with_face = true) {
  MedialObject mo;
  mo.dimension = 2;
  if (with_face)
    mo.face = std::make_shared<const Face>(build_face(
        {LoopInput{{{0, 0}, {2, 0}, {3, 1}, {4, 0}, {6, 0}, {6, 4}, {4, 4}, {3, 3}, {2, 4}, {0, 4}}, {}}}, "notch"));
  add_vertex(mo, {2, 2}, kSqrt2, {OV(2), OV(7), OE(1), OE(7)});
  add_vertex(mo, {4, 2}, kSqrt2, {OV(2), OV(7), OE(2), OE(6)});
  add_edge(mo, 0, 1, {OV(2), OV(7)});
  mo.build_index();
  return mo;
}

// L-shape: 4 x 4 square without its top-right 2 x 2 quarter; object vertex 3 is the reflex corner
// (2,2), object edge 0 the bottom (0,0)->(4,0). The medial edge between them is the parabola
// y = 1 + (x-2)^2/4 from (2,1) (radius 1) to where it meets the bisector y = x of the corner (0,0),
// at x* = 4 - 2 sqrt 2 (radius x*). Sampled with 200 chords; radius = y.
const double kXStar = 4 - 2 * std::sqrt(2.0);
double parabola_y(double x) { return 1 + (x - 2) * (x - 2) / 4; }
MedialObject parabola_medial() {
  MedialObject mo;
  mo.dimension = 2;
  mo.face = std::make_shared<const Face>(
      build_face({LoopInput{{{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}, {}}}, "L"));
  add_vertex(mo, {2, 1}, 1, {OV(3), OE(0), OE(2)});
  add_vertex(mo, {kXStar, kXStar}, kXStar, {OV(3), OE(0), OE(5)});
  std::vector<MedialSample> interior;
  const int n = 200;
  for (int i = 1; i < n; ++i) {
    double x = 2 + (kXStar - 2) * i / n;
    interior.push_back({Vec3(x, parabola_y(x), 0), parabola_y(x)});
  }
  add_edge(mo, 0, 1, {OV(3), OE(0)}, true, BisectorKind::Parabola, interior);
  mo.build_index();
  return mo;
}

double polyline_length(const MedialEdge& e) {
  double l = 0;
  for (std::size_t i = 1; i < e.geometry.size(); ++i) l += dist(e.geometry[i - 1].p, e.geometry[i].p);
  return l;
}

Vec3 lerp_point(Vec3 a, Vec3 b, double f) { return a + (b - a) * f; }

void expect_vec(Vec3 a, Vec3 b, double tol = kEps) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// ------------------------------------------------------------------ the data structure

TEST(Toolkit, BisectorKindNames) {
  EXPECT_EQ(to_string(BisectorKind::Line), "line");
  EXPECT_EQ(to_string(BisectorKind::Parabola), "parabola");
  EXPECT_EQ(to_string(BisectorKind::Conic), "conic");
  EXPECT_EQ(to_string(BisectorKind::Sampled), "sampled");
}

TEST(Toolkit, IndexIsSortedAndUnique) {
  MedialObject mo = rectangle_medial();
  // The bottom edge defines both inner vertices, the primary edge and the two flaps at its corners.
  std::vector<MedialRef> want{MV(0), MV(1), ME(0), ME(1), ME(3)};
  EXPECT_EQ(as_vector(mo.medial_of(OE(0))), want);
  EXPECT_EQ(as_vector(mo.medial_of(OV(2))), (std::vector<MedialRef>{MV(4)}));
  EXPECT_TRUE(mo.medial_of(OE(42)).empty());
  // Duplicated defining entries are reported once.
  mo.edges[0].defining.push_back(OE(0));
  mo.vertices[0].defining.push_back(OE(0));
  mo.build_index();
  EXPECT_EQ(as_vector(mo.medial_of(OE(0))), want);
}

TEST(Toolkit, ValidateAcceptsConsistentObjects) {
  EXPECT_NO_THROW(rectangle_medial().validate());
  EXPECT_NO_THROW(notch_medial().validate());
  EXPECT_NO_THROW(parabola_medial().validate());
}

TEST(Toolkit, ValidateDetectsBrokenIncidence) {
  {  // vertex 1 no longer lists the primary edge 0 that ends at it
    MedialObject mo = rectangle_medial();
    auto& l = mo.vertices[1].edges;
    l.erase(std::find(l.begin(), l.end(), 0));
    try {
      mo.validate();
      FAIL() << "no throw";
    } catch (const InternalError& e) {
      EXPECT_NE(std::string(e.what()).find("edge 0"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("vertex 1"), std::string::npos) << e.what();
    }
  }
  {  // vertex 2 lists an edge that does not end at it
    MedialObject mo = rectangle_medial();
    mo.vertices[2].edges.push_back(4);
    EXPECT_THROW(mo.validate(), InternalError);
  }
  {  // id out of range
    MedialObject mo = rectangle_medial();
    mo.edges[3].v1 = 17;
    EXPECT_THROW(mo.validate(), InternalError);
  }
  {
    MedialObject mo = rectangle_medial();
    mo.vertices[0].edges.push_back(-1);
    EXPECT_THROW(mo.validate(), InternalError);
  }
  {  // geometry does not end at its vertex
    MedialObject mo = rectangle_medial();
    mo.edges[0].geometry.back().p.x += 1e-3;
    EXPECT_THROW(mo.validate(), InternalError);
    mo.tolerance = 1e-2;  // within an explicit tolerance it passes
    EXPECT_NO_THROW(mo.validate());
  }
  {  // empty geometry
    MedialObject mo = rectangle_medial();
    mo.edges[2].geometry.clear();
    EXPECT_THROW(mo.validate(), InternalError);
  }
}

// ------------------------------------------------------------------ (1) radius

TEST(Toolkit, RadiusOnPrimaryEdgeIsOneEverywhere) {
  MedialObject mo = rectangle_medial();
  for (double x : {1.0, 1.3, 2.0, 2.7, 3.0}) {
    double off = -1;
    EXPECT_NEAR(radius_at(mo, Vec3(x, 1, 0), ME(0), &off), 1.0, kEps) << x;
    EXPECT_NEAR(off, 0.0, kEps);
  }
  // Slightly off the axis: projected, and the distance is reported.
  double off = -1;
  EXPECT_NEAR(radius_at(mo, Vec3(2, 1.1, 0), ME(0), &off), 1.0, kEps);
  EXPECT_NEAR(off, 0.1, kEps);
}

TEST(Toolkit, RadiusOnFlapIsDistanceToBoundary) {
  MedialObject mo = rectangle_medial();
  EXPECT_NEAR(radius_at(mo, Vec3(0.25, 0.25, 0), ME(1)), 0.25, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(0.5, 1.5, 0), ME(2)), 0.5, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(3.9, 0.1, 0), ME(3)), 0.1, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(3.2, 1.2, 0), ME(4)), 0.8, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(0, 0, 0), ME(1)), 0.0, kEps);
}

TEST(Toolkit, RadiusAtVertexAndNearestEntity) {
  MedialObject mo = rectangle_medial();
  double off = -1;
  EXPECT_DOUBLE_EQ(radius_at(mo, Vec3(3, 1, 0), MV(1), &off), 1.0);
  EXPECT_NEAR(off, 0.0, kEps);
  EXPECT_DOUBLE_EQ(radius_at(mo, Vec3(3, 1.5, 0), MV(1), &off), 1.0);
  EXPECT_NEAR(off, 0.5, kEps);
  // on.id < 0: the nearest medial entity.
  EXPECT_NEAR(radius_at(mo, Vec3(2, 1.05, 0), {}, &off), 1.0, kEps);
  EXPECT_NEAR(off, 0.05, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(3.5, 0.5, 0), {}, &off), 0.5, kEps);
  EXPECT_NEAR(off, 0.0, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(0.3, 1.7, 0), {}, &off), 0.3, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(0, 0, 0), {}, &off), 0.0, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(1, 1, 0), {}, &off), 1.0, kEps);
}

TEST(Toolkit, RadiusIsExactNotInterpolated) {
  // Both stored end radii are sqrt 2; the exact radius at the middle is 1.
  MedialObject mo = notch_medial();
  EXPECT_NEAR(radius_at(mo, Vec3(3, 2, 0), ME(0)), 1.0, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(2.5, 2, 0), ME(0)), std::sqrt(1.25), kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(3, 2, 0)), 1.0, kEps);
  // Without the face only the stored samples are known: linear interpolation.
  MedialObject bare = notch_medial(false);
  EXPECT_NEAR(radius_at(bare, Vec3(3, 2, 0), ME(0)), kSqrt2, kEps);
  EXPECT_NEAR(point_at_length(bare, 0, 1).r, kSqrt2, kEps);
}

TEST(Toolkit, RadiusOnSampledParabola) {
  MedialObject mo = parabola_medial();
  for (double x : {1.9, 1.5, 1.2}) {
    double y = parabola_y(x), off = -1;
    EXPECT_NEAR(radius_at(mo, Vec3(x, y, 0), ME(0), &off), y, 1e-6) << x;
    EXPECT_LT(off, 1e-6);
  }
}

// ------------------------------------------------------------------ (2) (3) length, area

TEST(Toolkit, EdgeLength) {
  MedialObject mo = rectangle_medial();
  EXPECT_NEAR(edge_length(mo, 0), 2.0, kEps);
  for (int e = 1; e <= 4; ++e) EXPECT_NEAR(edge_length(mo, e), kSqrt2, kEps) << e;
  EXPECT_NEAR(edge_length(notch_medial(), 0), 2.0, kEps);
  // The parabola: the true curve length, u sqrt(1+u^2) + asinh(u) with u = sqrt 2 - 1.
  MedialObject p = parabola_medial();
  double u = kSqrt2 - 1;
  double exact = u * std::sqrt(1 + u * u) + std::asinh(u);
  EXPECT_NEAR(edge_length(p, 0), polyline_length(p.edges[0]), kEps);
  EXPECT_NEAR(edge_length(p, 0), exact, 1e-5);
  EXPECT_GT(edge_length(p, 0), dist(p.vertices[0].point, p.vertices[1].point) + 1e-3);  // not the chord
}

TEST(Toolkit, FaceAreaThrowsIn2D) {
  MedialObject mo = rectangle_medial();
  try {
    face_area(mo, 0);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("no faces"), std::string::npos) << e.what();
  }
}

MedialObject square_sheet() {
  // A 3D medial object: one unit-square medial face in the plane z = 1, radius = x.
  MedialObject mo;
  mo.dimension = 3;
  MedialFace f;
  f.defining = {{EntityKind::Face, 1}, {EntityKind::Face, 2}};
  f.points = {{Vec3(0, 0, 1), 0}, {Vec3(1, 0, 1), 1}, {Vec3(1, 1, 1), 1}, {Vec3(0, 1, 1), 0}};
  f.triangles = {{0, 1, 2}, {0, 2, 3}};
  mo.faces.push_back(f);
  mo.build_index();
  return mo;
}

TEST(Toolkit, FaceAreaAndRadiusIn3D) {
  MedialObject mo = square_sheet();
  EXPECT_NEAR(face_area(mo, 0), 1.0, kEps);
  EXPECT_THROW(face_area(mo, 1), InvalidArgument);
  double off = -1;
  EXPECT_NEAR(radius_at(mo, Vec3(0.25, 0.6, 1.5), MF(0), &off), 0.25, kEps);
  EXPECT_NEAR(off, 0.5, kEps);
  EXPECT_NEAR(radius_at(mo, Vec3(0.75, 0.2, 1), {}, &off), 0.75, kEps);
  EXPECT_NEAR(min_radius(mo, MF(0)).radius, 0.0, kEps);
  EXPECT_NEAR(max_radius(mo, MF(0)).radius, 1.0, kEps);
  EXPECT_NEAR(max_radius(mo, MF(0)).point.x, 1.0, kEps);
  EXPECT_EQ(defining_entities(mo, MF(0)).size(), 2u);
  EXPECT_EQ(medial_entities(mo, {EntityKind::Face, 2}), (std::vector<MedialRef>{MF(0)}));
}

// ------------------------------------------------------------------ (4) (5) defining / medial entities

TEST(Toolkit, DefiningAndMedialEntities) {
  MedialObject mo = rectangle_medial();
  EXPECT_EQ(defining_entities(mo, ME(0)), (std::vector<ObjectRef>{OE(0), OE(2)}));
  EXPECT_EQ(defining_entities(mo, ME(1)), (std::vector<ObjectRef>{OE(3), OE(0)}));
  EXPECT_EQ(defining_entities(mo, MV(1)), (std::vector<ObjectRef>{OE(0), OE(1), OE(2)}));
  EXPECT_EQ(defining_entities(mo, MV(2)), (std::vector<ObjectRef>{OV(0)}));
  EXPECT_EQ(medial_entities(mo, OE(1)), (std::vector<MedialRef>{MV(1), ME(3), ME(4)}));
  EXPECT_EQ(medial_entities(mo, OV(3)), (std::vector<MedialRef>{MV(5)}));
  EXPECT_THROW(medial_entities(mo, OE(4)), InvalidArgument);
  EXPECT_THROW(medial_entities(mo, OV(-1)), InvalidArgument);
  EXPECT_THROW(medial_entities(mo, {EntityKind::Face, 0}), InvalidArgument);
  EXPECT_THROW(defining_entities(mo, ME(5)), InvalidArgument);
  EXPECT_THROW(defining_entities(mo, MV(-1)), InvalidArgument);
  EXPECT_THROW(defining_entities(mo, MF(0)), InvalidArgument);
}

// ------------------------------------------------------------------ (6) touching points

TEST(Toolkit, TouchingPointsOnPrimaryEdge) {
  MedialObject mo = rectangle_medial();
  auto t = touching_points(mo, ME(0), Vec3(2, 1, 0));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].entity, OE(0));
  expect_vec(t[0].point, Vec3(2, 0, 0));
  EXPECT_NEAR(t[0].parameter, 0.5, kEps);
  EXPECT_EQ(t[1].entity, OE(2));
  expect_vec(t[1].point, Vec3(2, 2, 0));
  EXPECT_NEAR(t[1].parameter, 0.5, kEps);
  // Off the middle the parameters show the orientations: bottom runs +x, top runs -x.
  t = touching_points(mo, ME(0), Vec3(1.5, 1.2, 0));  // projected onto (1.5, 1)
  ASSERT_EQ(t.size(), 2u);
  expect_vec(t[0].point, Vec3(1.5, 0, 0));
  EXPECT_NEAR(t[0].parameter, 0.375, kEps);
  expect_vec(t[1].point, Vec3(1.5, 2, 0));
  EXPECT_NEAR(t[1].parameter, 0.625, kEps);
}

TEST(Toolkit, TouchingPointsOnFlapVertexAndVertexDefinedEdge) {
  MedialObject mo = rectangle_medial();
  auto t = touching_points(mo, ME(1), Vec3(0.5, 0.5, 0));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].entity, OE(3));  // left edge, (0,2) -> (0,0)
  expect_vec(t[0].point, Vec3(0, 0.5, 0));
  EXPECT_NEAR(t[0].parameter, 0.75, kEps);
  EXPECT_EQ(t[1].entity, OE(0));
  expect_vec(t[1].point, Vec3(0.5, 0, 0));
  EXPECT_NEAR(t[1].parameter, 0.125, kEps);
  // A vertex: its stored touching points, p ignored.
  t = touching_points(mo, MV(0), Vec3(99, 99, 0));
  ASSERT_EQ(t.size(), 3u);
  expect_vec(t[2].point, Vec3(0, 1, 0));
  EXPECT_NEAR(t[2].parameter, 0.5, kEps);
  // An edge defined by two object vertices: they are the touching points, parameter 0.
  MedialObject n = notch_medial();
  t = touching_points(n, ME(0), Vec3(2.5, 2, 0));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].entity, OV(2));
  expect_vec(t[0].point, Vec3(3, 1, 0));
  EXPECT_EQ(t[0].parameter, 0.0);
  expect_vec(t[1].point, Vec3(3, 3, 0));
  // Point on the parabola: the reflex corner and the foot on the bottom edge.
  MedialObject p = parabola_medial();
  double x = 1.5, y = parabola_y(x);
  t = touching_points(p, ME(0), Vec3(x, y, 0));
  ASSERT_EQ(t.size(), 2u);
  expect_vec(t[0].point, Vec3(2, 2, 0));
  EXPECT_NEAR(t[1].point.x, x, 1e-6);
  EXPECT_NEAR(t[1].point.y, 0, kEps);
  EXPECT_NEAR(t[1].parameter, x / 4, 1e-6);
  EXPECT_THROW(touching_points(mo, ME(9), Vec3()), InvalidArgument);
  EXPECT_THROW(touching_points(mo, MV(6), Vec3()), InvalidArgument);
  EXPECT_THROW(touching_points(mo, MF(0), Vec3()), InvalidArgument);
}

// ------------------------------------------------------------------ intermediate: radius extremes

TEST(Toolkit, MinMaxRadiusOnFlaps) {
  MedialObject mo = rectangle_medial();
  // Flap 1 runs from the corner (0,0) to (1,1).
  RadiusExtreme lo = min_radius(mo, ME(1)), hi = max_radius(mo, ME(1));
  EXPECT_NEAR(lo.radius, 0.0, kEps);
  expect_vec(lo.point, Vec3(0, 0, 0), 1e-9);
  EXPECT_NEAR(lo.s, 0.0, 1e-9);
  EXPECT_NEAR(hi.radius, 1.0, kEps);
  expect_vec(hi.point, Vec3(1, 1, 0), 1e-9);
  EXPECT_NEAR(hi.s, kSqrt2, 1e-9);
  // Flap 3 runs from (3,1) to the corner (4,0).
  lo = min_radius(mo, ME(3));
  EXPECT_NEAR(lo.radius, 0.0, kEps);
  expect_vec(lo.point, Vec3(4, 0, 0), 1e-9);
  EXPECT_NEAR(lo.s, kSqrt2, 1e-9);
  EXPECT_NEAR(max_radius(mo, ME(3)).s, 0.0, 1e-9);
  // Primary edge: constant 1. Vertices: their radius.
  EXPECT_NEAR(min_radius(mo, ME(0)).radius, 1.0, kEps);
  EXPECT_NEAR(max_radius(mo, ME(0)).radius, 1.0, kEps);
  EXPECT_DOUBLE_EQ(min_radius(mo, MV(1)).radius, 1.0);
  EXPECT_DOUBLE_EQ(max_radius(mo, MV(4)).radius, 0.0);
  expect_vec(max_radius(mo, MV(4)).point, Vec3(4, 2, 0));
}

TEST(Toolkit, MinRadiusFindsInteriorMinimumExactly) {
  MedialObject mo = notch_medial();
  RadiusExtreme lo = min_radius(mo, ME(0));
  EXPECT_NEAR(lo.radius, 1.0, 1e-14);
  EXPECT_NEAR(lo.s, 1.0, 1e-6);
  expect_vec(lo.point, Vec3(3, 2, 0), 1e-6);
  RadiusExtreme hi = max_radius(mo, ME(0));
  EXPECT_NEAR(hi.radius, kSqrt2, kEps);
  // The parabola grows from 1 at (2,1) to x* at its far end.
  MedialObject p = parabola_medial();
  // (Chord points are off the curve by up to 1e-6; the radius there errs by only O(1e-12).)
  EXPECT_NEAR(min_radius(p, ME(0)).radius, 1.0, 1e-10);
  EXPECT_NEAR(min_radius(p, ME(0)).s, 0.0, 1e-4);
  EXPECT_NEAR(max_radius(p, ME(0)).radius, kXStar, 1e-12);
  EXPECT_NEAR(max_radius(p, ME(0)).s, edge_length(p, 0), 1e-9);
}

TEST(Toolkit, Constrictions) {
  MedialObject mo = notch_medial();
  auto c = constrictions(mo, 0);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].radius, 1.0, 1e-14);
  EXPECT_NEAR(c[0].s, 1.0, 1e-6);
  expect_vec(c[0].point, Vec3(3, 2, 0), 1e-6);
  // Constant, monotone and linear radii have none.
  MedialObject r = rectangle_medial();
  for (int e = 0; e < 5; ++e) EXPECT_TRUE(constrictions(r, e).empty()) << e;
  EXPECT_TRUE(constrictions(parabola_medial(), 0).empty());
  // Without the face the interpolated radius is constant: no constriction is visible.
  EXPECT_TRUE(constrictions(notch_medial(false), 0).empty());
}

// ------------------------------------------------------------------ intermediate: aspect ratio, taper

TEST(Toolkit, AspectRatio) {
  MedialObject mo = rectangle_medial();
  EXPECT_NEAR(aspect_ratio(mo, 0), 0.5, kEps);
  EXPECT_NEAR(aspect_ratio(mo, 0, AspectVariant::Maximum), 0.5, kEps);
  EXPECT_NEAR(aspect_ratio(mo, 0, AspectVariant::Minimum), 0.5, kEps);
  // Flap: r = s / sqrt 2 over length sqrt 2, mean radius 1/2.
  EXPECT_NEAR(aspect_ratio(mo, 1, AspectVariant::Average), 0.5 / kSqrt2, 1e-12);
  EXPECT_NEAR(aspect_ratio(mo, 1, AspectVariant::Maximum), 1 / kSqrt2, 1e-12);
  EXPECT_NEAR(aspect_ratio(mo, 1, AspectVariant::Minimum), 0.0, 1e-12);
  // Notch: mean of sqrt(1 + x^2) over [-1, 1] is (sqrt 2 + asinh 1) / 2, length 2.
  MedialObject n = notch_medial();
  EXPECT_NEAR(aspect_ratio(n, 0), (kSqrt2 + std::asinh(1.0)) / 4, 1e-9);
  EXPECT_NEAR(aspect_ratio(n, 0, AspectVariant::Minimum), 0.5, 1e-12);
  EXPECT_NEAR(aspect_ratio(n, 0, AspectVariant::Maximum), kSqrt2 / 2, 1e-12);
  // A zero-length edge.
  MedialObject z;
  z.dimension = 2;
  add_vertex(z, {1, 1}, 1, {});
  add_edge(z, 0, 0, {});
  EXPECT_EQ(aspect_ratio(z, 0), std::numeric_limits<double>::infinity());
  EXPECT_THROW(aspect_ratio(mo, 5), InvalidArgument);
}

TEST(Toolkit, ObjectEdgeAspectRatio) {
  MedialObject mo = rectangle_medial();
  // Bottom edge (length 4): primary edge (length 2, radius 1) and two flaps (length sqrt 2, mean 1/2).
  double mean = (2 * 1.0 + 2 * kSqrt2 * 0.5) / (2 + 2 * kSqrt2);
  EXPECT_NEAR(object_edge_aspect_ratio(mo, 0), mean / 4, 1e-12);
  EXPECT_NEAR(object_edge_aspect_ratio(mo, 0, AspectVariant::Maximum), 0.25, 1e-12);
  EXPECT_NEAR(object_edge_aspect_ratio(mo, 0, AspectVariant::Minimum), 0.0, 1e-12);
  // Right edge (length 2): two flaps only.
  EXPECT_NEAR(object_edge_aspect_ratio(mo, 1), 0.25, 1e-12);
  EXPECT_NEAR(object_edge_aspect_ratio(mo, 1, AspectVariant::Maximum), 0.5, 1e-12);
  // An object edge defining no medial edge.
  MedialObject n = notch_medial();
  EXPECT_EQ(object_edge_aspect_ratio(n, 0), 0.0);
  EXPECT_THROW(object_edge_aspect_ratio(mo, 4), InvalidArgument);
  EXPECT_THROW(object_edge_aspect_ratio(notch_medial(false), 0), InvalidArgument);
}

TEST(Toolkit, Taper) {
  MedialObject mo = rectangle_medial();
  Taper t = taper(mo, 0);
  EXPECT_DOUBLE_EQ(t.end_ratio, 1.0);
  EXPECT_NEAR(t.max_rate, 0.0, 1e-12);
  // Flap: r = s / sqrt 2 from the corner, so dr/ds = 1 / sqrt 2 everywhere.
  for (int e = 1; e <= 4; ++e) {
    t = taper(mo, e);
    EXPECT_EQ(t.end_ratio, 0.0) << e;
    EXPECT_NEAR(t.max_rate, 1 / kSqrt2, 1e-9) << e;
  }
  t = taper(mo, 1);
  EXPECT_NEAR(t.max_rate_at.x, t.max_rate_at.y, 1e-12);  // on the flap y = x
  EXPECT_GE(t.max_rate_at.x, 0.0);
  EXPECT_LE(t.max_rate_at.x, 1.0);
  // Notch: equal ends, steepest (|x-3| / sqrt(1 + (x-3)^2) -> 1/sqrt 2) next to the ends.
  t = taper(notch_medial(), 0);
  EXPECT_NEAR(t.end_ratio, 1.0, kEps);
  EXPECT_NEAR(t.max_rate, 1 / kSqrt2, 1e-2);
  EXPECT_LT(t.max_rate, 1 / kSqrt2);
  EXPECT_GT(std::fabs(t.max_rate_at.x - 3), 0.95);
  // Both ends radius 0: no taper.
  MedialObject z;
  z.dimension = 2;
  add_vertex(z, {0, 0}, 0, {});
  add_vertex(z, {1, 0}, 0, {});
  add_edge(z, 0, 1, {});
  EXPECT_EQ(taper(z, 0).end_ratio, 1.0);
  EXPECT_THROW(taper(mo, -1), InvalidArgument);
}

// ------------------------------------------------------------------ traversal

TEST(Toolkit, EdgesAtVertexAndOtherEnd) {
  MedialObject mo = rectangle_medial();
  EXPECT_EQ(edges_at_vertex(mo, 0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(edges_at_vertex(mo, 3), (std::vector<int>{3}));
  EXPECT_EQ(other_end(mo, 0, 0), 1);
  EXPECT_EQ(other_end(mo, 0, 1), 0);
  EXPECT_EQ(other_end(mo, 1, 0), 2);
  EXPECT_THROW(other_end(mo, 0, 2), InvalidArgument);
  EXPECT_THROW(other_end(mo, 7, 0), InvalidArgument);
  EXPECT_THROW(edges_at_vertex(mo, 6), InvalidArgument);
  // A loop edge: the other end is the same vertex.
  MedialObject l;
  l.dimension = 2;
  add_vertex(l, {0, 0}, 1, {});
  add_edge(l, 0, 0, {}, true, BisectorKind::Sampled, {{Vec3(1, 0, 0), 1}, {Vec3(1, 1, 0), 1}});
  EXPECT_NO_THROW(l.validate());
  EXPECT_EQ(other_end(l, 0, 0), 0);
  EXPECT_EQ(edges_at_vertex(l, 0), (std::vector<int>{0, 0}));
}

TEST(Toolkit, PointAtLengthAndTangents) {
  MedialObject mo = rectangle_medial();
  MedialSample m = point_at_length(mo, 0, 0.5);
  expect_vec(m.p, Vec3(1.5, 1, 0));
  EXPECT_NEAR(m.r, 1.0, kEps);
  expect_vec(point_at_length(mo, 0, -1).p, Vec3(1, 1, 0));  // clamped
  expect_vec(point_at_length(mo, 0, 9).p, Vec3(3, 1, 0));
  m = point_at_length(mo, 1, kSqrt2 / 2);
  expect_vec(m.p, Vec3(0.5, 0.5, 0));
  EXPECT_NEAR(m.r, 0.5, kEps);
  // The notch edge: exact radius at the middle.
  EXPECT_NEAR(point_at_length(notch_medial(), 0, 1).r, 1.0, kEps);

  expect_vec(tangent(mo, 0, 1.0), Vec3(1, 0, 0));
  expect_vec(tangent(mo, 1, 0.3), Vec3(1 / kSqrt2, 1 / kSqrt2, 0));
  expect_vec(tangent_at_vertex(mo, 0, 0), Vec3(1, 0, 0));
  expect_vec(tangent_at_vertex(mo, 0, 1), Vec3(-1, 0, 0));
  // Flap 1 ends at vertex 0: leaving vertex 0 it points to the corner (0,0).
  expect_vec(tangent_at_vertex(mo, 1, 0), Vec3(-1 / kSqrt2, -1 / kSqrt2, 0));
  expect_vec(tangent_at_vertex(mo, 1, 2), Vec3(1 / kSqrt2, 1 / kSqrt2, 0));
  EXPECT_THROW(tangent_at_vertex(mo, 1, 1), InvalidArgument);
  EXPECT_THROW(tangent(mo, 5, 0), InvalidArgument);

  // On the sampled parabola the tangent is that of the chord holding s, and unit.
  MedialObject p = parabola_medial();
  const auto& g = p.edges[0].geometry;
  double s = dist(g[0].p, g[1].p) + 0.5 * dist(g[1].p, g[2].p);
  Vec3 want = normalized(g[2].p - g[1].p);
  expect_vec(tangent(p, 0, s), want);
  EXPECT_NEAR(norm(tangent(p, 0, s)), 1.0, kEps);
  expect_vec(point_at_length(p, 0, s).p, (g[1].p + g[2].p) * 0.5, 1e-12);
  // Leaving (2,1) the parabola heads in -x (its vertex), arriving at x* it heads along (-1, -(x*-2)/2).
  expect_vec(tangent_at_vertex(p, 0, 0), Vec3(-1, 0, 0), 1e-2);
  EXPECT_LT(tangent_at_vertex(p, 0, 0).x, 0);
}

TEST(Toolkit, Resample) {
  MedialObject mo = rectangle_medial();
  auto r = resample(mo, 0, 0.3);
  ASSERT_EQ(r.size(), 8u);  // ceil(2 / 0.3) = 7 intervals
  expect_vec(r.front().p, Vec3(1, 1, 0));
  expect_vec(r.back().p, Vec3(3, 1, 0));
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r[i].r, 1.0, kEps);
    if (i > 0) {
      EXPECT_LE(dist(r[i - 1].p, r[i].p), 0.3 + kEps);
    }
  }
  // The notch edge: exact radius sqrt(1 + (x-3)^2) at the samples.
  r = resample(notch_medial(), 0, 0.5);
  ASSERT_EQ(r.size(), 5u);
  for (const auto& m : r) EXPECT_NEAR(m.r, std::sqrt(1 + (m.p.x - 3) * (m.p.x - 3)), kEps);
  EXPECT_NEAR(r[2].r, 1.0, kEps);
  // The parabola: samples on the geometry polyline, spacing bounded, radius ~ y.
  MedialObject p = parabola_medial();
  r = resample(p, 0, 0.05);
  EXPECT_GE(r.size(), std::size_t(edge_length(p, 0) / 0.05) + 1);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r[i].p.y, parabola_y(r[i].p.x), 1e-5);
    EXPECT_NEAR(r[i].r, r[i].p.y, 1e-5);
    if (i > 0) {
      EXPECT_LE(dist(r[i - 1].p, r[i].p), 0.05 + kEps);
    }
  }
  // A step longer than the edge still gives both ends.
  EXPECT_EQ(resample(mo, 0, 10).size(), 2u);
  EXPECT_THROW(resample(mo, 0, 0), InvalidArgument);
  EXPECT_THROW(resample(mo, 0, -1), InvalidArgument);
  EXPECT_THROW(resample(mo, 0, std::nan("")), InvalidArgument);
}

// ------------------------------------------------------------------ points on the exact curve

/// The L-shape of parabola_medial as a face (reflex corner (2,2) = object vertex 3).
FacePtr l_shape() {
  return std::make_shared<const Face>(
      build_face({LoopInput{{{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}, {}}}, "L"));
}

/// Largest |d(q, A) - d(q, B)| over the stored chord midpoints of edge e: how far off the exact
/// bisector plain interpolation of the polyline would be.
double worst_chord_midpoint(const MedialObject& mo, const MedialEdge& e) {
  double worst = 0;
  for (std::size_t i = 1; i < e.geometry.size(); ++i) {
    Vec2 q = ((e.geometry[i - 1].p + e.geometry[i].p) * 0.5).xy();
    worst = std::max(worst, std::fabs(mo.face->closest(e.defining[0], q).distance -
                                      mo.face->closest(e.defining[1], q).distance));
  }
  return worst;
}

/// Every resample(mo, e, step) point of every edge of the given kind is equidistant (to tol) from
/// its two defining entities (for a parabola: the focus and the line), at distance r from both and
/// from the whole boundary; the ends are the vertices. \return the number of edges checked.
int expect_samples_exact(const MedialObject& mo, BisectorKind kind, double step, double tol) {
  int checked = 0;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const MedialEdge& e = mo.edges[i];
    if (e.kind != kind) continue;
    ++checked;
    EXPECT_EQ(e.defining.size(), 2u);
    auto samples = resample(mo, static_cast<int>(i), step);
    EXPECT_GE(samples.size(), 3u) << "edge " << i;
    // The ends are never moved: they are the stored ends, at the vertices.
    EXPECT_EQ(samples.front().p, e.geometry.front().p) << "edge " << i;
    EXPECT_EQ(samples.back().p, e.geometry.back().p) << "edge " << i;
    EXPECT_LE(dist(samples.front().p, mo.vertices[e.v0].point), 1e-12) << "edge " << i;
    EXPECT_LE(dist(samples.back().p, mo.vertices[e.v1].point), 1e-12) << "edge " << i;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const MedialSample& m = samples[k];
      double da = mo.face->closest(e.defining[0], m.p.xy()).distance;
      double db = mo.face->closest(e.defining[1], m.p.xy()).distance;
      double dboundary = mo.face->closest_boundary(m.p.xy()).distance;
      EXPECT_NEAR(da, db, tol) << "edge " << i << " sample " << k;
      EXPECT_NEAR(da, m.r, tol) << "edge " << i << " sample " << k;
      EXPECT_NEAR(db, m.r, tol) << "edge " << i << " sample " << k;
      EXPECT_NEAR(dboundary, m.r, tol) << "edge " << i << " sample " << k;
      if (k > 0) {
        EXPECT_LE(dist(samples[k - 1].p, m.p), step + 1e-9) << "edge " << i << " sample " << k;
      }
    }
  }
  return checked;
}

TEST(Toolkit, ResampledPointsAreOnTheExactParabola) {
  MedialObject mo = compute_medial_axis_2d(l_shape());
  // The reflex corner makes two parabolas: with the bottom and with the left edge.
  EXPECT_EQ(expect_samples_exact(mo, BisectorKind::Parabola, 0.01, 1e-11), 2);
}

TEST(Toolkit, ResampledPointsAreOnTheExactParabolaWithCoarseStorage) {
  MedialAxis2DOptions opt;
  opt.curve_tolerance = 1e-4;
  MedialObject mo = compute_medial_axis_2d(l_shape(), opt);
  // The stored polylines are coarse: interpolating them is far off the curve...
  double worst = 0;
  for (const MedialEdge& e : mo.edges)
    if (e.kind == BisectorKind::Parabola) worst = std::max(worst, worst_chord_midpoint(mo, e));
  EXPECT_GT(worst, 1e-7);
  // ... but the points handed out are on it.
  EXPECT_EQ(expect_samples_exact(mo, BisectorKind::Parabola, 0.01, 1e-11), 2);
}

TEST(Toolkit, ResampledPointsAreOnTheExactConics) {
  // Annulus between circles of radii 1 and 3 (4 arcs each): the medial axis is the circle of
  // radius 2 (arc-arc conics), radius 1. Coarse storage, so interpolation alone is far off.
  MedialAxis2DOptions opt;
  opt.curve_tolerance = 1e-4;
  MedialObject mo = compute_medial_axis_2d(std::make_shared<const Face>(testing::annulus(1, 3, 4)), opt);
  int conics = 0;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    if (mo.edges[i].kind != BisectorKind::Conic) continue;
    ++conics;
    for (const MedialSample& m : resample(mo, static_cast<int>(i), 0.01)) {
      EXPECT_NEAR(norm(m.p), 2.0, 1e-11) << "edge " << i;
      EXPECT_NEAR(m.r, 1.0, 1e-11) << "edge " << i;
    }
  }
  EXPECT_GE(conics, 4);
  EXPECT_GE(expect_samples_exact(mo, BisectorKind::Conic, 0.01, 1e-11), 4);

  // The L-shape with a fillet of radius 1/2 centred (2.5, 2.5) at its reflex corner: conics between
  // the fillet and the bottom and left edges.
  LoopInput l{{{0, 0}, {4, 0}, {4, 2}, {2.5, 2}, {2, 2.5}, {2, 4}, {0, 4}}, {0, 0, 0, -std::tan(std::numbers::pi / 8), 0, 0, 0}};
  for (double tol : {1e-6, 1e-4}) {
    opt.curve_tolerance = tol;
    MedialObject f = compute_medial_axis_2d(std::make_shared<const Face>(build_face({l}, "fillet")), opt);
    EXPECT_GE(expect_samples_exact(f, BisectorKind::Conic, 0.01, 1e-11), 2) << tol;
  }
}

TEST(Toolkit, PointAtLengthIsOnTheExactParabola) {
  // The hand-made parabola: 200 chords, whose midpoints are ~1e-6 off the curve.
  MedialObject p = parabola_medial();
  const auto& g = p.edges[0].geometry;
  ASSERT_GT(worst_chord_midpoint(p, p.edges[0]), 1e-7);
  // With the tolerance unknown (0) the search reaches only round-off: chord points are kept (as
  // PointAtLengthAndTangents checks). With the tolerance declared they go onto the curve.
  p.tolerance = 2e-6;
  double s = 0;
  for (std::size_t i = 1; i < g.size(); ++i) {
    double l = dist(g[i - 1].p, g[i].p);
    for (double f : {0.25, 0.5, 0.75}) {
      MedialSample m = point_at_length(p, 0, s + f * l);
      double to_focus = dist(m.p.xy(), Vec2(2, 2)), to_line = m.p.y;
      EXPECT_NEAR(to_focus, to_line, 1e-11) << i << " " << f;
      EXPECT_NEAR(m.r, to_line, 1e-11) << i << " " << f;
      EXPECT_NEAR(m.p.y, parabola_y(m.p.x), 1e-11) << i << " " << f;
      EXPECT_LT(dist(m.p, lerp_point(g[i - 1].p, g[i].p, f)), 2e-6) << i << " " << f;
    }
    s += l;
  }
  // The ends are the vertices, exactly.
  EXPECT_EQ(point_at_length(p, 0, 0).p, p.vertices[0].point);
  EXPECT_EQ(point_at_length(p, 0, -1).p, p.vertices[0].point);
  EXPECT_EQ(point_at_length(p, 0, edge_length(p, 0)).p, p.vertices[1].point);
  EXPECT_EQ(point_at_length(p, 0, 1e9).p, p.vertices[1].point);
  // Line edges are exact as stored and not moved.
  MedialObject mo = rectangle_medial();
  mo.tolerance = 1e-3;
  expect_vec(point_at_length(mo, 0, 0.5).p, Vec3(1.5, 1, 0), 0.0);
}

// ------------------------------------------------------------------ misuse

TEST(Toolkit, BadIndicesThrowInvalidArgumentNamingTheIndex) {
  MedialObject mo = rectangle_medial();
  auto names = [](auto&& f, const std::string& what) {
    try {
      f();
      ADD_FAILURE() << "no throw for " << what;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  names([&] { radius_at(mo, Vec3(), ME(5)); }, "edge 5");
  names([&] { radius_at(mo, Vec3(), MV(6)); }, "vertex 6");
  names([&] { radius_at(mo, Vec3(), MF(0)); }, "face 0");
  names([&] { edge_length(mo, 5); }, "edge 5");
  names([&] { edge_length(mo, -2); }, "edge -2");
  names([&] { face_area(mo, 3); }, "face 3");
  names([&] { min_radius(mo, ME(12)); }, "edge 12");
  names([&] { max_radius(mo, MV(12)); }, "vertex 12");
  names([&] { constrictions(mo, 8); }, "edge 8");
  names([&] { aspect_ratio(mo, 8, AspectVariant::Maximum); }, "edge 8");
  names([&] { object_edge_aspect_ratio(mo, 9); }, "9");
  names([&] { taper(mo, 8); }, "edge 8");
  names([&] { edges_at_vertex(mo, -1); }, "vertex -1");
  names([&] { other_end(mo, 0, 4); }, "vertex 4");
  names([&] { point_at_length(mo, 8, 0); }, "edge 8");
  names([&] { tangent(mo, 8, 0); }, "edge 8");
  names([&] { tangent_at_vertex(mo, 8, 0); }, "edge 8");
  names([&] { resample(mo, 8, 0.1); }, "edge 8");
  names([&] { touching_points(mo, ME(8), Vec3()); }, "edge 8");
  MedialObject empty;
  EXPECT_THROW(radius_at(empty, Vec3()), InvalidArgument);
}

// A square's medial axis is four flaps meeting at its centre, none primary: its thickness is its
// side (each flap at its thickest), not the flaps' radius 0 at the corners. A rectangle keeps its
// primary edge's radius.
TEST(Toolkit, InspectThicknessWithoutPrimaryEdges) {
  MedialObject sq = compute_medial_axis_2d(
      std::make_shared<const Face>(build_face({LoopInput{{{0, 0}, {3, 0}, {3, 3}, {0, 3}}, {}}}, "square")));
  InspectReport r = inspect(sq);
  EXPECT_EQ(r.primary_edges, 0u);
  EXPECT_NEAR(r.min_thickness, 3, 1e-6);
  EXPECT_NEAR(r.min_thickness_at.x, 1.5, 1e-6);
  EXPECT_NEAR(r.min_thickness_at.y, 1.5, 1e-6);
  r = inspect(rectangle_medial());
  EXPECT_NEAR(r.min_thickness, 2, 1e-9);
}

}  // namespace
}  // namespace medmesh

// The closed-form minimum of point-point and parabola edges agrees with dense sampling of the exact
// radius, on many random polygons.
TEST(Toolkit, ClosedFormMinimumRadiusMatchesDenseSampling) {
  using namespace medmesh;
  int checked = 0;
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    auto face = std::make_shared<const Face>(medmesh::testing::random_face(seed, 2, false));
    MedialObject mo = compute_medial_axis_2d(face);
    for (std::size_t i = 0; i < mo.edges.size(); ++i) {
      const MedialEdge& e = mo.edges[i];
      bool point_point = e.kind == BisectorKind::Line && e.defining[0].kind == EntityKind::Vertex &&
                         e.defining[1].kind == EntityKind::Vertex;
      if (!point_point && e.kind != BisectorKind::Parabola) continue;
      double len = toolkit::edge_length(mo, static_cast<int>(i));
      if (len <= 0) continue;
      double dense = INFINITY;
      for (const MedialSample& s : toolkit::resample(mo, static_cast<int>(i), len / 2000)) dense = std::min(dense, s.r);
      toolkit::RadiusExtreme m = toolkit::min_radius(mo, {EntityKind::Edge, static_cast<int>(i)});
      EXPECT_LE(m.radius, dense + 1e-12) << "seed " << seed << " edge " << i;
      EXPECT_GE(m.radius, dense - 1e-6 * len) << "seed " << seed << " edge " << i;  // sampling resolution
      EXPECT_NEAR(face->closest(e.defining[0], m.point.xy()).distance, m.radius, 1e-12) << "seed " << seed;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}
