// The medial surface of solids (issue 4, items 7 and 8): exact cases on analytic solids (box,
// cylinder, sphere, torus) and the invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "medial/medial3d_checks.hpp"
#include "medial/medial_surface_3d.hpp"
#include "support/analytic_solids.hpp"

using namespace medmesh;

namespace {

constexpr double kPi = 3.14159265358979323846;

double face_area(const MedialFace& f) {
  double a = 0;
  for (const auto& t : f.triangles)
    a += 0.5 * norm(cross(f.points[t[1]].p - f.points[t[0]].p, f.points[t[2]].p - f.points[t[0]].p));
  return a;
}

double edge_length(const MedialEdge& e) {
  double l = 0;
  for (std::size_t i = 1; i < e.geometry.size(); ++i) l += dist(e.geometry[i - 1].p, e.geometry[i].p);
  return l;
}

const MedialFace* sheet_between(const MedialObject& mo, int a, int b, int* count = nullptr) {
  const MedialFace* found = nullptr;
  int n = 0;
  for (const auto& f : mo.faces) {
    int x = f.defining[0].id, y = f.defining[1].id;
    if ((x == a && y == b) || (x == b && y == a)) {
      ++n;
      if (!found || face_area(f) > face_area(*found)) found = &f;
    }
  }
  if (count) *count = n;
  return found;
}

// Every medial sample checked inside the solid, at distance r from its boundary and from each
// defining face (1e-3 of the diagonal), every sheet with two defining faces: issue 4 item 8 but
// the cover.
void expect_samples_sound(const test::InvariantReport& rep) {
  EXPECT_GT(rep.checked, 0);
  EXPECT_EQ(rep.outside, 0);
  EXPECT_LT(rep.worst_radius, 1e-3);
  EXPECT_LT(rep.worst_sheet, 1e-3);
  EXPECT_EQ(rep.bad_sheets, 0);
}

void expect_invariants(const MedialObject& mo, double step) {
  auto rep = test::check_invariants(mo, step);
  expect_samples_sound(rep);
  EXPECT_GT(rep.interior_points, 0);
  EXPECT_LE(rep.worst_cover, 1.0);
}

}  // namespace

TEST(MedialSurface3D, BoxSheetFlapsAndInvariants) {
  const double L = 10, W = 8, H = 2;
  auto solid = test::make_box_solid(L, W, H);
  MedialSurfaceStats st;
  MedialObject mo = compute_medial_surface(solid, {}, &st);
  EXPECT_EQ(mo.dimension, 3);
  EXPECT_EQ(mo.solid, solid);
  EXPECT_GT(st.boundary_samples, 1000);
  mo.validate();
  // The sheet between the two largest faces (z = 0: id 5, z = H: id 6).
  int n = 0;
  const MedialFace* main = sheet_between(mo, 5, 6, &n);
  ASSERT_NE(main, nullptr);
  EXPECT_EQ(n, 1);
  EXPECT_TRUE(main->primary);
  EXPECT_NEAR(face_area(*main), (L - H) * (W - H), 0.01 * (L - H) * (W - H));
  for (const auto& p : main->points) {
    EXPECT_NEAR(p.r, H / 2, 1e-6 * solid->diagonal());
    EXPECT_NEAR(p.p.z, H / 2, 1e-6 * solid->diagonal());
  }
  // Triangle edges at most the step (1% of the diagonal).
  const double step = 0.01 * solid->diagonal();
  double longest = 0;
  for (const auto& t : main->triangles)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, dist(main->points[t[k]].p, main->points[t[(k + 1) % 3]].p));
  EXPECT_LE(longest, step * (1 + 1e-9));
  // ... and no finer than the step either (issue 4 item 6: the Voronoi vertices the sheet is made
  // of lie several times closer): the median edge is over half the step.
  std::vector<double> edges;
  for (const auto& t : main->triangles)
    for (int k = 0; k < 3; ++k) edges.push_back(dist(main->points[t[k]].p, main->points[t[(k + 1) % 3]].p));
  std::nth_element(edges.begin(), edges.begin() + static_cast<long>(edges.size() / 2), edges.end());
  EXPECT_GT(edges[edges.size() / 2], 0.5 * step);
  // Its border too (edges of one triangle; its nodes used to stay at the spacing of the Voronoi
  // vertices): the median border edge is over half the step, and the border runs along the
  // sheet's rectangle, 2 (L - H) + 2 (W - H) long.
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : main->triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<double> border;
  double perimeter = 0;
  for (const auto& [e, count] : uses)
    if (count == 1) {
      border.push_back(dist(main->points[e.first].p, main->points[e.second].p));
      perimeter += border.back();
    }
  ASSERT_FALSE(border.empty());
  std::nth_element(border.begin(), border.begin() + static_cast<long>(border.size() / 2), border.end());
  EXPECT_GT(border[border.size() / 2], 0.5 * step);
  EXPECT_NEAR(perimeter, 2 * (L - H) + 2 * (W - H), 0.01 * (2 * (L - H) + 2 * (W - H)));
  // A flap to each of the 12 convex edges, not primary.
  for (const auto& e : solid->edges) {
    const MedialFace* flap = sheet_between(mo, e.faces[0], e.faces[1]);
    ASSERT_NE(flap, nullptr) << "no flap to edge " << e.id;
    EXPECT_FALSE(flap->primary) << "edge " << e.id;
    EXPECT_LT(std::min_element(flap->points.begin(), flap->points.end(),
                               [](auto& a, auto& b) { return a.r < b.r; })->r, 0.05 * H);
  }
  EXPECT_EQ(mo.faces.size(), 13u);
  // The main sheet's four bounding edges: lengths L - H and W - H, at radius H / 2.
  std::vector<double> lengths;
  for (int e : main->edges) lengths.push_back(edge_length(mo.edges[e]));
  std::sort(lengths.begin(), lengths.end());
  ASSERT_EQ(lengths.size(), 4u);
  EXPECT_NEAR(lengths[0], W - H, 0.01 * (W - H));
  EXPECT_NEAR(lengths[1], W - H, 0.01 * (W - H));
  EXPECT_NEAR(lengths[2], L - H, 0.01 * (L - H));
  EXPECT_NEAR(lengths[3], L - H, 0.01 * (L - H));
  // Four medial vertices equidistant from four faces at the sheet's corners.
  int corners = 0;
  for (const auto& v : mo.vertices)
    if (v.defining.size() >= 4 && std::fabs(v.radius - H / 2) < 1e-6) ++corners;
  EXPECT_EQ(corners, 4);
  expect_invariants(mo, step);
}

TEST(MedialSurface3D, BoxAccuracyDoesNotDependOnSampling) {
  // A coarser step moves nothing: the points are refined onto the exact bisectors.
  auto solid = test::make_box_solid(6, 5, 1.5);
  MedialSurfaceOptions opt;
  opt.sample_step = 0.03 * solid->diagonal();
  MedialObject mo = compute_medial_surface(solid, opt);
  const MedialFace* main = sheet_between(mo, 5, 6);
  ASSERT_NE(main, nullptr);
  EXPECT_NEAR(face_area(*main), 4.5 * 3.5, 0.01 * 4.5 * 3.5);
  for (const auto& p : main->points) EXPECT_NEAR(p.r, 0.75, 1e-9 * solid->diagonal());
  expect_invariants(mo, opt.sample_step);
}

TEST(MedialSurface3D, SamplesOfTheTwoPassesDoNotCrowd) {
  // The coarse pass's samples stay in the final set, which leaves out its own points where the
  // coarse grid has one: few samples have another within a twentieth of the step (measured: 176
  // of the box's 27,342; 610 of 33,030 when the final pass puts its points there too).
  auto solid = test::make_box_solid(10, 8, 2);
  std::vector<Vec3> pts;
  MedialSurfaceOptions opt;
  opt.samples_out = &pts;
  MedialSurfaceStats st;
  compute_medial_surface(solid, opt, &st);
  ASSERT_EQ(static_cast<long>(pts.size()), st.boundary_samples);
  const double step = 0.01 * solid->diagonal(), h = 0.05 * step;
  auto cell = [&](const Vec3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p.x / h)), static_cast<long long>(std::floor(p.y / h)),
                                    static_cast<long long>(std::floor(p.z / h))};
  };
  std::map<std::array<long long, 3>, std::vector<int>> grid;
  for (std::size_t i = 0; i < pts.size(); ++i) grid[cell(pts[i])].push_back(static_cast<int>(i));
  long crowded = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto c = cell(pts[i]);
    bool near = false;
    for (int a = -1; a <= 1 && !near; ++a)
      for (int b = -1; b <= 1 && !near; ++b)
        for (int d = -1; d <= 1 && !near; ++d) {
          auto it = grid.find({c[0] + a, c[1] + b, c[2] + d});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j != static_cast<int>(i) && dist(pts[i], pts[j]) < h) near = true;
        }
    crowded += near;
  }
  EXPECT_LT(crowded, static_cast<long>(0.01 * static_cast<double>(pts.size())));
  RecordProperty("crowded_samples", std::to_string(crowded) + " of " + std::to_string(pts.size()));
}

TEST(MedialSurface3D, EstimatedSamplesFollowTheCount) {
  // The estimate the commands check a small --sample-step against: within a factor 1.5 of the
  // samples taken, at the default step and smaller ones (a box, a cylinder; measured 0.76-0.99).
  for (SolidPtr solid : {test::make_box_solid(10, 8, 2), test::make_cylinder_solid(2, 10)}) {
    const double d = solid->diagonal();
    for (double step : {0.0, 0.006 * d, 0.003 * d}) {
      MedialSurfaceOptions opt;
      opt.sample_step = step;
      MedialSurfaceStats st;
      compute_medial_surface(solid, opt, &st);
      const double est = estimated_boundary_samples(*solid, step);
      EXPECT_GT(est, st.boundary_samples / 1.5) << "step " << step;
      EXPECT_LT(est, st.boundary_samples * 1.5) << "step " << step;
      RecordProperty("ratio_" + std::to_string(solid->faces.size()) + "_" + std::to_string(step), std::to_string(est / st.boundary_samples));
    }
  }
  // The count goes about as the inverse square of the step.
  auto box = test::make_box_solid(10, 8, 2);
  EXPECT_NEAR(estimated_boundary_samples(*box, 0.001) / estimated_boundary_samples(*box, 0.01), 100, 5);
  EXPECT_DOUBLE_EQ(estimated_boundary_samples(*box, 0), estimated_boundary_samples(*box, 0.01 * box->diagonal()));
}

TEST(MedialSurface3D, CylinderAxisAndCones) {
  const double R = 2, h = 10;
  auto solid = test::make_cylinder_solid(R, h);
  MedialObject mo = compute_medial_surface(solid);
  // The axis: one medial edge defined by the lateral face (id 1) alone, of length h - 2R, radius R.
  const MedialEdge* axis = nullptr;
  for (const auto& e : mo.edges)
    if (e.defining.size() == 1 && e.defining[0] == ObjectRef{EntityKind::Face, 1}) {
      EXPECT_EQ(axis, nullptr) << "more than one axis edge";
      axis = &e;
    }
  ASSERT_NE(axis, nullptr);
  EXPECT_NEAR(edge_length(*axis), h - 2 * R, 0.01 * (h - 2 * R));
  for (const auto& s : axis->geometry) {
    EXPECT_NEAR(s.r, R, 1e-6 * solid->diagonal());
    EXPECT_NEAR(std::hypot(s.p.x, s.p.y), 0, 1e-6 * solid->diagonal());
  }
  // The cone apexes at distance R from the caps.
  EXPECT_NEAR(std::min(mo.vertices[axis->v0].point.z, mo.vertices[axis->v1].point.z), R, 0.01 * R);
  EXPECT_NEAR(std::max(mo.vertices[axis->v0].point.z, mo.vertices[axis->v1].point.z), h - R, 0.01 * R);
  // Two cones (lateral with each cap); a cone of half-angle 45 degrees: r = distance to the cap.
  for (int cap : {2, 3}) {
    int n = 0;
    const MedialFace* cone = sheet_between(mo, 1, cap, &n);
    ASSERT_NE(cone, nullptr);
    EXPECT_EQ(n, 1);
    double slant = kPi * R * R * std::sqrt(2.0);
    EXPECT_NEAR(face_area(*cone), slant, 0.05 * slant);
    for (const auto& p : cone->points) {
      double to_cap = cap == 2 ? p.p.z : h - p.p.z;
      EXPECT_NEAR(p.r, to_cap, 1e-6 * solid->diagonal());
      EXPECT_NEAR(R - std::hypot(p.p.x, p.p.y), p.r, 1e-6 * solid->diagonal());
    }
  }
  EXPECT_EQ(mo.faces.size(), 2u);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3D, SphereCentre) {
  auto solid = test::make_sphere_solid(3);
  MedialObject mo = compute_medial_surface(solid);
  ASSERT_EQ(mo.vertices.size(), 1u);
  EXPECT_LT(norm(mo.vertices[0].point), 1e-6);
  EXPECT_NEAR(mo.vertices[0].radius, 3, 1e-6);
  EXPECT_EQ(mo.vertices[0].defining, (std::vector<ObjectRef>{{EntityKind::Face, 1}}));
  EXPECT_GE(mo.vertices[0].touching.size(), 4u);
  EXPECT_TRUE(mo.edges.empty());
  EXPECT_TRUE(mo.faces.empty());
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3D, TorusCoreCircle) {
  const double R = 5, r = 1;
  auto solid = test::make_torus_solid(R, r);
  MedialObject mo = compute_medial_surface(solid);
  ASSERT_EQ(mo.edges.size(), 1u);
  const MedialEdge& e = mo.edges[0];
  EXPECT_EQ(e.v0, e.v1);  // a closed loop
  EXPECT_NEAR(edge_length(e), 2 * kPi * R, 0.01 * 2 * kPi * R);
  for (const auto& s : e.geometry) {
    EXPECT_NEAR(s.r, r, 1e-6 * solid->diagonal());
    EXPECT_NEAR(std::hypot(s.p.x, s.p.y), R, 1e-3 * solid->diagonal());
  }
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3D, RejectsMisuse) {
  EXPECT_THROW(compute_medial_surface(nullptr), InvalidArgument);
  MedialSurfaceOptions opt;
  opt.sample_step = -1;
  EXPECT_THROW(compute_medial_surface(test::make_box_solid(1, 1, 1), opt), InvalidArgument);
}

// ------------------------------------------------------------------------------------------------
// The same exact cases read from CAD files (Gmsh OCC), and the invariants on the shared models.

#include <filesystem>

#include "io/solid_reader.hpp"
#include "support/test_solids.hpp"

namespace {

SolidPtr read_one(const std::string& path) {
  auto solids = read_solids(path);
  EXPECT_EQ(solids.size(), 1u) << path;
  return std::make_shared<Solid>(std::move(solids.at(0)));
}

std::vector<int> faces_of_kind(const Solid& s, SurfaceKind k) {
  std::vector<int> ids;
  for (const auto& f : s.faces)
    if (f.kind == k) ids.push_back(f.id);
  return ids;
}

}  // namespace

TEST(MedialSurface3DCad, BoxSheet) {
  auto solid = read_one(test::box_step(4, 3, 1));
  MedialObject mo = compute_medial_surface(solid);
  // The two largest faces are the ones with normal z: area 12 each.
  std::vector<int> big;
  for (const auto& f : solid->faces)
    if (std::fabs(f.area - 12) < 1e-6) big.push_back(f.id);
  ASSERT_EQ(big.size(), 2u);
  const MedialFace* main = sheet_between(mo, big[0], big[1]);
  ASSERT_NE(main, nullptr);
  EXPECT_TRUE(main->primary);
  EXPECT_NEAR(face_area(*main), 3.0 * 2.0, 0.01 * 6);
  for (const auto& p : main->points) EXPECT_NEAR(p.r, 0.5, 1e-6);
  for (const auto& e : solid->edges) {
    const MedialFace* flap = sheet_between(mo, e.faces[0], e.faces[1]);
    ASSERT_NE(flap, nullptr) << "edge " << e.id;
    EXPECT_FALSE(flap->primary);
  }
  // The topology of the hand-built box (support/box_medial.hpp): the sheet and 12 flaps; its 4
  // rim edges and the 8 edges to the corners; the sheet's 4 corners and the box's 8. (Before,
  // 8 more vertices without edges stood near the corners: chain ends replaced by the corners'.)
  EXPECT_EQ(mo.faces.size(), 13u);
  EXPECT_EQ(mo.edges.size(), 12u);
  EXPECT_EQ(mo.vertices.size(), 12u);
  for (const auto& v : mo.vertices) EXPECT_FALSE(v.edges.empty());
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// The axis of a cylinder of radius R and height h read from `path` (its lateral face of the given
// kind), and its two cones.
void expect_cylinder_axis(const std::string& path, double R, double h, SurfaceKind lateral_kind = SurfaceKind::Cylinder) {
  SCOPED_TRACE(path);
  auto solid = read_one(path);
  auto lateral = faces_of_kind(*solid, lateral_kind);
  ASSERT_EQ(lateral.size(), 1u);
  MedialObject mo = compute_medial_surface(solid);
  int axes = 0;
  for (const auto& e : mo.edges)
    if (e.defining == std::vector<ObjectRef>{{EntityKind::Face, lateral[0]}}) {
      ++axes;
      EXPECT_NEAR(edge_length(e), h - 2 * R, 0.01 * (h - 2 * R));
      for (const auto& s : e.geometry) EXPECT_NEAR(s.r, R, 1e-3 * solid->diagonal());
    }
  EXPECT_EQ(axes, 1);
  int cones = 0;
  for (const auto& f : mo.faces)
    if (f.defining[0].id == lateral[0] || f.defining[1].id == lateral[0]) ++cones;
  EXPECT_EQ(cones, 2);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3DCad, CylinderAxis) { expect_cylinder_axis(test::cylinder_step(1, 5), 1, 5); }

// The same cylinder with its lateral face stored as the extrusion of a circle (a type Gmsh does
// not name): recognised as a cylinder, it has the same axis.
TEST(MedialSurface3DCad, ExtrudedCylinderAxis) { expect_cylinder_axis(test::extruded_cylinder_step(1, 5), 1, 5); }

// An elliptic cylinder's balls touch its lateral face on both sides at equal distances (a sheet
// between the face and itself, not produced), never round a circle: no axis edge. (Taken as
// degenerate touches they were chained into one edge of 90k samples, over 1000 times the part.)
TEST(MedialSurface3DCad, EllipticCylinderHasNoAxis) {
  auto solid = read_one(test::elliptic_cylinder_step(6));
  MedialObject mo = compute_medial_surface(solid);
  for (const auto& e : mo.edges) {
    EXPECT_NE(e.defining.size(), 1u) << "an axis edge of length " << edge_length(e);
    EXPECT_LT(edge_length(e), solid->diagonal());
  }
  // The invariants but the cover: without the sheet between the face and itself (README, known
  // limitations) the balls leave the tube's core uncovered.
  expect_samples_sound(test::check_invariants(mo, 0.01 * solid->diagonal()));
}

// A torus segment's core is an open arc (not the closed circle of a whole torus: it was closed
// by a chord across the hole, through samples outside the part of radius near 0), ending where
// the balls reach the end caps, a radius r short of them: length R theta - 2 r.
TEST(MedialSurface3DCad, TorusSegmentCoreIsAnOpenArc) {
  const double R = 10, r = 1, theta = M_PI / 2;
  auto solid = read_one(test::torus_segment_step(R, r, 90));
  MedialObject mo = compute_medial_surface(solid);
  int cores = 0;
  for (const auto& e : mo.edges) {
    if (e.defining.size() != 1) continue;
    ++cores;
    EXPECT_NE(e.v0, e.v1);
    EXPECT_NEAR(edge_length(e), R * theta - 2 * r, 0.02 * (R * theta - 2 * r));
    double lo = INFINITY, hi = -INFINITY;  // the core's angular range
    for (const auto& q : e.geometry) {
      EXPECT_NEAR(std::hypot(q.p.x, q.p.y), R, 0.05 * r);
      EXPECT_NEAR(q.r, r, 0.05 * r);
      lo = std::min(lo, std::atan2(q.p.y, q.p.x));
      hi = std::max(hi, std::atan2(q.p.y, q.p.x));
    }
    // It ends where the ball of radius r touches an end cap: R sin(phi) = r from each cap.
    EXPECT_NEAR(lo, std::asin(r / R), 1e-3);
    EXPECT_NEAR(hi, theta - std::asin(r / R), 1e-3);
  }
  EXPECT_EQ(cores, 1);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// A pointed cone (base radius 2, apex at height 5): its lateral face alone defines the axis, from
// the centre of the largest ball (radius r h / (r + sqrt(r^2 + h^2)), touching the base) towards
// the apex, where the radius falls to 0; the sheet between the lateral face and the base meets it
// there. Past the apex the closest point of the lateral face is the apex (a degenerate edge, not
// on the border of its triangles): the axis end was put there, outside the cone, with the radius
// to the base's rim (5.44 for a largest ball of 1.354).
TEST(MedialSurface3DCad, ConeAxisEndsInsideAtTheApex) {
  const double r = 2, h = 5, largest = r * h / (r + std::hypot(r, h));
  auto solid = read_one(test::cone_step(r, h));
  MedialObject mo = compute_medial_surface(solid);
  int axes = 0;
  double top = 0;
  for (const auto& e : mo.edges) {
    if (e.defining.size() != 1) continue;
    ++axes;
    for (const auto& q : e.geometry) {
      EXPECT_LT(std::hypot(q.p.x, q.p.y), 1e-3 * solid->diagonal());
      EXPECT_LE(q.p.z, h);
      EXPECT_LE(q.r, largest * 1.001);
      EXPECT_NEAR(q.r, (h - q.p.z) * r / std::hypot(r, h), 1e-3 * solid->diagonal()) << "at z = " << q.p.z;
      top = std::max(top, q.p.z);
    }
    EXPECT_NEAR(e.geometry.front().p.z, largest, 0.01 * largest);
  }
  EXPECT_EQ(axes, 1);
  EXPECT_GT(top, h - 0.05 * h);  // it runs on to near the apex
  for (const auto& v : mo.vertices) {
    EXPECT_LE(v.point.z, h);
    EXPECT_LE(v.radius, largest * 1.001);
  }
  for (const auto& f : mo.faces)
    for (const auto& q : f.points) EXPECT_LE(q.r, largest * 1.001);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// A square bar 10 x 1 x 1: its axis is equidistant from the four lateral faces, which the cells
// see three or four at a time (it came out as 155 edges and 267 vertices): one edge defined by the
// four, from one end's ball (touching an end face too) to the other's, length 10 - 1, radius 0.5;
// the four sheets between neighbouring lateral faces bounded by it. (merge_degenerate_edges)
TEST(MedialSurface3DCad, SquareBarAxisIsOneEdgeOfFourFaces) {
  auto solid = read_one(test::box_step(10, 1, 1));
  MedialObject mo = compute_medial_surface(solid);
  std::vector<const MedialEdge*> axes;
  for (const auto& e : mo.edges)
    if (e.defining.size() >= 4) axes.push_back(&e);
  ASSERT_EQ(axes.size(), 1u);
  const MedialEdge& axis = *axes.front();
  EXPECT_EQ(axis.defining.size(), 4u);
  EXPECT_NEAR(edge_length(axis), 9, 0.01 * 9);
  for (const auto& q : axis.geometry) {
    EXPECT_NEAR(q.r, 0.5, 1e-3);
    EXPECT_NEAR(q.p.y, 0.5, 1e-3);
    EXPECT_NEAR(q.p.z, 0.5, 1e-3);
  }
  EXPECT_NE(axis.v0, axis.v1);
  for (int v : {axis.v0, axis.v1}) EXPECT_GE(mo.vertices[v].defining.size(), 5u);  // the ends' balls touch an end face
  int bounded = 0;
  for (int f : axis.faces) {
    const auto& sheet = mo.faces[f];
    EXPECT_NE(std::find(sheet.edges.begin(), sheet.edges.end(), static_cast<int>(&axis - mo.edges.data())), sheet.edges.end());
    bounded += 1;
  }
  EXPECT_EQ(bounded, 4);
  // The eight edges to the corners and the axis; no fragment left.
  EXPECT_EQ(mo.edges.size(), 9u);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// A B-spline cylinder (a sampled free-form face, round only within its accuracy) has the axis too.
TEST(MedialSurface3DCad, BSplineCylinderAxis) {
  expect_cylinder_axis(test::bspline_cylinder_brep(1, 5), 1, 5, SurfaceKind::BSpline);
}

TEST(MedialSurface3DCad, SphereCentre) {
  auto solid = read_one(test::sphere_step(1));
  MedialObject mo = compute_medial_surface(solid);
  ASSERT_EQ(mo.vertices.size(), 1u);
  EXPECT_LT(norm(mo.vertices[0].point), 1e-3 * solid->diagonal());
  EXPECT_NEAR(mo.vertices[0].radius, 1, 1e-3);
  EXPECT_TRUE(mo.faces.empty());
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// A sphere scaled into a B-spline face: its sampled surface converges only as h^2 by the poles
// and needs a 512 x 512 grid; without it every closest point was an OpenCASCADE projection
// (about 1 ms, serialised): 22 s for this centre at radius 10, an ellipsoid 4:2:1 over 300 s.
// The face is now sampled (accuracy > 0) and the centre comes out as for the analytic sphere.
TEST(MedialSurface3DCad, BSplineSphereCentre) {
  auto solid = read_one(test::scaled_sphere_step(1, 1, 1, 1));
  ASSERT_EQ(solid->faces.size(), 1u);
  EXPECT_EQ(solid->faces[0].kind, SurfaceKind::BSpline);
  const double acc = solid->geometry->accuracy(solid->faces[0].id);
  EXPECT_GT(acc, 0);
  EXPECT_LE(acc, 1e-6 * solid->diagonal());
  const auto t0 = std::chrono::steady_clock::now();
  MedialObject mo = compute_medial_surface(solid);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  ASSERT_EQ(mo.vertices.size(), 1u);
  EXPECT_LT(norm(mo.vertices[0].point), 1e-3 * solid->diagonal());
  EXPECT_NEAR(mo.vertices[0].radius, 1, 1e-3);
  EXPECT_TRUE(mo.faces.empty());
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3DCad, TorusCircle) {
  const double R = 2, r = 0.5;
  auto solid = read_one(test::torus_step(R, r));
  MedialObject mo = compute_medial_surface(solid);
  ASSERT_EQ(mo.edges.size(), 1u);
  EXPECT_EQ(mo.edges[0].v0, mo.edges[0].v1);
  EXPECT_NEAR(edge_length(mo.edges[0]), 2 * kPi * R, 0.01 * 2 * kPi * R);
  expect_invariants(mo, 0.01 * solid->diagonal());
}

TEST(MedialSurface3DCad, PlateWithHole) {
  const double lx = 6, ly = 4, t = 0.5, hr = 1;
  auto solid = read_one(test::plate_with_hole_step(lx, ly, t, hr));
  MedialObject mo = compute_medial_surface(solid);
  std::vector<int> big;
  for (const auto& f : solid->faces)
    if (f.kind == SurfaceKind::Plane && f.area > 0.5 * lx * ly) big.push_back(f.id);
  ASSERT_EQ(big.size(), 2u);
  const MedialFace* main = sheet_between(mo, big[0], big[1]);
  ASSERT_NE(main, nullptr);
  // The mid-plane inset by t/2 from the sides, less the disc of radius hole_r + t/2.
  double exact = (lx - t) * (ly - t) - kPi * (hr + t / 2) * (hr + t / 2);
  EXPECT_NEAR(face_area(*main), exact, 0.01 * exact);
  for (const auto& p : main->points) EXPECT_NEAR(p.r, t / 2, 1e-6);
  // Flaps from the hole's face to both plates.
  auto hole = faces_of_kind(*solid, SurfaceKind::Cylinder);
  ASSERT_FALSE(hole.empty());
  for (int b : big) {
    const MedialFace* flap = sheet_between(mo, hole[0], b);
    ASSERT_NE(flap, nullptr);
    EXPECT_FALSE(flap->primary);
  }
  expect_invariants(mo, 0.01 * solid->diagonal());
}

// A cube with a ball cut from its corner: the ball's centre is as far from the rims of the three
// planes the cut trims as from the spherical face, and its ball is empty (all outside the part).
// No medial point may lie there, whatever the triangulation the samples come from (Gmsh's
// all-at-once meshing or one face at a time) and the step.
TEST(MedialSurface3DCad, CornerCutByABallHasNoMedialPointOutside) {
  const std::string path = test::box_minus_corner_sphere_step(10, 4);
  for (int processes : {1, 2}) {
    SolidReadOptions ro;
    ro.mesher_processes = processes;
    const std::string copy = path + ".p" + std::to_string(processes) + ".step";
    std::filesystem::copy_file(path, copy, std::filesystem::copy_options::overwrite_existing);
    std::vector<Solid> solids = read_solids(copy, ro);
    std::filesystem::remove(copy);
    ASSERT_EQ(solids.size(), 1u);
    auto solid = std::make_shared<Solid>(std::move(solids.front()));
    for (double step : {0.01, 0.04}) {
      SCOPED_TRACE("processes " + std::to_string(processes) + ", step " + std::to_string(step));
      MedialSurfaceOptions opt;
      opt.sample_step = step * solid->diagonal();
      const MedialObject mo = compute_medial_surface(solid, opt);
      expect_samples_sound(test::check_invariants(mo, opt.sample_step, 300, 100));
    }
  }
}

TEST(MedialSurface3DCad, GeneratedPartsInvariants) {
  // The generated parts of the other tests (junctions, blends, lofts, bends, revolutions, pins,
  // holes) at the default step and at 4% of the diagonal: the invariants of issue 4 item 8.
  const std::vector<std::string> parts = {
      test::box_with_boss_step(),         test::thin_plate_with_boss_step(), test::t_junction_step(),
      test::short_web_t_junction_step(),  test::two_thickness_l_step(),      test::crossing_ribs_step(),
      test::ribbed_plate_step(),          test::l_bracket_step(),            test::l_bracket_with_hole_step(),
      test::plate_with_hole_step(),       test::plate_with_pin_step(),       test::rounded_box_step(4, 3, 2, 0.3),
      test::rounded_box_step(),           test::loft_step(),                 test::bent_pipe_step(),
      test::revolved_l_step(),            test::pipe_run_step(),             test::spline_prism_step(),
      test::box_minus_corner_sphere_step(), test::cylinder_step(),          test::torus_segment_step()};
  for (const std::string& path : parts) {
    std::vector<Solid> solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u) << path;
    auto solid = std::make_shared<Solid>(std::move(solids.front()));
    for (double step : {0.01, 0.04}) {
      SCOPED_TRACE(std::filesystem::path(path).filename().string() + ", step " + std::to_string(step));
      MedialSurfaceOptions opt;
      opt.sample_step = step * solid->diagonal();
      MedialObject mo;
      ASSERT_NO_THROW(mo = compute_medial_surface(solid, opt));
      const auto rep = test::check_invariants(mo, opt.sample_step, 150, 60);
      expect_samples_sound(rep);
      EXPECT_LE(rep.worst_cover, 1.0);
    }
  }
}

TEST(MedialSurface3DCad, SharedModelsInvariants) {
  // Every model of ../shared/models at a coarse step (4% of the diagonal, to keep the test fast;
  // the default sampling runs in the benchmark): the invariants of issue 4 item 8.
  const std::filesystem::path dir = MEDMESH_SHARED_DIR "/models";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  int models = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".step") continue;
    for (Solid& s : read_solids(entry.path().string())) {
      auto solid = std::make_shared<Solid>(std::move(s));
      MedialSurfaceOptions opt;
      opt.sample_step = 0.04 * solid->diagonal();
      MedialObject mo;
      ASSERT_NO_THROW(mo = compute_medial_surface(solid, opt)) << entry.path();
      ++models;
      EXPECT_FALSE(mo.faces.empty()) << entry.path();
      auto rep = test::check_invariants(mo, opt.sample_step, 80, 40);
      SCOPED_TRACE(entry.path().filename().string());
      EXPECT_EQ(rep.outside, 0);
      EXPECT_LT(rep.worst_radius, 1e-3);  // every edge and vertex sample, 80 face samples
      EXPECT_LT(rep.worst_sheet, 1e-3);
      EXPECT_LE(rep.worst_cover, 1.0);
      EXPECT_EQ(rep.bad_sheets, 0);
      RecordProperty(entry.path().filename().string(),
                     "outside " + std::to_string(rep.outside) + " radius " + std::to_string(rep.worst_radius) +
                         " sheet " + std::to_string(rep.worst_sheet) + " cover " + std::to_string(rep.worst_cover));
    }
  }
  EXPECT_GT(models, 0);
}

namespace {

/// Exact equality of two medial objects' geometry and topology.
void expect_identical(const MedialObject& a, const MedialObject& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (std::size_t v = 0; v < a.vertices.size(); ++v) {
    EXPECT_EQ(a.vertices[v].point.x, b.vertices[v].point.x);
    EXPECT_EQ(a.vertices[v].point.y, b.vertices[v].point.y);
    EXPECT_EQ(a.vertices[v].point.z, b.vertices[v].point.z);
    EXPECT_EQ(a.vertices[v].edges, b.vertices[v].edges);
  }
  for (std::size_t e = 0; e < a.edges.size(); ++e) {
    EXPECT_EQ(a.edges[e].v0, b.edges[e].v0);
    EXPECT_EQ(a.edges[e].v1, b.edges[e].v1);
    EXPECT_EQ(a.edges[e].faces, b.edges[e].faces);
    ASSERT_EQ(a.edges[e].geometry.size(), b.edges[e].geometry.size()) << "edge " << e;
    for (std::size_t i = 0; i < a.edges[e].geometry.size(); ++i) {
      EXPECT_EQ(a.edges[e].geometry[i].p.x, b.edges[e].geometry[i].p.x);
      EXPECT_EQ(a.edges[e].geometry[i].r, b.edges[e].geometry[i].r);
    }
  }
  for (std::size_t f = 0; f < a.faces.size(); ++f) {
    ASSERT_EQ(a.faces[f].points.size(), b.faces[f].points.size()) << "face " << f;
    EXPECT_EQ(a.faces[f].triangles, b.faces[f].triangles);
    for (std::size_t i = 0; i < a.faces[f].points.size(); ++i) EXPECT_EQ(a.faces[f].points[i].p.y, b.faces[f].points[i].p.y);
  }
}

}  // namespace

TEST(MedialSurface3DCad, SameInputSameOutputAnyThreadCount) {
  // Issue 4 item 8: the construction is deterministic: two calls in one process, and one or two
  // threads, give the same medial object (the medial edges used to depend on handle addresses).
  const std::filesystem::path file = MEDMESH_SHARED_DIR "/models/i02o_m2.step";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no " << file;
  auto solids = read_solids(file.string());
  ASSERT_FALSE(solids.empty());
  auto solid = std::make_shared<Solid>(std::move(solids[0]));
  MedialSurfaceOptions opt;
  opt.sample_step = 0.04 * solid->diagonal();
  opt.threads = 2;
  MedialObject first = compute_medial_surface(solid, opt);
  MedialObject second = compute_medial_surface(solid, opt);
  opt.threads = 1;
  MedialObject single = compute_medial_surface(solid, opt);
  EXPECT_GT(first.edges.size(), 10u);
  expect_identical(first, second, "second call");
  expect_identical(first, single, "one thread");
}
