// The toolkit on medial surfaces computed by compute_medial_surface over the exact analytic
// solids of tests/support/analytic_solids.hpp: figures with known answers (the cylinder's axis)
// and invariants of the radius function on every medial entity.
#include <gtest/gtest.h>

#include <cmath>

#include "medial/medial_surface_3d.hpp"
#include "io/solid_reader.hpp"
#include "support/analytic_solids.hpp"
#include "support/test_solids.hpp"
#include "toolkit/inspect.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

using namespace medmesh::toolkit;

TEST(Toolkit3DComputed, CylinderAxisRadiusTouchingPointsAndInvariants) {
  const double R = 1, h = 4;
  SolidPtr solid = test::make_cylinder_solid(R, h);
  MedialObject mo = compute_medial_surface(solid);
  ASSERT_EQ(mo.dimension, 3);
  ASSERT_TRUE(mo.solid);
  // The axis: the medial edge defined by the lateral face (1) alone, of length h - 2R, radius R.
  int axis = -1;
  for (std::size_t i = 0; i < mo.edges.size(); ++i)
    if (mo.edges[i].defining == std::vector<ObjectRef>{{EntityKind::Face, 1}}) axis = static_cast<int>(i);
  ASSERT_GE(axis, 0) << "no medial edge defined by the lateral face alone";
  EXPECT_NEAR(edge_length(mo, axis), h - 2 * R, 0.01 * (h - 2 * R));
  double off = -1;
  EXPECT_NEAR(radius_at(mo, {0, 0, h / 2}, {EntityKind::Edge, axis}, &off), R, 1e-6);
  EXPECT_LT(off, 1e-3);
  EXPECT_NEAR(min_radius(mo, {EntityKind::Edge, axis}).radius, R, 1e-3);
  EXPECT_NEAR(max_radius(mo, {EntityKind::Edge, axis}).radius, R, 1e-3);
  EXPECT_NEAR(taper(mo, axis).end_ratio, 1, 1e-3);
  auto t = touching_points(mo, {EntityKind::Edge, axis}, {0, 0, h / 2});
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(std::hypot(t[0].point.x, t[0].point.y), R, 1e-9);  // on the lateral face
  EXPECT_NEAR(t[0].point.z, h / 2, 1e-3);

  // Invariants on every medial face: the radius at a triangle's centroid (off the nodes, so
  // evaluated on the exact geometry) is the distance to each defining face within 1e-3 of the
  // diagonal; touching points lie at that distance; the radius gradient is at most 1 (the
  // distance function is 1-Lipschitz); areas positive.
  const double tol = 1e-3 * solid->diagonal();
  double area = 0;
  for (std::size_t i = 0; i < mo.faces.size(); ++i) {
    const MedialFace& f = mo.faces[i];
    if (f.triangles.empty()) continue;
    const int id = static_cast<int>(i);
    area += face_area(mo, id);
    EXPECT_LE(face_taper(mo, id).max_gradient, 1.05) << "medial face " << i;
    EXPECT_GE(min_radius(mo, {EntityKind::Face, id}).radius, 0);
    for (std::size_t k = 0; k < f.triangles.size(); k += std::max<std::size_t>(1, f.triangles.size() / 20)) {
      const auto& tr = f.triangles[k];
      const Vec3 c = (f.points[tr[0]].p + f.points[tr[1]].p + f.points[tr[2]].p) / 3;
      const double r = radius_at(mo, c, {EntityKind::Face, id});
      for (const TouchingPoint& tp : touching_points(mo, {EntityKind::Face, id}, c))
        EXPECT_NEAR(dist(tp.point, c), r, tol) << "medial face " << i;
    }
  }
  EXPECT_GT(area, 0);
  EXPECT_GT(object_face_aspect_ratio(mo, 1), 0);
  EXPECT_GT(object_face_aspect_ratio(mo, 2, FaceSize::LongestExtent), 0);
}

// Solids without a primary sheet: a cube's wall thickness is its side (its flaps at their
// thickest, at the centre), a cylinder's its diameter (the axis), not the flaps' radius 0 at the
// convex edges.
TEST(Toolkit3DComputed, WallThicknessOfSolidsWithoutPrimarySheets) {
  SolidInspectReport r = inspect_solid(compute_medial_surface(test::make_box_solid(2, 2, 2)));
  EXPECT_EQ(r.primary_faces, 0u);
  EXPECT_NEAR(r.min_wall_thickness, 2, 0.02);
  EXPECT_NEAR(dist(r.min_wall_at, Vec3{1, 1, 1}), 0, 0.05);
  r = inspect_solid(compute_medial_surface(test::make_cylinder_solid(1, 4)));
  EXPECT_EQ(r.primary_faces, 0u);
  EXPECT_NEAR(r.min_wall_thickness, 2, 0.02);
  // A plate keeps its primary sheet's thickness.
  r = inspect_solid(compute_medial_surface(test::make_box_solid(4, 3, 0.5)));
  EXPECT_GT(r.primary_faces, 0u);
  EXPECT_NEAR(r.min_wall_thickness, 0.5, 0.005);
}

// A pin thinner than the plate it stands on: its axis (a medial edge bounding no sheet) counts
// with the primary sheets, so the minimum is the pin's diameter, not the plate's thickness.
TEST(Toolkit3DComputed, WallThicknessCountsAThinPinsAxis) {
  auto solid = read_solids(test::plate_with_pin_step()).at(0);
  SolidInspectReport r = inspect_solid(compute_medial_surface(std::make_shared<const Solid>(solid)));
  EXPECT_GT(r.primary_faces, 0u);
  EXPECT_NEAR(r.min_wall_thickness, 2, 0.02);
  EXPECT_EQ(r.min_wall_on.kind, EntityKind::Edge);
  // A torus segment's core (tube radius 1): 2.
  solid = read_solids(test::torus_segment_step(10, 1, 90)).at(0);
  r = inspect_solid(compute_medial_surface(std::make_shared<const Solid>(solid)));
  EXPECT_NEAR(r.min_wall_thickness, 2, 0.06);
  // A thin plate read from CAD (1/200 of its length): its sheet, not the short medial edges of
  // three faces at its corners, which bound no sheet either but run to radius 0.
  solid = read_solids(test::box_step(100, 50, 0.5)).at(0);
  r = inspect_solid(compute_medial_surface(std::make_shared<const Solid>(solid)));
  EXPECT_NEAR(r.min_wall_thickness, 0.5, 0.005);
}

// A box with rounded edges: the sheets between faces joined by a fillet start at the fillet's
// axis (radius 0.3) with their touches 90 degrees apart, like flaps; the wall is the box's
// thickness 2 (between its two largest faces), not twice the fillet radius.
TEST(Toolkit3DComputed, WallThicknessOfAFilletedBoxIsNotTheFillet) {
  auto solid = read_solids(test::rounded_box_step(4, 3, 2, 0.3)).at(0);
  SolidInspectReport r = inspect_solid(compute_medial_surface(std::make_shared<const Solid>(solid)));
  EXPECT_NEAR(r.min_wall_thickness, 2, 0.03);
}

}  // namespace
}  // namespace medmesh
