// read_solids on CAD files (Gmsh OCC) and STL: topology against Gmsh's own tags, exact volumes,
// boundary mesh invariants, exact closest points on primitives, (u, v) round trips, STL patch
// splitting, and one-line InputErrors for every kind of bad input.
#include <gtest/gtest.h>
#include <sstream>
#include <iomanip>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include <gmsh.h>

#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "geometry/closed_surface.hpp"
#include "geometry/triangle_bvh.hpp"
#include "io/solid_reader.hpp"
#include "support/test_solids.hpp"

namespace medmesh {
namespace {

namespace fs = std::filesystem;
using namespace medmesh::test;
constexpr double kPi = std::numbers::pi;

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// The file imported with importShapes + synchronize into a new Gmsh model `name` (the caller
// removes it).
void import_into_model(const std::string& path, const std::string& name) {
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::model::add(name);
  gmsh::vectorpair out;
  gmsh::model::occ::importShapes(path, out, false);
  gmsh::model::occ::synchronize();
}

// Gmsh's tags after importShapes + synchronize of the file, in a model of its own.
struct GmshTags {
  std::vector<int> volumes, surfaces, curves, points;
};
GmshTags gmsh_tags(const std::string& path) {
  import_into_model(path, "tag-check");
  GmshTags t;
  for (int d = 0; d <= 3; ++d) {
    gmsh::vectorpair e;
    gmsh::model::getEntities(e, d);
    auto& dst = d == 0 ? t.points : d == 1 ? t.curves : d == 2 ? t.surfaces : t.volumes;
    for (const auto& x : e) dst.push_back(x.second);
    std::sort(dst.begin(), dst.end());
  }
  gmsh::model::remove();
  return t;
}

std::vector<int> ids_of(const auto& entities) {
  std::vector<int> ids;
  for (const auto& e : entities) ids.push_back(e.id);
  return sorted(ids);
}

// Invariants every solid must satisfy; `tol` is the allowed distance of boundary nodes from
// their faces, `volume_rel` the allowed relative gap between the mesh's and the solid's volume.
void check_invariants(const Solid& s, double tol, double volume_rel, int node_stride = 1) {
  SCOPED_TRACE(s.source + " volume " + std::to_string(s.id));
  ASSERT_GT(s.volume, 0);
  ASSERT_FALSE(s.faces.empty());
  ASSERT_TRUE(s.geometry);
  ASSERT_EQ(s.boundary.triangles.size(), s.boundary.triangle_face.size());
  // Closed, manifold, already consistently outward: orienting again changes nothing.
  auto tris = s.boundary.triangles;
  EXPECT_EQ(orient_closed_surface(s.boundary.nodes, tris), "");
  EXPECT_TRUE(tris == s.boundary.triangles);
  double mv = signed_volume(s.boundary.nodes, s.boundary.triangles);
  EXPECT_NEAR(mv, s.volume, volume_rel * s.volume);
  // Every triangle's face exists; every node is on its faces.
  const std::vector<int> all_faces = ids_of(s.faces);
  const std::set<int> face_ids(all_faces.begin(), all_faces.end());
  for (std::size_t t = 0; t < s.boundary.triangles.size(); t += node_stride) {
    int f = s.boundary.triangle_face[t];
    ASSERT_TRUE(face_ids.count(f)) << "triangle " << t << " has face " << f;
    for (int n : s.boundary.triangles[t]) {
      SurfacePoint q = s.geometry->closest_point(f, s.boundary.nodes[n]);
      EXPECT_LE(q.distance, tol) << "node " << n << " of face " << f;
      EXPECT_NEAR(norm(q.normal), 1.0, 1e-9);
    }
    // outward: the normal at the centroid agrees with the triangle's
    const auto& tr = s.boundary.triangles[t];
    Vec3 a = s.boundary.nodes[tr[0]], b = s.boundary.nodes[tr[1]], c = s.boundary.nodes[tr[2]];
    Vec3 nt = normalized(cross(b - a, c - a));
    SurfacePoint q = s.geometry->closest_point(f, (a + b + c) / 3.0);
    EXPECT_GT(dot(nt, q.normal), 0.5) << "triangle " << t << " of face " << f;
  }
  // Box within the nodes' range.
  for (const Vec3& p : s.boundary.nodes) {
    EXPECT_GE(p.x, s.box_lo.x - 1e-9 * s.diagonal());
    EXPECT_LE(p.z, s.box_hi.z + 1e-9 * s.diagonal());
  }
  // Edges: two faces of the solid, polyline from v0 to v1, dihedral in (0, 2 pi).
  for (const SolidEdge& e : s.edges) {
    ASSERT_EQ(e.faces.size(), 2u) << "edge " << e.id;
    for (int f : e.faces) EXPECT_TRUE(face_ids.count(f)) << "edge " << e.id;
    ASSERT_FALSE(e.polyline.empty()) << "edge " << e.id;
    if (e.v0 >= 0) {
      ASSERT_GE(s.vertex_index(e.v0), 0);
      EXPECT_LE(dist(e.polyline.front(), s.vertices[s.vertex_index(e.v0)].point), tol) << "edge " << e.id;
    }
    if (e.v1 >= 0) {
      EXPECT_LE(dist(e.polyline.back(), s.vertices[s.vertex_index(e.v1)].point), tol) << "edge " << e.id;
    }
    EXPECT_GT(e.dihedral, 0);
    EXPECT_LT(e.dihedral, 2 * kPi);
    for (std::size_t k = 0; k < e.polyline.size(); k += std::max<std::size_t>(1, e.polyline.size() / 4))
      for (int f : e.faces) EXPECT_LE(s.geometry->closest_point(f, e.polyline[k]).distance, tol) << "edge " << e.id;
  }
  for (const SolidFace& f : s.faces) EXPECT_GT(f.area, 0) << "face " << f.id;
}

// For random points: the closest point is on the face (near its triangles) and no farther than
// any node of the face (all of which lie on the face); (u, v) give the point back.
void check_closest_points(const Solid& s, int face_id, int count, double tol, unsigned seed = 1) {
  SCOPED_TRACE("face " + std::to_string(face_id));
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 3>> tris;
  std::map<int, int> local;
  for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t) {
    if (s.boundary.triangle_face[t] != face_id) continue;
    std::array<int, 3> lt;
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = local.emplace(s.boundary.triangles[t][k], static_cast<int>(nodes.size()));
      if (fresh) nodes.push_back(s.boundary.nodes[s.boundary.triangles[t][k]]);
      lt[k] = it->second;
    }
    tris.push_back(lt);
  }
  TriangleBVH bvh(nodes, tris);
  std::mt19937 rng(seed);
  Vec3 c = (s.box_lo + s.box_hi) * 0.5;
  double d = s.diagonal();
  std::uniform_real_distribution<double> U(-0.8, 0.8);
  for (int i = 0; i < count; ++i) {
    Vec3 p = c + Vec3{U(rng), U(rng), U(rng)} * d;
    SurfacePoint q = s.geometry->closest_point(face_id, p);
    EXPECT_NEAR(q.distance, dist(p, q.point), 1e-12 * d);
    EXPECT_LE(bvh.distance(q.point), tol);
    double best_node = INFINITY;
    for (const Vec3& n : nodes) best_node = std::min(best_node, dist(p, n));
    EXPECT_LE(q.distance, best_node + tol + 1e-9 * d);
    Vec3 n;
    Vec3 back = s.geometry->point_at(face_id, q.u, q.v, &n);
    EXPECT_LE(dist(back, q.point), 1e-7 * d);
    EXPECT_GT(dot(n, q.normal), 0.999);
  }
}

// Closest points on the lateral face of a unit cylinder about the z axis (0 < z < 5) from random
// points: exact distance, height and outward normal; `more` checks each further.
void check_unit_cylinder_points(const Solid& s, int face_id, int count, unsigned seed,
                                const std::function<void(const SurfacePoint&)>& more) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-3, 3), Z(0.01, 4.99);
  for (int i = 0; i < count; ++i) {
    Vec3 p{U(rng), U(rng), Z(rng)};
    SurfacePoint q = s.geometry->closest_point(face_id, p);
    EXPECT_NEAR(q.distance, std::fabs(std::hypot(p.x, p.y) - 1), 1e-12);
    EXPECT_NEAR(q.point.z, p.z, 1e-12);
    EXPECT_NEAR(dot(q.normal, normalized(Vec3{p.x, p.y, 0})), 1, 1e-12);  // outward
    more(q);
  }
}

const SolidFace& face_of_kind(const Solid& s, SurfaceKind kind) {
  for (const SolidFace& f : s.faces)
    if (f.kind == kind) return f;
  throw std::runtime_error("no face of that kind");
}

TEST(SolidReader, BoxTagsVolumeTopology) {
  std::string path = box_step(4, 3, 1);
  auto solids = read_solids(path);
  ASSERT_EQ(solids.size(), 1u);
  const Solid& s = solids[0];
  GmshTags g = gmsh_tags(path);
  EXPECT_EQ(g.volumes, std::vector<int>{s.id});
  EXPECT_EQ(ids_of(s.faces), g.surfaces);
  EXPECT_EQ(ids_of(s.edges), g.curves);
  EXPECT_EQ(ids_of(s.vertices), g.points);
  EXPECT_NEAR(s.volume, 12.0, 1e-9);
  EXPECT_NEAR(signed_volume(s.boundary.nodes, s.boundary.triangles), 12.0, 1e-9);
  EXPECT_NEAR(dist(s.box_lo, Vec3{0, 0, 0}), 0, 1e-6);
  EXPECT_NEAR(dist(s.box_hi, Vec3{4, 3, 1}), 0, 1e-6);
  EXPECT_EQ(s.faces.size(), 6u);
  EXPECT_EQ(s.edges.size(), 12u);
  EXPECT_EQ(s.vertices.size(), 8u);
  double area = 0;
  for (const SolidFace& f : s.faces) {
    EXPECT_EQ(f.kind, SurfaceKind::Plane);
    EXPECT_EQ(f.edges.size(), 4u);
    EXPECT_EQ(f.vertices.size(), 4u);
    area += f.area;
  }
  EXPECT_NEAR(area, 2 * (12 + 4 + 3), 1e-9);
  for (const SolidEdge& e : s.edges) {
    EXPECT_NEAR(e.dihedral, kPi / 2, 1e-9) << "edge " << e.id;
    EXPECT_TRUE(e.convex());
    EXPECT_NE(e.faces[0], e.faces[1]);
  }
  check_invariants(s, 1e-9, 1e-9);
  // Trimmed planes: the top face (z = 1) seen from far outside its rectangle.
  int top = -1;
  for (const SolidFace& f : s.faces) {
    SurfacePoint q = s.geometry->closest_point(f.id, {2, 1.5, 5});
    if (q.normal.z > 0.9) top = f.id;
  }
  ASSERT_GT(top, 0);
  SurfacePoint q = s.geometry->closest_point(top, {10, 1, 5});
  EXPECT_NEAR(dist(q.point, Vec3{4, 1, 1}), 0, 1e-9);
  EXPECT_NEAR(q.distance, std::sqrt(36.0 + 16.0), 1e-9);
  q = s.geometry->closest_point(top, {-1, -2, 0.5});
  EXPECT_NEAR(dist(q.point, Vec3{0, 0, 1}), 0, 1e-9);
  q = s.geometry->closest_point(top, {1.5, 2.5, -7});
  EXPECT_NEAR(dist(q.point, Vec3{1.5, 2.5, 1}), 0, 1e-12);
  for (const SolidFace& f : s.faces) check_closest_points(s, f.id, 50, 1e-9);
  EXPECT_THROW(s.geometry->closest_point(99, {0, 0, 0}), InvalidArgument);
}

// Gmsh 4.8 writes STEP and BREP but not IGES, so IGES is only checked for bad input here.
// Gmsh sets OpenMP's thread count for the whole process (to 1) when it initialises: after a CAD
// read, medmesh's own parallel loops must still get the count the process had (the medial
// surface ran on one core after every CAD read before). The fixture is written in a child, so
// that the read below is what initialises Gmsh in this process (ctest runs each test in a
// process of its own; in a run of the whole binary an earlier test may have done it).
TEST(SolidReader, KeepsTheProcessOpenMPThreadCount) {
  const ChildResult fixture = run_in_child([] { return box_step(4.25, 3, 1); }, 60);
  ASSERT_TRUE(fixture.ok) << fixture.why;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(3);
  const std::vector<Solid> solids = read_solids(fixture.bytes);
  const int after = omp_get_max_threads();
  omp_set_num_threads(saved);
  // The child's fixture directory (named after the child, which left with _exit).
  std::error_code ec;
  std::filesystem::remove_all(std::filesystem::path(fixture.bytes).parent_path(), ec);
  EXPECT_EQ(after, 3);
  ASSERT_EQ(solids.size(), 1u);
  EXPECT_NEAR(solids[0].volume, 4.25 * 3, 1e-6);
}

TEST(SolidReader, BrepBox) {
  {
    std::string path = box_file("brep");
    auto solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u);
    EXPECT_NEAR(solids[0].volume, 12.0, 1e-6);
    EXPECT_EQ(solids[0].faces.size(), 6u);
    EXPECT_EQ(ids_of(solids[0].faces), gmsh_tags(path).surfaces);
    check_invariants(solids[0], 1e-7, 1e-6);
  }
}

TEST(SolidReader, CylinderExactClosestPoints) {
  std::string path = cylinder_step(1, 5);
  auto solids = read_solids(path);
  ASSERT_EQ(solids.size(), 1u);
  const Solid& s = solids[0];
  EXPECT_NEAR(s.volume, kPi * 5, 1e-6);
  GmshTags g = gmsh_tags(path);
  EXPECT_EQ(ids_of(s.faces), g.surfaces);
  EXPECT_EQ(ids_of(s.edges), g.curves);
  check_invariants(s, 1e-9, 0.02);
  const SolidFace& lateral = face_of_kind(s, SurfaceKind::Cylinder);
  check_unit_cylinder_points(s, lateral.id, 200, 7, [&](const SurfacePoint& q) {
    Vec3 back = s.geometry->point_at(lateral.id, q.u, q.v);
    EXPECT_NEAR(dist(back, q.point), 0, 1e-12);
  });
  // Trimmed at the top rim: beyond z = 5 the closest point is on the circle.
  SurfacePoint q = s.geometry->closest_point(lateral.id, {2, 0, 7});
  EXPECT_NEAR(dist(q.point, Vec3{1, 0, 5}), 0, 1e-6);
  EXPECT_NEAR(q.distance, std::sqrt(5.0), 1e-6);
  // Rims: convex, pi/2; the seam (if any) smooth.
  for (const SolidEdge& e : s.edges) {
    if (e.faces[0] == e.faces[1]) {
      EXPECT_NEAR(e.dihedral, kPi, 1e-6) << "seam " << e.id;
    } else {
      EXPECT_NEAR(e.dihedral, kPi / 2, 1e-6) << "rim " << e.id;
      EXPECT_TRUE(e.convex());
    }
  }
  for (const SolidFace& f : s.faces) check_closest_points(s, f.id, 40, 0.03);
}

// A point on the far side of a fillet's axis has its foot on the cylinder off the fillet (on the
// missing three quarters): its closest point is on the fillet's border, at the end nearer in angle.
// Near the axis the chords of the faceted fillet come closer than its border, and their nearest
// point, projected, is farther than that (by up to 0.3 of the point's offset from the axis).
TEST(SolidReader, ClosestPointBeyondAFilletsAxisIsOnItsBorder) {
  const double R = 0.2;
  const Solid s = read_solids(rounded_box_step(3, 2, 1, R)).at(0);
  // The fillet of the edge y = z = 0: axis (x, R, R), face between the directions -y and -z.
  int fillet = -1;
  for (const SolidFace& f : s.faces)
    if (f.kind == SurfaceKind::Cylinder &&
        std::fabs(s.geometry->closest_point(f.id, {1.5, 0.05, 0.05}).distance - (std::hypot(0.15, 0.15) - R)) < 1e-9)
      fillet = f.id;
  ASSERT_GE(fillet, 0);
  int checked = 0;
  for (double off : {0.0005, 0.001, 0.002, 0.004, 0.02})
    for (double theta : {0.1, 0.4, 0.7, 1.0, 1.3}) {  // the offset's direction from +y, towards +z
      const Vec3 p{1.5, R + off * std::cos(theta), R + off * std::sin(theta)};
      // The ends: the directions pi (-y) and 3 pi / 2 (-z); the nearer in angle is nearer.
      const double du = std::min(std::numbers::pi - theta, theta + std::numbers::pi / 2);
      const double exact = std::sqrt(off * off + R * R - 2 * off * R * std::cos(du));
      const SurfacePoint q = s.geometry->closest_point(fillet, p);
      EXPECT_NEAR(q.distance, exact, 1e-9) << "offset " << off << ", direction " << theta;
      ++checked;
    }
  EXPECT_EQ(checked, 25);
}

// A face Gmsh names no analytic type ("Unknown": the linear extrusion of a circle) that is a
// cylinder in Gmsh's own (u, v) is recognised as one: exact closest points as for a named
// cylinder, with Gmsh's parameters.
TEST(SolidReader, ExtrudedCircleIsRecognisedAsCylinder) {
  const std::string path = test::extruded_cylinder_step(1, 5);
  import_into_model(path, "type-check");
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  int unknown = -1;
  for (const auto& [dim, tag] : faces) {
    std::string type;
    gmsh::model::getType(2, tag, type);
    if (type == "Unknown") unknown = tag;
  }
  ASSERT_GE(unknown, 0) << "the fixture should have a face of a type Gmsh does not name";
  auto solids = read_solids(path);
  ASSERT_EQ(solids.size(), 1u);
  const Solid& s = solids[0];
  const SolidFace& lateral = face_of_kind(s, SurfaceKind::Cylinder);
  EXPECT_EQ(lateral.id, unknown);
  check_unit_cylinder_points(s, lateral.id, 100, 11, [&](const SurfacePoint& q) {
    // (u, v) are Gmsh's: its own point at them is the closest point.
    std::vector<double> xyz;
    gmsh::model::getValue(2, unknown, {q.u, q.v}, xyz);
    ASSERT_EQ(xyz.size(), 3u);
    EXPECT_NEAR(dist(Vec3{xyz[0], xyz[1], xyz[2]}, q.point), 0, 1e-9);
  });
  gmsh::model::remove();
  for (const SolidFace& f : s.faces) check_closest_points(s, f.id, 40, 0.03);
}

// SolidReadOptions::volume_tolerance: the chords from the budget keep the boundary
// triangulation's volume within the tolerance of the CAD volume; 12 elements per circle miss it.
TEST(SolidReader, VolumeToleranceBoundsTheFacetedVolume) {
  const std::string paths[] = {cylinder_step(1, 5), sphere_step(1), torus_step(2, 0.5), plate_with_hole_step()};
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    SolidReadOptions coarse;
    coarse.mesh_size = 0.1;
    coarse.elements_per_circle = 12;
    SolidReadOptions bounded = coarse;
    bounded.volume_tolerance = 2e-3;
    bounded.elements_per_circle = 200;  // the budget alone, from 8 up to 200 per circle
    bounded.min_elements_per_circle = 8;
    const Solid a = read_solids(path, coarse).at(0), b = read_solids(path, bounded).at(0);
    const double ea = std::fabs(signed_volume(a.boundary.nodes, a.boundary.triangles) - a.volume) / a.volume;
    const double eb = std::fabs(signed_volume(b.boundary.nodes, b.boundary.triangles) - b.volume) / b.volume;
    EXPECT_GT(ea, 2e-3);
    EXPECT_LE(eb, 2e-3);
    EXPECT_GT(b.boundary.triangles.size(), a.boundary.triangles.size());
    check_invariants(b, 1e-6 * b.diagonal(), 2e-3);
  }
  SolidReadOptions bad;
  bad.volume_tolerance = -1;
  EXPECT_THROW(read_solids(paths[0], bad), InvalidArgument);
}

// With the meshing defaults (at most 26 per circle, 0.25%) the cap alone leaves a sphere's or a
// torus's faceted volume off by about 1% at a coarse size: curved all over, with no hole to make up
// for it. The reader measures that and meshes the curved faces again, finer.
TEST(SolidReader, VolumeToleranceHoldsWhereThePerCircleCapMissesIt) {
  for (const std::string& path : {sphere_step(1), torus_step(2, 0.5)}) {
    SCOPED_TRACE(path);
    SolidReadOptions o;
    o.mesh_size = 0.1;
    o.elements_per_circle = 26;
    o.min_elements_per_circle = 8;
    o.volume_tolerance = 2.5e-3;
    const Solid s = read_solids(path, o).at(0);
    const double e = std::fabs(signed_volume(s.boundary.nodes, s.boundary.triangles) - s.volume) / s.volume;
    EXPECT_LE(e, 2.5e-3);
    EXPECT_GT(e, 0.5e-3);  // not far finer than asked for
    check_invariants(s, 1e-6 * s.diagonal(), 2.5e-3);
  }
}

TEST(SolidReader, SphereAndTorusExactClosestPoints) {
  {
    auto solids = read_solids(sphere_step(1));
    ASSERT_EQ(solids.size(), 1u);
    const Solid& s = solids[0];
    EXPECT_NEAR(s.volume, 4.0 / 3 * kPi, 1e-6);
    check_invariants(s, 1e-9, 0.03);
    const SolidFace& f = face_of_kind(s, SurfaceKind::Sphere);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-2, 2);
    for (int i = 0; i < 200; ++i) {
      Vec3 p{U(rng), U(rng), U(rng)};
      SurfacePoint q = s.geometry->closest_point(f.id, p);
      EXPECT_NEAR(q.distance, std::fabs(norm(p) - 1), 1e-12);
      EXPECT_NEAR(dot(q.normal, normalized(p)), 1, 1e-12);
      EXPECT_NEAR(dist(s.geometry->point_at(f.id, q.u, q.v), q.point), 0, 1e-12);
    }
  }
  {
    auto solids = read_solids(torus_step(2, 0.5));
    ASSERT_EQ(solids.size(), 1u);
    const Solid& s = solids[0];
    EXPECT_NEAR(s.volume, 2 * kPi * kPi * 2 * 0.25, 1e-6);
    check_invariants(s, 1e-9, 0.03);
    const SolidFace& f = face_of_kind(s, SurfaceKind::Torus);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> U(-3, 3), Z(-1, 1);
    for (int i = 0; i < 200; ++i) {
      Vec3 p{U(rng), U(rng), Z(rng)};
      double rho = std::hypot(p.x, p.y);
      if (rho < 0.1) continue;
      SurfacePoint q = s.geometry->closest_point(f.id, p);
      EXPECT_NEAR(q.distance, std::fabs(std::hypot(rho - 2, p.z) - 0.5), 1e-12);
      EXPECT_NEAR(dist(s.geometry->point_at(f.id, q.u, q.v), q.point), 0, 1e-12);
    }
  }
}

TEST(SolidReader, BSplineFaceThroughGmsh) {
  auto solids = read_solids(loft_step());
  ASSERT_EQ(solids.size(), 1u);
  const Solid& s = solids[0];
  // Free-form faces are sampled Hermite surfaces checked against Gmsh within 1e-6 of the diagonal.
  check_invariants(s, 1e-6 * s.diagonal(), 0.03);
  bool has_bspline = false;
  for (const SolidFace& f : s.faces)
    if (f.kind == SurfaceKind::BSpline || f.kind == SurfaceKind::Other) {
      has_bspline = true;
      check_closest_points(s, f.id, 40, 0.05);
    }
  EXPECT_TRUE(has_bspline);
  // Points off the face along its normal at interior nodes project back onto those nodes.
  for (const SolidFace& f : s.faces) {
    if (f.kind != SurfaceKind::BSpline) continue;
    std::set<int> on_edges;
    std::map<std::pair<int, int>, int> count;
    for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        int a = s.boundary.triangles[t][k], b = s.boundary.triangles[t][(k + 1) % 3];
        if (s.boundary.triangle_face[t] != f.id) count[{std::min(a, b), std::max(a, b)}] += 0;
      }
    for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
      if (s.boundary.triangle_face[t] != f.id)
        for (int n : s.boundary.triangles[t]) on_edges.insert(n);
    int tested = 0;
    for (std::size_t t = 0; t < s.boundary.triangles.size() && tested < 200; ++t) {
      if (s.boundary.triangle_face[t] != f.id) continue;
      int n = s.boundary.triangles[t][0];
      if (on_edges.count(n)) continue;
      const Vec3 x = s.boundary.nodes[n];
      SurfacePoint at = s.geometry->closest_point(f.id, x);
      for (double off : {0.05, -0.05}) {
        SurfacePoint q = s.geometry->closest_point(f.id, x + at.normal * off);
        EXPECT_LE(dist(q.point, x), 1e-6 * s.diagonal()) << "node " << n << " offset " << off << " at " << x.x << " " << x.y << " " << x.z << " uv " << q.u << " " << q.v << " got " << q.point.x << " " << q.point.y << " " << q.point.z;
        EXPECT_NEAR(q.distance, std::fabs(off), 1e-6 * s.diagonal());
      }
      ++tested;
    }
    EXPECT_GT(tested, 20);
  }
  // The Gmsh model may be replaced by another caller: the geometry still answers the same.
  std::vector<Vec3> probe = {{0.3, 0.2, 1.0}, {2, 1, 0.5}, {-1, -1, 3}};
  std::vector<SurfacePoint> before;
  for (const SolidFace& f : s.faces)
    for (const Vec3& p : probe) before.push_back(s.geometry->closest_point(f.id, p));
  gmsh::clear();
  std::size_t k = 0;
  for (const SolidFace& f : s.faces)
    for (const Vec3& p : probe) EXPECT_LE(dist(s.geometry->closest_point(f.id, p).point, before[k++].point), 1e-9);
}

// The loft read with free-form faces through Gmsh under a lock (read once: its set-up projects
// every mesh probe with OpenCASCADE, which takes seconds).
const std::vector<Solid>& locked_loft() {
  static const std::vector<Solid> solids = [] {
    SolidReadOptions exact;
    exact.sample_free_form = false;
    return read_solids(loft_step(), exact);
  }();
  return solids;
}

TEST(SolidReader, BSplineFaceThroughGmshUnderALock) {
  auto sampled = read_solids(loft_step());
  const Solid& s = locked_loft()[0];
  check_invariants(s, 1e-7 * s.diagonal(), 0.03, 40);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.5, 1.5), Z(-0.5, 2.5);
  for (const SolidFace& f : s.faces) {
    if (f.kind != SurfaceKind::BSpline) continue;
    check_closest_points(s, f.id, 20, 0.05);
    // OCC's projection and the sampled surface agree.
    for (int i = 0; i < 50; ++i) {
      Vec3 p{U(rng), U(rng), Z(rng)};
      SurfacePoint a = s.geometry->closest_point(f.id, p), b = sampled[0].geometry->closest_point(f.id, p);
      // Interior feet agree exactly; where the foot leaves the face both snap the triangles'
      // nearest point, within the mesh tolerance.
      EXPECT_NEAR(a.distance, b.distance, 1e-3 * s.diagonal()) << p.x << " " << p.y << " " << p.z;
    }
    // The Gmsh model is replaced by another caller: the geometry imports the file again.
    std::vector<Vec3> probe = {{0.3, 0.2, 1.0}, {2, 1, 0.5}, {-1, -1, 3}};
    std::vector<SurfacePoint> before;
    for (const Vec3& p : probe) before.push_back(s.geometry->closest_point(f.id, p));
    gmsh::clear();
    for (std::size_t k = 0; k < probe.size(); ++k)
      EXPECT_LE(dist(s.geometry->closest_point(f.id, probe[k]).point, before[k].point), 1e-9);
  }
}

TEST(SolidReader, ThreadSafeQueries) {
  auto solids = read_solids(loft_step());
  auto more = read_solids(cylinder_step(1, 5));
  const auto& locked = locked_loft();
  for (const Solid* s : std::vector<const Solid*>{&solids[0], &more[0], &locked[0]}) {
    std::vector<Vec3> pts;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-2, 2);
    for (int i = 0; i < (s == &locked[0] ? 60 : 400); ++i) pts.push_back({U(rng), U(rng), U(rng) + 1});
    std::vector<SurfacePoint> serial, parallel(pts.size() * s->faces.size());
    for (const SolidFace& f : s->faces)
      for (const Vec3& p : pts) serial.push_back(s->geometry->closest_point(f.id, p));
    const int nf = static_cast<int>(s->faces.size()), np = static_cast<int>(pts.size());
#pragma omp parallel for num_threads(2) schedule(dynamic, 8)
    for (int k = 0; k < nf * np; ++k) parallel[k] = s->geometry->closest_point(s->faces[k / np].id, pts[k % np]);
    for (std::size_t k = 0; k < serial.size(); ++k) EXPECT_EQ(serial[k].point, parallel[k].point) << k;
  }
}

TEST(SolidReader, PartsWithHolesBossesAndJunctions) {
  struct Case {
    std::string path;
    double volume;
  };
  std::vector<Case> cases = {
      {plate_with_hole_step(6, 4, 0.5, 1), 6 * 4 * 0.5 - kPi * 0.5},
      {l_bracket_step(4, 3, 0.5, 2), (4 * 0.5 + 2.5 * 0.5) * 2},
      {t_junction_step(4, 0.5, 0.4, 2, 2), (4 * 0.5 + 0.4 * 2) * 2},
      {box_with_boss_step(), 12 + kPi * 0.36},
  };
  for (const Case& c : cases) {
    auto solids = read_solids(c.path);
    ASSERT_EQ(solids.size(), 1u) << c.path;
    EXPECT_NEAR(solids[0].volume, c.volume, 1e-6 * c.volume) << c.path;
    GmshTags g = gmsh_tags(c.path);
    EXPECT_EQ(ids_of(solids[0].faces), g.surfaces) << c.path;
    check_invariants(solids[0], 1e-9, 0.02);
  }
  // The L-bracket's inner edge is concave (3 pi / 2), the others convex.
  auto l = read_solids(l_bracket_step(4, 3, 0.5, 2));
  int concave = 0;
  for (const SolidEdge& e : l[0].edges) {
    if (e.dihedral > kPi + 0.1) {
      ++concave;
      EXPECT_NEAR(e.dihedral, 1.5 * kPi, 1e-9);
      EXPECT_NEAR(e.polyline.front().x, 0.5, 1e-9);
      EXPECT_NEAR(e.polyline.front().z, 0.5, 1e-9);
    } else {
      EXPECT_NEAR(e.dihedral, 0.5 * kPi, 1e-9);
    }
  }
  EXPECT_EQ(concave, 1);
}

TEST(SolidReader, TwoVolumesGiveTwoSolids) {
  std::string path = two_boxes_step();
  auto solids = read_solids(path);
  ASSERT_EQ(solids.size(), 2u);
  GmshTags g = gmsh_tags(path);
  EXPECT_EQ(g.volumes, (std::vector<int>{solids[0].id, solids[1].id}));
  for (const Solid& s : solids) {
    EXPECT_NEAR(s.volume, 1.0, 1e-9);
    EXPECT_EQ(s.faces.size(), 6u);
    check_invariants(s, 1e-9, 1e-9);
  }
  EXPECT_NEAR(solids[1].box_lo.x, 3.0, 1e-6);
  const std::vector<int> faces0 = ids_of(solids[0].faces);
  const std::set<int> f0(faces0.begin(), faces0.end());
  for (int f : ids_of(solids[1].faces)) EXPECT_FALSE(f0.count(f));
}

TEST(SolidReader, StlBoxAsciiAndBinary) {
  auto cad = read_solids(box_step(4, 3, 1));
  std::string ascii = (fs::path(solid_fixture_dir()) / "box_ascii.stl").string();
  std::string binary = (fs::path(solid_fixture_dir()) / "box_binary.stl").string();
  write_stl_ascii(cad[0], ascii);
  write_stl_binary(cad[0], binary);
  for (const std::string& path : {ascii, binary}) {
    SCOPED_TRACE(path);
    auto solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u);
    const Solid& s = solids[0];
    EXPECT_EQ(s.faces.size(), 6u);
    EXPECT_EQ(s.edges.size(), 12u);
    EXPECT_EQ(s.vertices.size(), 8u);
    EXPECT_NEAR(s.volume, 12, 1e-5);
    for (const SolidEdge& e : s.edges) {
      EXPECT_NEAR(e.dihedral, kPi / 2, 1e-6);
      EXPECT_GE(e.v0, 1);
      EXPECT_GE(e.v1, 1);
      EXPECT_NE(e.v0, e.v1);
    }
    for (const SolidFace& f : s.faces) {
      EXPECT_EQ(f.kind, SurfaceKind::Mesh);
      EXPECT_EQ(f.edges.size(), 4u);
      EXPECT_EQ(f.vertices.size(), 4u);
    }
    check_invariants(s, 1e-6, 1e-6);
    for (const SolidFace& f : s.faces) check_closest_points(s, f.id, 30, 1e-9);
  }
}

// An STL whose facets all face inward (the solid's "inside out" file) is oriented and read as the
// same solid, not refused for its negative volume.
TEST(SolidReader, StlFacingInwardReadsAsTheSameSolid) {
  auto cad = read_solids(box_step(4, 3, 1));
  const BoundaryMesh& m = cad[0].boundary;
  std::ostringstream o;
  o << std::setprecision(17) << "solid inward\n";
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.nodes[t[0]], &b = m.nodes[t[2]], &c = m.nodes[t[1]];  // reversed
    const Vec3 n = normalized(cross(b - a, c - a));
    o << " facet normal " << n.x << " " << n.y << " " << n.z << "\n  outer loop\n";
    for (const Vec3* p : {&a, &b, &c}) o << "   vertex " << p->x << " " << p->y << " " << p->z << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid inward\n";
  auto solids = read_solids(write_bytes("inward.stl", o.str()));
  ASSERT_EQ(solids.size(), 1u);
  EXPECT_NEAR(solids[0].volume, 12, 1e-5);
  EXPECT_EQ(solids[0].faces.size(), 6u);
  check_invariants(solids[0], 1e-6, 1e-6);
}

TEST(SolidReader, StlFeatureAngleSplitsCylinder) {
  auto cad = read_solids(cylinder_step(1, 5));
  std::string path = (fs::path(solid_fixture_dir()) / "cylinder.stl").string();
  write_stl_binary(cad[0], path);
  // Neighbouring lateral triangles differ by a few degrees (at most 2 pi / 20 = 18).
  SolidReadOptions coarse;
  auto s30 = read_solids(path, coarse);
  ASSERT_EQ(s30.size(), 1u);
  EXPECT_EQ(s30[0].faces.size(), 3u);  // two caps and the lateral face
  EXPECT_EQ(s30[0].edges.size(), 2u);  // two closed rims
  for (const SolidEdge& e : s30[0].edges) {
    EXPECT_EQ(e.v0, -1);
    EXPECT_NEAR(e.dihedral, kPi / 2, 0.02);
    EXPECT_NEAR(dist(e.polyline.front(), e.polyline.back()), 0, 1e-12);
  }
  check_invariants(s30[0], 1e-6, 1e-5);
  // Above the caps' 90 degrees everything is one face without edges.
  SolidReadOptions wide;
  wide.feature_angle = 100;
  auto s100 = read_solids(path, wide);
  EXPECT_EQ(s100[0].faces.size(), 1u);
  EXPECT_EQ(s100[0].edges.size(), 0u);
  check_invariants(s100[0], 1e-6, 1e-5);
  // The box: 6 faces at 30 degrees, 1 at 100.
  auto box = read_solids(box_step(4, 3, 1));
  std::string box_path = (fs::path(solid_fixture_dir()) / "box_for_angle.stl").string();
  write_stl_binary(box[0], box_path);
  EXPECT_EQ(read_solids(box_path, wide)[0].faces.size(), 1u);
}

void expect_input_error(const std::string& path, const std::string& what) {
  SCOPED_TRACE(path);
  try {
    read_solids(path);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(SolidReader, BadInputsThrowOneLineInputErrors) {
  std::string dir = solid_fixture_dir();
  expect_input_error(dir + "/missing.step", "no such file");
  expect_input_error(dir + "/missing.stl", "no such file");
  expect_input_error(write_bytes("empty.step", ""), "empty");
  expect_input_error(write_bytes("empty.stl", ""), "empty");
  expect_input_error(write_bytes("garbage.step", "hello, not a step file\n"), "not a STEP file");
  expect_input_error(write_bytes("garbage.brep", "\x01\x02garbage"), "not an OpenCASCADE BREP");
  expect_input_error(write_bytes("garbage.iges", "this is no IGES file at all\n"), "");
  expect_input_error(write_bytes("garbage.stl", "\x13\x37 random bytes that are not an STL"), "not an STL");
  expect_input_error(write_bytes("bad_ascii.stl", "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 zz\n"), "non-numeric");
  expect_input_error(write_bytes("truncated.step", "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(("), "");
  expect_input_error(write_bytes("shape.txt", "x"), "unknown solid file extension");
  fs::create_directories(dir + "/folder.step");
  expect_input_error(dir + "/folder.step", "directory");
  expect_input_error(surfaces_only_step(), "but no solid");
  expect_input_error(open_stl(), "open");
  expect_input_error(non_manifold_edge_stl(), "non-manifold");
  expect_input_error(non_manifold_vertex_stl(), "non-manifold");
  expect_input_error(flat_stl(), "volume is not positive");
  expect_input_error(edge_touching_boxes_brep(), "non-manifold");
}

// A non-manifold CAD volume is refused from its topology, naming the curve on four faces, before
// the surface mesher runs (each of its attempts would fail the same way).
TEST(SolidReader, NonManifoldCadVolumeNamesTheCurve) {
  try {
    read_solids(edge_touching_boxes_brep());
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bounds 4 of its faces"), std::string::npos) << m;
  }
}

// A second read of an unchanged file gives the same solids (from the cache); the same path with
// other bytes is read again.
TEST(SolidReader, RereadOfUnchangedFileGivesSameSolids) {
  const fs::path path = fs::path(solid_fixture_dir()) / "reread_box.step";
  fs::copy_file(box_step(1, 2, 3), path, fs::copy_options::overwrite_existing);
  std::vector<Solid> a = read_solids(path.string());
  const std::vector<Solid> b = read_solids(path.string());
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].volume, 6.0, 1e-9);
  EXPECT_EQ(a[0].boundary.triangles, b[0].boundary.triangles);
  EXPECT_EQ(a[0].boundary.triangle_face, b[0].boundary.triangle_face);
  ASSERT_EQ(a[0].boundary.nodes.size(), b[0].boundary.nodes.size());
  for (std::size_t i = 0; i < a[0].boundary.nodes.size(); ++i) EXPECT_EQ(dist(a[0].boundary.nodes[i], b[0].boundary.nodes[i]), 0.0);
  a[0].boundary.nodes.clear();  // copies: changing one leaves the next read whole
  EXPECT_EQ(read_solids(path.string())[0].boundary.nodes.size(), b[0].boundary.nodes.size());
  // Other options: read again with them (a finer triangulation).
  SolidReadOptions fine;
  fine.mesh_size = 0.01;
  EXPECT_GT(read_solids(path.string(), fine)[0].boundary.triangles.size(), b[0].boundary.triangles.size());
  fs::copy_file(box_step(2, 2, 3), path, fs::copy_options::overwrite_existing);
  EXPECT_NEAR(read_solids(path.string())[0].volume, 12.0, 1e-9);
  // All faces at once gives other triangles than one at a time: not a copy of the other's read;
  // 2 processes and one per core give the same ones: a copy.
  // (A torus segment: at once, one end cap gets 86 triangles and the other 84; one at a time, 84 both.)
  fs::copy_file(torus_segment_step(), path, fs::copy_options::overwrite_existing);
  SolidReadOptions one, two;
  one.mesher_processes = 1;
  two.mesher_processes = 2;
  const std::vector<Solid> by_face = read_solids(path.string());
  EXPECT_NE(read_solids(path.string(), one)[0].boundary.triangles.size(), by_face[0].boundary.triangles.size());
  EXPECT_EQ(read_solids(path.string(), two)[0].boundary.triangles, by_face[0].boundary.triangles);
}

TEST(SolidReader, TriangulationDoesNotDependOnTheMesherProcesses) {
  // Faces meshed by 2, 3 or 4 forked processes (each face alone): the same nodes in the same
  // order and the same triangles. Each read from its own copy of the file (the reader's cache
  // holds unchanged files by path).
  std::vector<std::string> parts = {ribbed_plate_step(), plate_with_hole_step()};
  const fs::path shared = fs::path(MEDMESH_SHARED_DIR) / "models" / "i15o_s8.step";
  if (fs::exists(shared)) parts.push_back(shared.string());
  for (const std::string& part : parts) {
    std::vector<std::vector<Solid>> reads;
    for (int processes : {2, 3, 4}) {
      const fs::path copy = fs::path(solid_fixture_dir()) / ("processes_" + std::to_string(processes) + fs::path(part).extension().string());
      fs::copy_file(part, copy, fs::copy_options::overwrite_existing);
      SolidReadOptions o;
      o.mesher_processes = processes;
      reads.push_back(read_solids(copy.string(), o));
      fs::remove(copy);
    }
    for (std::size_t k = 1; k < reads.size(); ++k) {
      ASSERT_EQ(reads[k].size(), reads[0].size()) << part;
      for (std::size_t i = 0; i < reads[0].size(); ++i) {
        const BoundaryMesh &a = reads[0][i].boundary, &b = reads[k][i].boundary;
        EXPECT_EQ(a.triangles, b.triangles) << part << " with " << k + 2 << " processes";
        EXPECT_EQ(a.triangle_face, b.triangle_face) << part;
        ASSERT_EQ(a.nodes.size(), b.nodes.size()) << part;
        std::size_t moved = 0;
        for (std::size_t n = 0; n < a.nodes.size(); ++n) moved += dist(a.nodes[n], b.nodes[n]) != 0.0;
        EXPECT_EQ(moved, 0u) << part;
      }
    }
  }
  SolidReadOptions bad;
  bad.mesher_processes = -1;
  EXPECT_THROW(read_solids(box_step(1, 2, 3), bad), InvalidArgument);
}

TEST(SolidReader, FacesThatChangeACurveAreMeshedAllAtOnce) {
  // A pointed cone at sizes for tets: Gmsh refines the cone face's curves (their node count
  // doubles) to mesh it next to the apex, so the base, meshed by another process on the curves as
  // they were, would not fit. The faces are then meshed all at once: the same triangles as with
  // one process (meshed one at a time they differ: 2535 nodes against 2538 at mesh_size 0.1,
  // where no curve changes), and a closed conformal boundary. (12 s: the cone face is slow.)
  SolidReadOptions o;
  o.mesh_size = 0.06;
  o.elements_per_circle = 26;
  o.volume_tolerance = 0.0025;
  std::vector<std::vector<Solid>> reads;
  for (int processes : {1, 2}) {
    const fs::path copy = fs::path(solid_fixture_dir()) / ("cone_processes_" + std::to_string(processes) + ".step");
    fs::copy_file(cone_step(10, 30), copy, fs::copy_options::overwrite_existing);
    o.mesher_processes = processes;
    reads.push_back(read_solids(copy.string(), o));
    fs::remove(copy);
    ASSERT_EQ(reads.back().size(), 1u);
  }
  for (std::size_t k = 1; k < reads.size(); ++k) {
    EXPECT_EQ(reads[k][0].boundary.triangles, reads[0][0].boundary.triangles) << k + 1 << " processes";
    ASSERT_EQ(reads[k][0].boundary.nodes.size(), reads[0][0].boundary.nodes.size());
    for (std::size_t n = 0; n < reads[0][0].boundary.nodes.size(); ++n)
      EXPECT_EQ(dist(reads[k][0].boundary.nodes[n], reads[0][0].boundary.nodes[n]), 0.0);
  }
  check_invariants(reads[1][0], 1e-6 * reads[1][0].diagonal(), 0.02, 3);
}

TEST(SolidReader, SharedModels) {
  fs::path dir = fs::path(MEDMESH_SHARED_DIR) / "models";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is missing";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".step") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    auto t0 = std::chrono::steady_clock::now();
    std::vector<Solid> solids;
    ASSERT_NO_THROW(solids = read_solids(f.string())) << f;
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(solids.empty()) << f;
    GmshTags g = gmsh_tags(f.string());
    std::vector<int> vols;
    for (const Solid& s : solids) vols.push_back(s.id);
    EXPECT_EQ(vols, g.volumes) << f;
    std::size_t tris = 0, analytic = 0, faces = 0;
    for (const Solid& s : solids) {
      tris += s.boundary.triangles.size();
      faces += s.faces.size();
      for (const SolidFace& face : s.faces) analytic += face.kind <= SurfaceKind::Torus;
      // STEP parts carry their own tolerances (edges off their faces by up to ~5e-5 of the
      // diagonal in i04o_m4), so the nodes of curves are within that of the faces.
      check_invariants(s, 1e-4 * s.diagonal(), 0.02, 7);
    }
    std::printf("[ shared  ] %-32s %zu solid(s) %4zu faces (%zu analytic) %7zu triangles  %.2f s\n",
                f.filename().c_str(), solids.size(), faces, analytic, tris, secs);
  }
}

}  // namespace
}  // namespace medmesh
