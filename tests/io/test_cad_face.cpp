// Planar faces of CAD files: CAD models are built with the Gmsh API in a temporary folder,
// written as BREP/STEP and read back through read_cad_face.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "support/error_checks.hpp"

namespace medmesh {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

using testing::input_error;

// A folder of this process's test files, removed at exit.
std::filesystem::path temp_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() : path(std::filesystem::temp_directory_path() / ("medmesh_cad_face_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

// The STEP writer of OpenCASCADE prints transfer statistics; keep the test log clean.
struct Quiet {
  int out = -1;
  Quiet() {
    std::cout.flush();
    std::fflush(stdout);
    int null = ::open("/dev/null", O_WRONLY);
    out = ::dup(1);
    ::dup2(null, 1);
    ::close(null);
  }
  ~Quiet() {
    std::cout.flush();
    std::fflush(stdout);
    ::dup2(out, 1);
    ::close(out);
  }
};

// Builds a model with the Gmsh API and writes it to the temporary folder.
std::string write_model(const std::string& name, const std::function<void()>& build) {
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::clear();
  build();
  gmsh::model::occ::synchronize();
  std::string path = (temp_dir() / name).string();
  {
    Quiet quiet;
    gmsh::write(path);
  }
  gmsh::clear();
  return path;
}

std::string rectangle_with_hole(const std::string& ext) {
  return write_model("plate" + ext, [] {
    int r = gmsh::model::occ::addRectangle(0, 0, 0, 4, 2);
    int d = gmsh::model::occ::addDisk(1, 1, 0, 0.5, 0.5);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::cut({{2, r}}, {{2, d}}, out, map);
  });
}

// Curve tags and point tags on the boundary of a surface of the loaded model.
std::set<int> boundary_tags(int dim_of_result, int face) {
  gmsh::vectorpair out;
  gmsh::model::getBoundary({{2, face}}, out, false, false, dim_of_result == 0);
  std::set<int> tags;
  for (const auto& dt : out)
    if (dt.first == dim_of_result) tags.insert(std::abs(dt.second));
  return tags;
}

TEST(CadFace, RectangleFromBrep) {
  std::string path = write_model("rect.brep", [] { gmsh::model::occ::addRectangle(1, 2, 0, 3, 2); });
  std::vector<double> frame;
  Face f = read_cad_face(path, 1, {}, &frame);
  EXPECT_NEAR(f.area(), 6.0, 1e-12);
  ASSERT_EQ(f.loops.size(), 1u);
  ASSERT_EQ(f.edges.size(), 4u);
  for (const auto& e : f.edges) {
    EXPECT_EQ(e.kind, CurveKind::Line);
    EXPECT_EQ(e.curve_name, "line");
  }
  // Object ids are the Gmsh tags of the model read_cad_face leaves loaded.
  std::set<int> edge_ids, vertex_ids;
  for (const auto& e : f.edges) edge_ids.insert(e.id);
  for (const auto& v : f.vertices) vertex_ids.insert(v.id);
  EXPECT_EQ(edge_ids, boundary_tags(1, 1));
  EXPECT_EQ(vertex_ids, boundary_tags(0, 1));
  // The frame is orthonormal and lies in the plane z = 0.
  ASSERT_EQ(frame.size(), 9u);
  Vec3 o{frame[0], frame[1], frame[2]}, u{frame[3], frame[4], frame[5]}, v{frame[6], frame[7], frame[8]};
  EXPECT_NEAR(o.z, 0, 1e-12);
  EXPECT_NEAR(norm(u), 1, 1e-12);
  EXPECT_NEAR(norm(v), 1, 1e-12);
  EXPECT_NEAR(dot(u, v), 0, 1e-12);
  EXPECT_NEAR(std::fabs(cross(u, v).z), 1, 1e-12);
  // Vertex positions map back to the rectangle's corners.
  for (const auto& vx : f.vertices) {
    Vec3 p = o + u * vx.p.x + v * vx.p.y;
    std::vector<double> xyz;
    gmsh::model::getValue(0, vx.id, {}, xyz);
    EXPECT_NEAR(dist(p, Vec3{xyz[0], xyz[1], xyz[2]}), 0, 1e-12);
  }
}

TEST(CadFace, DiskIsOneFullCircle) {
  std::string path = write_model("disk.step", [] { gmsh::model::occ::addDisk(0.5, -1, 0, 1.5, 1.5); });
  Face f = read_cad_face(path, 1);
  ASSERT_EQ(f.edges.size(), 1u);
  const ObjectEdge& e = f.edges[0];
  EXPECT_EQ(e.kind, CurveKind::Arc);
  EXPECT_EQ(e.v0, e.v1);
  EXPECT_NEAR(e.sweep, 2 * kPi, 1e-12);  // the outer loop is counter-clockwise
  EXPECT_NEAR(e.radius, 1.5, 1e-12);
  EXPECT_NEAR(f.area(), kPi * 2.25, 1e-12);
}

TEST(CadFace, RectangleWithCircularHoleFromStep) {
  std::string path = rectangle_with_hole(".step");
  Face f = read_cad_face(path, 1);
  EXPECT_NEAR(f.area(), 8 - kPi * 0.25, 1e-12);
  ASSERT_EQ(f.loops.size(), 2u);
  EXPECT_EQ(f.loops[0].edges.size(), 4u);
  ASSERT_EQ(f.loops[1].edges.size(), 1u);
  const ObjectEdge& hole = f.edges[f.loops[1].edges[0]];
  EXPECT_EQ(hole.kind, CurveKind::Arc);
  EXPECT_NEAR(hole.radius, 0.5, 1e-12);
  EXPECT_NEAR(hole.sweep, -2 * kPi, 1e-12);  // holes are clockwise
  EXPECT_LT(f.loop_area(1), 0);
  // The hole's centre is 1 from the left and bottom sides (0.5 from the nearest point).
  EXPECT_NEAR(f.closest_boundary(hole.center).distance, 0.5, 1e-12);
  EXPECT_FALSE(f.contains(hole.center));
}

TEST(CadFace, CircleArcsAreExact) {
  // A quarter disc of radius 2 about (1, 1): two lines and a circle arc made with addCircleArc.
  std::string path = write_model("quarter.brep", [] {
    int c = gmsh::model::occ::addPoint(1, 1, 0);
    int a = gmsh::model::occ::addPoint(3, 1, 0), b = gmsh::model::occ::addPoint(1, 3, 0);
    int l1 = gmsh::model::occ::addLine(c, a);
    int arc = gmsh::model::occ::addCircleArc(a, c, b);
    int l2 = gmsh::model::occ::addLine(b, c);
    int loop = gmsh::model::occ::addCurveLoop({l1, arc, l2});
    gmsh::model::occ::addPlaneSurface({loop});
  });
  Face f = read_cad_face(path, 1);
  ASSERT_EQ(f.edges.size(), 3u);
  int arcs = 0;
  for (const auto& e : f.edges) {
    if (e.kind != CurveKind::Arc) {
      EXPECT_EQ(e.kind, CurveKind::Line);
      continue;
    }
    ++arcs;
    EXPECT_EQ(e.curve_name, "circle");
    EXPECT_NEAR(e.radius, 2, 1e-12);
    EXPECT_NEAR(e.sweep, kPi / 2, 1e-12);  // counter-clockwise on the outer loop
    EXPECT_NEAR(std::fabs(e.param1 - e.param0), kPi / 2, 1e-12);  // the angle parameter
    // The centre is the corner where the two lines meet.
    double corner = INFINITY;
    for (const auto& v : f.vertices) corner = std::min(corner, dist(v.p, e.center));
    EXPECT_NEAR(corner, 0, 1e-12);
    EXPECT_NEAR(dist(e.point_at(f, 0.5), e.center), 2, 1e-12);
  }
  EXPECT_EQ(arcs, 1);
  EXPECT_NEAR(f.area(), kPi, 1e-12);
}

TEST(CadFace, BSplineEdgeBecomesAPolyline) {
  std::string path = write_model("spline.step", [] {
    int p1 = gmsh::model::occ::addPoint(0, 0, 0), p2 = gmsh::model::occ::addPoint(2, 0, 0);
    int p3 = gmsh::model::occ::addPoint(2, 2, 0), q1 = gmsh::model::occ::addPoint(1, 3, 0);
    int q2 = gmsh::model::occ::addPoint(0, 2, 0);
    int l1 = gmsh::model::occ::addLine(p1, p2), l2 = gmsh::model::occ::addLine(p2, p3);
    int bs = gmsh::model::occ::addBSpline({p3, q1, q2});
    int l3 = gmsh::model::occ::addLine(q2, p1);
    int loop = gmsh::model::occ::addCurveLoop({l1, l2, bs, l3});
    gmsh::model::occ::addPlaneSurface({loop});
  });
  CadFaceOptions options;
  Face f = read_cad_face(path, 1, options);
  double mass = 0;
  gmsh::model::occ::getMass(2, 1, mass);
  EXPECT_NEAR(f.area(), 4 + 2.0 / 3, 1e-5);  // a quadratic B-spline: the parabola's area
  EXPECT_NEAR(f.area(), mass, 1e-6 * mass);
  int polylines = 0;
  for (const auto& e : f.edges) {
    if (e.kind != CurveKind::Polyline) {
      EXPECT_EQ(e.kind, CurveKind::Line);
      continue;
    }
    ++polylines;
    EXPECT_EQ(e.curve_name, "bspline");
    ASSERT_EQ(e.polyline.size(), e.polyline_params.size());
    EXPECT_EQ(e.polyline.front(), f.vertices[e.v0].p);
    EXPECT_EQ(e.polyline.back(), f.vertices[e.v1].p);
    EXPECT_EQ(e.polyline_params.front(), e.param0);
    EXPECT_EQ(e.polyline_params.back(), e.param1);
    double step = options.polyline_step * f.diagonal();
    bool increasing = e.param1 > e.param0;
    for (std::size_t i = 1; i < e.polyline.size(); ++i) {
      EXPECT_LE(dist(e.polyline[i - 1], e.polyline[i]), step * 1.0001);
      EXPECT_EQ(e.polyline_params[i] > e.polyline_params[i - 1], increasing);
    }
  }
  EXPECT_EQ(polylines, 1);
}

// A scaled shape has B-spline curves only (OpenCASCADE's general transformation), and exporters
// write lines as degree-1 B-splines: such curves that are straight segments or circles are read
// as exact lines and arcs (not polylines of a thousand points, whose every closest-point query is
// a scan: the 2D medial axis of such a face took 0.9 s instead of 0.14), their Gmsh parameters
// kept in a table. The face and its medial axis are those of the unscaled shape, scaled.
TEST(CadFace, BSplinesThatAreLinesAndCirclesAreReadExactly) {
  auto plate = [](double scale) {
    return [scale] {
      const int r = gmsh::model::occ::addRectangle(0, 0, 0, 4, 2);
      const int c = gmsh::model::occ::addDisk(1, 1, 0, 0.5, 0.5);
      std::vector<std::pair<int, int>> out;
      std::vector<std::vector<std::pair<int, int>>> map;
      gmsh::model::occ::cut({{2, r}}, {{2, c}}, out, map);
      if (scale != 1) gmsh::model::occ::dilate(out, 0, 0, 0, scale, scale, scale);
    };
  };
  const Face native = read_cad_face(write_model("native_plate.step", plate(1)), 1);
  const Face scaled = read_cad_face(write_model("scaled_plate.step", plate(2)), 1);  // Gmsh's current model
  ASSERT_EQ(scaled.edges.size(), 5u);
  int lines = 0, arcs = 0;
  for (const ObjectEdge& e : scaled.edges) {
    EXPECT_EQ(e.curve_name, "bspline");
    EXPECT_TRUE(e.polyline.empty());
    lines += e.kind == CurveKind::Line;
    if (e.kind != CurveKind::Arc) continue;
    ++arcs;
    EXPECT_NEAR(e.radius, 1, 1e-9);
    EXPECT_NEAR(e.sweep, -2 * kPi, 1e-9);  // the hole, clockwise
    EXPECT_NEAR(dist(e.center, scaled.vertices[e.v0].p), 1, 1e-9);
  }
  EXPECT_EQ(lines, 4);
  EXPECT_EQ(arcs, 1);
  EXPECT_NEAR(scaled.area(), 4 * native.area(), 1e-9);
  EXPECT_NEAR(scaled.area(), 32 - kPi, 1e-9);
  // The parameter table: Gmsh's curve at parameter_at(t) is the edge's point at t.
  for (const ObjectEdge& e : scaled.edges) {
    ASSERT_GE(e.param_at_t.size(), 33u);
    EXPECT_DOUBLE_EQ(e.parameter_at(0), e.param0);
    EXPECT_NEAR(e.parameter_at(1), e.param1, 1e-9 * std::fabs(e.param1 - e.param0));
    // (The face's 2D frame may differ from x, y: distances from the edge's start are compared.)
    std::vector<double> start;
    gmsh::model::getValue(1, e.id, {e.parameter_at(0)}, start);
    ASSERT_EQ(start.size(), 3u);
    for (double t : {0.13, 0.5, 0.77}) {
      std::vector<double> xyz;
      gmsh::model::getValue(1, e.id, {e.parameter_at(t)}, xyz);
      ASSERT_EQ(xyz.size(), 3u);
      EXPECT_NEAR(xyz[2], 0, 1e-12);
      EXPECT_NEAR(std::hypot(xyz[0] - start[0], xyz[1] - start[1]), dist(e.point_at(scaled, t), e.point_at(scaled, 0)),
                  1e-6 * e.length(scaled));
    }
  }
  const MedialObject ms = compute_medial_axis_2d(std::make_shared<Face>(scaled));
  const MedialObject mn = compute_medial_axis_2d(std::make_shared<Face>(native));
  EXPECT_EQ(ms.edges.size(), mn.edges.size());
  EXPECT_EQ(ms.vertices.size(), mn.vertices.size());
  double rs = 0, rn = 0;
  for (const auto& v : ms.vertices) rs = std::max(rs, v.radius);
  for (const auto& v : mn.vertices) rn = std::max(rn, v.radius);
  EXPECT_NEAR(rs, 2 * rn, 1e-9);
}

TEST(CadFace, PlanarFaceTagsOfACylinder) {
  std::string path = write_model("cyl.step", [] { gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, 3, 1); });
  std::vector<int> planar = planar_face_tags(path);
  gmsh::vectorpair surfaces;
  gmsh::model::getEntities(surfaces, 2);
  ASSERT_EQ(surfaces.size(), 3u);
  ASSERT_EQ(planar.size(), 2u);
  for (const auto& [dim, tag] : surfaces) {
    std::string type;
    gmsh::model::getType(2, tag, type);
    bool is_planar = std::find(planar.begin(), planar.end(), tag) != planar.end();
    EXPECT_EQ(is_planar, type == "Plane") << "surface " << tag << " " << type;
    if (is_planar) {
      EXPECT_NEAR(read_cad_face(path, tag).area(), kPi, 1e-12);
    } else {
      std::string m = input_error([&] { read_cad_face(path, tag); });
      EXPECT_THAT(m, HasSubstr("face " + std::to_string(tag) + " is not planar (type Cylinder)"));
    }
  }
}

TEST(CadFace, SphereFaceIsNotPlanar) {
  std::string path = write_model("ball.brep", [] { gmsh::model::occ::addSphere(0, 0, 0, 1); });
  std::string m = input_error([&] { read_cad_face(path, 1); });
  EXPECT_THAT(m, HasSubstr(path));
  EXPECT_THAT(m, HasSubstr("face 1 is not planar (type Sphere)"));
}

TEST(CadFace, MissingTagIsRejected) {
  std::string path = rectangle_with_hole(".brep");
  std::string m = input_error([&] { read_cad_face(path, 7); });
  EXPECT_THAT(m, HasSubstr(path + ": no face with tag 7 (faces are 1..1)"));
}

TEST(CadFace, MissingFileIsRejected) {
  std::string path = (temp_dir() / "nothing.step").string();
  EXPECT_THAT(input_error([&] { read_cad_face(path, 1); }), HasSubstr(path + ": no such file"));
}

TEST(CadFace, UnknownExtensionIsRejected) {
  std::string path = (temp_dir() / "face.txt").string();
  std::ofstream(path) << "hello\n";
  EXPECT_FALSE(is_cad_file(path));
  EXPECT_TRUE(is_cad_file("A.STEP"));
  EXPECT_TRUE(is_cad_file("dir/b.iges"));
  EXPECT_THAT(input_error([&] { read_cad_face(path, 1); }), HasSubstr("unknown CAD file extension \".txt\""));
}

TEST(CadFace, GarbageFilesAreRejectedSilently) {
  std::string plain = (temp_dir() / "garbage.step").string();
  std::string headed = (temp_dir() / "headed.step").string();
  std::string brep = (temp_dir() / "garbage.brep").string();
  std::ofstream(plain) << "this is not a CAD file\n";
  std::ofstream(headed) << "ISO-10303-21;\nHEADER;\nnonsense (((\nEND-ISO-10303-21;\n";
  std::ofstream(brep) << "garbage\n";
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  std::string m1 = input_error([&] { read_cad_face(plain, 1); });
  std::string m2 = input_error([&] { read_cad_face(headed, 1); });
  std::string m3 = input_error([&] { read_cad_face(brep, 1); });
  std::string m4 = input_error([&] { planar_face_tags(headed); });
  std::string out = ::testing::internal::GetCapturedStdout();
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(m1, HasSubstr(plain + ": not a STEP file"));
  EXPECT_THAT(m2, HasSubstr(headed + ": cannot read the CAD file"));
  EXPECT_THAT(m3, HasSubstr(brep + ": not an OpenCASCADE BREP file"));
  EXPECT_THAT(m4, HasSubstr(headed + ": cannot read the CAD file"));
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  // Gmsh is still usable afterwards.
  EXPECT_NEAR(read_cad_face(rectangle_with_hole(".brep"), 1).area(), 8 - kPi * 0.25, 1e-12);
}

TEST(CadFace, PlanarFacesOfARealPartMatchGmshAreas) {
  const std::string path = MEDMESH_SHARED_DIR "/models/i10o_simp.step";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not there";
  std::vector<int> planar = planar_face_tags(path);
  ASSERT_FALSE(planar.empty());
  for (int tag : planar) {
    // Exact for lines and arcs with the default options; polylines (ellipses here) need a finer step.
    Face exact = read_cad_face(path, tag);
    bool all_exact = std::all_of(exact.edges.begin(), exact.edges.end(),
                                 [](const ObjectEdge& e) { return e.kind != CurveKind::Polyline; });
    double mass = 0;
    gmsh::model::occ::getMass(2, tag, mass);
    if (all_exact) {
      EXPECT_NEAR(exact.area(), mass, 1e-9 * mass) << "face " << tag;
    }
    CadFaceOptions fine;
    fine.polyline_step = 1e-4;
    Face f = read_cad_face(path, tag, fine);
    gmsh::model::occ::getMass(2, tag, mass);
    EXPECT_NEAR(f.area(), mass, 1e-6 * mass) << "face " << tag;
    std::set<int> ids;
    for (const auto& e : f.edges) ids.insert(e.id);
    EXPECT_EQ(ids, boundary_tags(1, tag)) << "face " << tag;
  }
}

}  // namespace
}  // namespace medmesh
