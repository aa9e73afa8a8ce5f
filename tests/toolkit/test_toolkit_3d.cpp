// The toolkit in 3D (issue 4, item 5) on the exact medial surface of a box built by hand
// (tests/support/box_medial.hpp) over the exact box solid: every figure is known in closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "support/box_medial.hpp"
#include "toolkit/inspect.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

using namespace medmesh::toolkit;
constexpr double kEps = 1e-12;
const double kSqrt2 = std::sqrt(2.0), kSqrt3 = std::sqrt(3.0);

MedialRef MF(int i) { return {EntityKind::Face, i}; }
MedialRef ME(int i) { return {EntityKind::Edge, i}; }
MedialRef MV(int i) { return {EntityKind::Vertex, i}; }
ObjectRef OF(int id) { return {EntityKind::Face, id}; }

// L x W x H = 4 x 3 x 1.
test::BoxMedial box() { return test::make_box_medial(4, 3, 1); }

TEST(Toolkit3D, HandBuiltBoxIsAConsistentMedialObject) {
  auto b = box();
  EXPECT_NO_THROW(b.mo.validate());
  EXPECT_EQ(b.mo.vertices.size(), 12u);
  EXPECT_EQ(b.mo.edges.size(), 12u);
  EXPECT_EQ(b.mo.faces.size(), 13u);
  // Every node of every sheet is at its radius from each defining face (the fixture is exact).
  for (const MedialFace& f : b.mo.faces)
    for (const MedialSample& s : f.points)
      for (const ObjectRef& d : f.defining)
        EXPECT_NEAR(b.mo.solid->geometry->closest_point(d.id, s.p).distance, s.r, kEps);
}

TEST(Toolkit3D, FaceAreasAreExact) {
  auto b = box();
  const double L = 4, W = 3, H = 1;
  EXPECT_NEAR(face_area(b.mo, b.primary_face), (L - H) * (W - H), kEps);
  EXPECT_NEAR(face_area(b.mo, b.y_edge_flap), kSqrt2 * (W * H / 2 - H * H / 4), kEps);
  EXPECT_NEAR(face_area(b.mo, b.x_edge_flap), kSqrt2 * (L * H / 2 - H * H / 4), kEps);
  EXPECT_NEAR(face_area(b.mo, b.z_edge_flap), kSqrt2 * H * H / 4, kEps);
  double total = 0;
  for (std::size_t f = 0; f < b.mo.faces.size(); ++f) total += face_area(b.mo, static_cast<int>(f));
  const double expected = (L - H) * (W - H) + 4 * kSqrt2 * (W * H / 2 - H * H / 4) +
                          4 * kSqrt2 * (L * H / 2 - H * H / 4) + 4 * kSqrt2 * H * H / 4;
  EXPECT_NEAR(total, expected, 1e-11);
}

TEST(Toolkit3D, EdgeLengthsAreExact) {
  auto b = box();
  EXPECT_NEAR(edge_length(b.mo, b.side_edge_y), 3 - 1, kEps);
  EXPECT_NEAR(edge_length(b.mo, b.side_edge_x), 4 - 1, kEps);
  EXPECT_NEAR(edge_length(b.mo, b.corner_edge), kSqrt3 / 2, kEps);
}

TEST(Toolkit3D, RadiusAtPointsOfSheetsAndEdges) {
  auto b = box();
  double off = -1;
  EXPECT_NEAR(radius_at(b.mo, {2.1, 1.3, 0.5}, MF(b.primary_face), &off), 0.5, kEps);
  EXPECT_NEAR(off, 0, kEps);
  // Off the sheet: projected first, the distance reported.
  EXPECT_NEAR(radius_at(b.mo, {2.1, 1.3, 0.6}, MF(b.primary_face), &off), 0.5, kEps);
  EXPECT_NEAR(off, 0.1, kEps);
  // On the flap to the edge x = 0, z = 0 (plane x = z): radius = z.
  EXPECT_NEAR(radius_at(b.mo, {0.3, 1.2, 0.3}, MF(b.y_edge_flap), &off), 0.3, kEps);
  EXPECT_NEAR(off, 0, kEps);
  // The nearest medial entity when none is named.
  EXPECT_NEAR(radius_at(b.mo, {0.3, 1.2, 0.3}, {}, &off), 0.3, kEps);
  EXPECT_NEAR(off, 0, kEps);
  EXPECT_NEAR(radius_at(b.mo, {0.2, 0.2, 0.2}, ME(b.corner_edge), &off), 0.2, kEps);
  EXPECT_NEAR(off, 0, kEps);
  EXPECT_NEAR(radius_at(b.mo, {0.5, 2.0, 0.5}, ME(b.side_edge_y)), 0.5, kEps);
  EXPECT_NEAR(radius_at(b.mo, {9, 9, 9}, MV(b.inner_vertex), &off), 0.5, kEps);
}

TEST(Toolkit3D, RadiusIsEvaluatedOnTheSolidNotInterpolated) {
  // Corrupt every stored radius of the primary sheet and of a side edge: off the nodes the radius
  // still comes from the box faces (0.5), at a node the stored value is kept (the contract).
  auto b = box();
  for (MedialSample& s : b.mo.faces[b.primary_face].points) s.r = 7;
  for (MedialSample& s : b.mo.edges[b.side_edge_y].geometry) s.r = 7;
  EXPECT_NEAR(radius_at(b.mo, {2.1, 1.3, 0.5}, MF(b.primary_face)), 0.5, kEps);
  EXPECT_NEAR(radius_at(b.mo, {0.5, 0.6, 0.5}, ME(b.side_edge_y)), 0.5, kEps);
  EXPECT_EQ(radius_at(b.mo, b.mo.faces[b.primary_face].points[0].p, MF(b.primary_face)), 7);
  // Without the solid, the nodes are interpolated.
  b.mo.solid = nullptr;
  EXPECT_NEAR(radius_at(b.mo, {2.1, 1.3, 0.5}, MF(b.primary_face)), 7, kEps);
}

TEST(Toolkit3D, DefiningEntitiesBothWays) {
  auto b = box();
  EXPECT_EQ(defining_entities(b.mo, MF(b.primary_face)), (std::vector<ObjectRef>{OF(5), OF(6)}));
  EXPECT_EQ(defining_entities(b.mo, ME(b.corner_edge)), (std::vector<ObjectRef>{OF(1), OF(3), OF(5)}));
  EXPECT_EQ(defining_entities(b.mo, MV(b.inner_vertex)).size(), 4u);
  // Face 5 (z-) defines the primary sheet, the 4 flaps to its edges, the 4 sides, the 4 corner
  // edges at z = 0 and the 4 inner vertices.
  auto refs = medial_entities(b.mo, OF(5));
  auto count = [&](EntityKind k) { return std::count_if(refs.begin(), refs.end(), [k](auto r) { return r.kind == k; }); };
  EXPECT_EQ(count(EntityKind::Face), 5);
  EXPECT_EQ(count(EntityKind::Edge), 8);
  EXPECT_EQ(count(EntityKind::Vertex), 4);
  EXPECT_NE(std::find(refs.begin(), refs.end(), MF(b.primary_face)), refs.end());
  EXPECT_TRUE(std::is_sorted(refs.begin(), refs.end()));
  // Face 1 (x-): flaps to its 4 edges, 1 side, 4 corner edges, 2 inner vertices.
  refs = medial_entities(b.mo, OF(1));
  EXPECT_EQ(count(EntityKind::Face), 4);
  EXPECT_EQ(count(EntityKind::Edge), 5);
  EXPECT_EQ(count(EntityKind::Vertex), 2);
  // Every medial entity listed is defined by the face (the index is the inverse relation).
  for (MedialRef m : refs) {
    auto d = defining_entities(b.mo, m);
    EXPECT_NE(std::find(d.begin(), d.end(), OF(1)), d.end());
  }
  // The corner vertex 1 of the solid defines the medial vertex at (0, 0, 0).
  refs = medial_entities(b.mo, {EntityKind::Vertex, 1});
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(b.mo.vertices[refs[0].id].point, Vec3(0, 0, 0));
  EXPECT_THROW(medial_entities(b.mo, OF(99)), InvalidArgument);
  EXPECT_TRUE(medial_entities(b.mo, {EntityKind::Edge, 1}).empty());  // box edges define nothing here
}

TEST(Toolkit3D, TouchingPointsWithUV) {
  auto b = box();
  auto t = touching_points(b.mo, MF(b.primary_face), {2.1, 1.3, 0.55});  // projected onto z = 0.5
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].entity, OF(5));
  EXPECT_NEAR(dist(t[0].point, {2.1, 1.3, 0}), 0, kEps);
  EXPECT_NEAR(dist(t[1].point, {2.1, 1.3, 1}), 0, kEps);
  // (u, v) on a z face are (x, y) in the box geometry.
  EXPECT_NEAR(t[0].parameter, 2.1, kEps);
  EXPECT_NEAR(t[0].parameter_v, 1.3, kEps);
  // Three touching points on a corner edge, each at the radius.
  const Vec3 p{0.25, 0.25, 0.25};
  t = touching_points(b.mo, ME(b.corner_edge), p);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(dist(t[0].point, {0, 0.25, 0.25}), 0, kEps);  // face 1, x = 0: (u, v) = (y, z)
  EXPECT_NEAR(t[0].parameter, 0.25, kEps);
  EXPECT_NEAR(dist(t[1].point, {0.25, 0, 0.25}), 0, kEps);  // face 3
  EXPECT_NEAR(dist(t[2].point, {0.25, 0.25, 0}), 0, kEps);  // face 5
  for (const auto& tp : t) EXPECT_NEAR(dist(tp.point, p), radius_at(b.mo, p, ME(b.corner_edge)), kEps);
  // A flap point: the touching points on faces 1 and 5 are mirror images across x = z.
  t = touching_points(b.mo, MF(b.y_edge_flap), {0.4, 2, 0.4});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(dist(t[0].point, {0, 2, 0.4}), 0, kEps);
  EXPECT_NEAR(dist(t[1].point, {0.4, 2, 0}), 0, kEps);
  // A vertex: its stored touching points; computed from the solid when none are stored.
  t = touching_points(b.mo, MV(b.inner_vertex), {});
  EXPECT_EQ(t.size(), 4u);
  b.mo.vertices[b.inner_vertex].touching.clear();
  auto computed = touching_points(b.mo, MV(b.inner_vertex), {});
  ASSERT_EQ(computed.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(dist(computed[i].point, t[i].point), 0, kEps);
  // No solid: an InvalidArgument naming the entity.
  b.mo.solid = nullptr;
  EXPECT_THROW(touching_points(b.mo, MF(b.primary_face), {2, 1.5, 0.5}), InvalidArgument);
}

TEST(Toolkit3D, MinMaxRadius) {
  auto b = box();
  EXPECT_NEAR(min_radius(b.mo, MF(b.primary_face)).radius, 0.5, kEps);
  EXPECT_NEAR(max_radius(b.mo, MF(b.primary_face)).radius, 0.5, kEps);
  RadiusExtreme lo = min_radius(b.mo, MF(b.y_edge_flap));
  EXPECT_NEAR(lo.radius, 0, kEps);
  EXPECT_NEAR(lo.point.x, 0, kEps);  // on the box edge x = z = 0
  EXPECT_NEAR(lo.point.z, 0, kEps);
  EXPECT_NEAR(max_radius(b.mo, MF(b.y_edge_flap)).radius, 0.5, kEps);
  lo = min_radius(b.mo, ME(b.corner_edge));
  EXPECT_NEAR(lo.radius, 0, kEps);
  EXPECT_NEAR(norm(lo.point), 0, 1e-9);
  RadiusExtreme hi = max_radius(b.mo, ME(b.corner_edge));
  EXPECT_NEAR(hi.radius, 0.5, kEps);
  EXPECT_NEAR(hi.s, kSqrt3 / 2, 1e-9);
  EXPECT_NEAR(min_radius(b.mo, ME(b.side_edge_x)).radius, 0.5, kEps);
  EXPECT_TRUE(constrictions(b.mo, b.side_edge_x).empty());  // constant radius: no constriction
}

TEST(Toolkit3D, AspectRatiosOfEdgesMedialFacesAndObjectFaces) {
  auto b = box();
  const double L = 4, W = 3, H = 1;
  EXPECT_NEAR(aspect_ratio(b.mo, b.side_edge_y), 0.5 / (W - H), 1e-12);
  EXPECT_NEAR(aspect_ratio(b.mo, b.corner_edge, AspectVariant::Average), 0.25 / (kSqrt3 / 2), 1e-12);
  EXPECT_NEAR(aspect_ratio(b.mo, b.corner_edge, AspectVariant::Maximum), 0.5 / (kSqrt3 / 2), 1e-12);
  EXPECT_NEAR(aspect_ratio(b.mo, b.corner_edge, AspectVariant::Minimum), 0, 1e-12);

  // Primary sheet: radius 0.5 over sqrt(6), or over its diagonal sqrt(13).
  EXPECT_NEAR(face_aspect_ratio(b.mo, b.primary_face), 0.5 / std::sqrt(6.0), kEps);
  EXPECT_NEAR(face_aspect_ratio(b.mo, b.primary_face, FaceSize::LongestExtent), 0.5 / std::sqrt(13.0), kEps);
  EXPECT_NEAR(face_extent(b.mo, b.primary_face), std::sqrt(13.0), kEps);
  // Flap to the edge x = z = 0: radius z on the trapezoid z in [0, H/2], y in [z, W - z]; mean
  // radius = int z (W - 2z) dz / int (W - 2z) dz; longest extent = the box edge, W.
  const double mean_flap = (W * H * H / 8 - H * H * H / 12) / (W * H / 2 - H * H / 4);
  EXPECT_NEAR(mean_radius(b.mo, b.y_edge_flap), mean_flap, kEps);
  EXPECT_NEAR(face_extent(b.mo, b.y_edge_flap), W, kEps);
  EXPECT_NEAR(face_aspect_ratio(b.mo, b.y_edge_flap, FaceSize::LongestExtent), mean_flap / W, kEps);
  EXPECT_NEAR(face_aspect_ratio(b.mo, b.y_edge_flap, FaceSize::SqrtArea, AspectVariant::Maximum),
              0.5 / std::sqrt(face_area(b.mo, b.y_edge_flap)), kEps);

  // Object face 5 (z-, 4 x 3) defines the primary sheet and the flaps to its four edges.
  const double a_primary = (L - H) * (W - H);
  const double a_y = kSqrt2 * (W * H / 2 - H * H / 4), a_x = kSqrt2 * (L * H / 2 - H * H / 4);
  const double i_y = kSqrt2 * (W * H * H / 8 - H * H * H / 12), i_x = kSqrt2 * (L * H * H / 8 - H * H * H / 12);
  const double mean5 = (0.5 * a_primary + 2 * i_y + 2 * i_x) / (a_primary + 2 * a_y + 2 * a_x);
  EXPECT_NEAR(object_face_aspect_ratio(b.mo, 5), mean5 / std::sqrt(L * W), 1e-12);
  EXPECT_NEAR(object_face_aspect_ratio(b.mo, 5, FaceSize::LongestExtent), mean5 / 5.0, 1e-12);
  EXPECT_NEAR(object_face_aspect_ratio(b.mo, 5, FaceSize::SqrtArea, AspectVariant::Maximum), 0.5 / std::sqrt(12.0),
              kEps);
  EXPECT_NEAR(object_face_aspect_ratio(b.mo, 5, FaceSize::SqrtArea, AspectVariant::Minimum), 0, kEps);
  EXPECT_THROW(object_face_aspect_ratio(b.mo, 42), InvalidArgument);
  // Object edges of the box define no medial edge: ratio 0; unknown ids throw.
  EXPECT_EQ(object_edge_aspect_ratio(b.mo, 1), 0);
  EXPECT_THROW(object_edge_aspect_ratio(b.mo, 99), InvalidArgument);
}

TEST(Toolkit3D, TaperAlongEdgesAndAcrossFaces) {
  auto b = box();
  Taper t = taper(b.mo, b.corner_edge);  // r from 0 to 1/2 over sqrt(3)/2
  EXPECT_NEAR(t.end_ratio, 0, kEps);
  EXPECT_NEAR(t.max_rate, 1 / kSqrt3, 1e-12);
  t = taper(b.mo, b.side_edge_x);
  EXPECT_NEAR(t.end_ratio, 1, kEps);
  EXPECT_NEAR(t.max_rate, 0, 1e-12);

  FaceTaper ft = face_taper(b.mo, b.primary_face);
  EXPECT_NEAR(ft.ratio, 1, kEps);
  EXPECT_NEAR(ft.max_gradient, 0, 1e-12);
  // On a 45-degree flap the radius grows by sin 45 per unit length up the sheet.
  ft = face_taper(b.mo, b.y_edge_flap);
  EXPECT_NEAR(ft.ratio, 0, kEps);
  EXPECT_NEAR(ft.max_gradient, 1 / kSqrt2, 1e-12);
  ASSERT_GE(ft.max_gradient_triangle, 0);
  ft = face_taper(b.mo, b.z_edge_flap);
  EXPECT_NEAR(ft.max_gradient, 1 / kSqrt2, 1e-12);
}

TEST(Toolkit3D, LargeFaceExtentIsWithinHalfAPercent) {
  // Above 4096 nodes the extent is the largest width over 400 directions.
  auto b = test::make_box_medial(4, 3, 1, 80, 4);  // 81^2 = 6561 nodes per quad sheet
  ASSERT_GT(b.mo.faces[b.primary_face].points.size(), 4096u);
  double e = face_extent(b.mo, b.primary_face);
  EXPECT_LE(e, std::sqrt(13.0) + 1e-12);
  EXPECT_GE(e, 0.995 * std::sqrt(13.0));
  EXPECT_NEAR(face_area(b.mo, b.primary_face), 6, 1e-10);
}

TEST(Toolkit3D, BadIdsAndMisuseThrowInvalidArgument) {
  auto b = box();
  EXPECT_THROW(face_area(b.mo, 13), InvalidArgument);
  EXPECT_THROW(face_aspect_ratio(b.mo, -1), InvalidArgument);
  EXPECT_THROW(face_taper(b.mo, 99), InvalidArgument);
  EXPECT_THROW(mean_radius(b.mo, 13), InvalidArgument);
  EXPECT_THROW(radius_at(b.mo, {}, MF(13)), InvalidArgument);
  EXPECT_THROW(touching_points(b.mo, ME(12), {}), InvalidArgument);
  MedialObject flat;  // a 2D medial object has no faces
  EXPECT_THROW(face_taper(flat, 0), InvalidArgument);
  EXPECT_THROW(object_face_aspect_ratio(flat, 1), InvalidArgument);
}

TEST(Toolkit3D, InspectSolidReportsWallThicknessAndThinRegionsOfTheBox) {
  auto b = box();
  SolidInspectReport r = inspect_solid(b.mo);
  EXPECT_EQ(r.solid_id, 1);
  EXPECT_EQ(r.object_faces, 6u);
  EXPECT_EQ(r.medial_faces, 13u);
  EXPECT_EQ(r.primary_faces, 1u);
  EXPECT_EQ(r.flaps, 12u);
  EXPECT_NEAR(r.min_wall_thickness, 1.0, kEps);  // the box is 1 thick
  EXPECT_EQ(r.min_wall_on, MF(b.primary_face));
  EXPECT_EQ(r.min_wall_between, (std::vector<ObjectRef>{OF(5), OF(6)}));
  EXPECT_NEAR(r.min_wall_at.z, 0.5, kEps);
  EXPECT_NEAR(r.max_thickness, 1.0, kEps);
  EXPECT_NEAR(r.medial_area, 6 + 4 * kSqrt2 * (1.25 + 1.75 + 0.25), 1e-11);
  EXPECT_EQ(r.constriction_count, 0u);
  // Max radius / extent: primary 0.5 / sqrt(13) = 0.139, flaps to the edges along y 0.5 / 3,
  // along x 0.5 / 4 = 0.125, along z 0.5 / 1.
  EXPECT_EQ(r.thin_count, 0u);
  SolidInspectOptions o;
  o.thin_ratio = 0.13;
  r = inspect_solid(b.mo, o);
  EXPECT_EQ(r.thin_count, 4u);
  ASSERT_FALSE(r.thin.empty());
  EXPECT_NEAR(r.thin[0].ratio, 0.125, kEps);
  o.thin_ratio = 0.2;
  o.top = 3;
  r = inspect_solid(b.mo, o);
  EXPECT_EQ(r.thin_count, 9u);
  EXPECT_EQ(r.thin.size(), 3u);
  const std::string text = format_solid_inspect_report(r);
  EXPECT_NE(text.find("minimum wall thickness: 1 "), std::string::npos) << text;
  EXPECT_NE(text.find("between face 5 and face 6"), std::string::npos) << text;
  EXPECT_NE(text.find("thin regions"), std::string::npos) << text;
  MedialObject flat;
  EXPECT_THROW(inspect_solid(flat), InvalidArgument);
}

TEST(Toolkit3D, InspectSolidFindsNecksOnSheetsAndEdges) {
  // A primary sheet over [-1, 1]^2 (z = 0) with radius 0.5 + 0.25 (x^2 + y^2) on a 5 x 5 grid: its
  // centre is a neck below every boundary node; and a primary edge with radius 1, 0.4, 1.
  MedialObject mo;
  mo.dimension = 3;
  MedialFace f;
  f.defining = {OF(1), OF(2)};
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= 4; ++i) {
      double x = -1 + 0.5 * i, y = -1 + 0.5 * j;
      f.points.push_back({{x, y, 0}, 0.5 + 0.25 * (x * x + y * y)});
    }
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      int a = j * 5 + i;
      f.triangles.push_back({a, a + 1, a + 6});
      f.triangles.push_back({a, a + 6, a + 5});
    }
  mo.faces.push_back(f);
  for (Vec3 p : {Vec3(3, 0, 0), Vec3(5, 0, 0)}) {
    MedialVertex v;
    v.point = p;
    v.radius = 1;
    mo.vertices.push_back(v);
  }
  MedialEdge e;
  e.v0 = 0;
  e.v1 = 1;
  e.kind = BisectorKind::Sampled;
  e.defining = {OF(1), OF(2), OF(3)};
  e.geometry = {{{3, 0, 0}, 1}, {{4, 0, 0}, 0.4}, {{5, 0, 0}, 1}};
  mo.edges.push_back(e);
  mo.vertices[0].edges = {0};
  mo.vertices[1].edges = {0};
  mo.build_index();
  mo.validate();
  SolidInspectReport r = inspect_solid(mo);
  ASSERT_EQ(r.constriction_count, 2u);
  EXPECT_EQ(r.constrictions[0].on, ME(0));
  EXPECT_NEAR(r.constrictions[0].radius, 0.4, 1e-9);
  EXPECT_NEAR(r.constrictions[0].point.x, 4, 1e-6);
  EXPECT_EQ(r.constrictions[1].on, MF(0));
  EXPECT_NEAR(r.constrictions[1].radius, 0.5, kEps);
  EXPECT_NEAR(norm(r.constrictions[1].point), 0, kEps);
  // Over the primary sheet: the edge, of three faces, is no axis (its neck is a constriction).
  EXPECT_NEAR(r.min_wall_thickness, 1.0, kEps);
}

}  // namespace
}  // namespace medmesh
