#include "support/test_solids.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <gmsh.h>

namespace medmesh::test {

namespace fs = std::filesystem;

std::string solid_fixture_dir() {
  // Removed when the test process exits (ctest runs every test in a process of its own: a
  // directory each, which would pile up in /tmp); not by forked children, which leave with _exit
  // or, should one return, see another pid.
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("medmesh_test_solids_" + std::to_string(::getpid()));
    pid_t owner = ::getpid();
    Dir() { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      if (::getpid() == owner) fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path.string();
}

namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Builds the shapes with `build` in a fresh Gmsh model and writes them to `name` (once).
std::string generate(const std::string& name, const std::function<void()>& build) {
  static std::mutex m;
  static std::set<std::string> done;
  std::lock_guard<std::mutex> lock(m);
  std::string path = (fs::path(solid_fixture_dir()) / name).string();
  if (done.count(path) && fs::exists(path)) return path;
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("medmesh-fixture-" + name);
  build();
  gmsh::model::occ::synchronize();
  {
    // OpenCASCADE's STEP writer prints its statistics straight to the terminal.
    std::fflush(nullptr);
    int saved = ::dup(1), null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1);
    try {
      gmsh::write(path);
    } catch (...) {
      std::fflush(nullptr);
      if (saved >= 0) ::dup2(saved, 1), ::close(saved);
      if (null >= 0) ::close(null);
      throw;
    }
    std::fflush(nullptr);
    if (saved >= 0) ::dup2(saved, 1), ::close(saved);
    if (null >= 0) ::close(null);
  }
  gmsh::model::remove();
  if (!fs::exists(path)) throw std::runtime_error("fixture not written: " + path);
  done.insert(path);
  return path;
}

// A planar polygon in the xz plane (y = 0) extruded by w along y.
void extrude_xz_polygon(const std::vector<std::array<double, 2>>& pts, double w) {
  std::vector<int> p, l;
  for (const auto& q : pts) p.push_back(gmsh::model::occ::addPoint(q[0], 0, q[1]));
  for (std::size_t i = 0; i < p.size(); ++i) l.push_back(gmsh::model::occ::addLine(p[i], p[(i + 1) % p.size()]));
  int loop = gmsh::model::occ::addCurveLoop(l);
  int s = gmsh::model::occ::addPlaneSurface({loop});
  gmsh::vectorpair out;
  gmsh::model::occ::extrude({{2, s}}, 0, w, 0, out);
}

void put_float(std::string& b, float f) {
  char c[4];
  std::memcpy(c, &f, 4);
  b.append(c, 4);
}

void write_stl_triangles_ascii(const std::vector<std::array<Vec3, 3>>& tris, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "solid medmesh_test\n";
  for (const auto& t : tris) {
    Vec3 n = normalized(cross(t[1] - t[0], t[2] - t[0]));
    out << " facet normal " << n.x << " " << n.y << " " << n.z << "\n  outer loop\n";
    for (const Vec3& p : t) out << "   vertex " << p.x << " " << p.y << " " << p.z << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid medmesh_test\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::vector<std::array<Vec3, 3>> triangles_of(const Solid& s) {
  std::vector<std::array<Vec3, 3>> out;
  for (const auto& t : s.boundary.triangles)
    out.push_back({s.boundary.nodes[t[0]], s.boundary.nodes[t[1]], s.boundary.nodes[t[2]]});
  return out;
}

std::vector<std::array<Vec3, 3>> tetrahedron(Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  // outward for a positively oriented tetrahedron (a, b, c, d)
  return {{a, c, b}, {a, b, d}, {b, c, d}, {c, a, d}};
}

// OpenCASCADE's boolean operations on dim tags, giving the result's.
gmsh::vectorpair fuse(const gmsh::vectorpair& objects, const gmsh::vectorpair& tools) {
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> map;
  gmsh::model::occ::fuse(objects, tools, out, map);
  return out;
}
gmsh::vectorpair cut(const gmsh::vectorpair& objects, const gmsh::vectorpair& tools) {
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> map;
  gmsh::model::occ::cut(objects, tools, out, map);
  return out;
}

}  // namespace

std::string box_step(double lx, double ly, double lz) {
  return generate("box_" + num(lx) + "x" + num(ly) + "x" + num(lz) + ".step",
                  [&] { gmsh::model::occ::addBox(0, 0, 0, lx, ly, lz); });
}

std::string box_file(const std::string& extension, double lx, double ly, double lz) {
  return generate("box_" + num(lx) + "x" + num(ly) + "x" + num(lz) + "." + extension,
                  [&] { gmsh::model::occ::addBox(0, 0, 0, lx, ly, lz); });
}

std::string cylinder_step(double r, double h) {
  return generate("cylinder_r" + num(r) + "_h" + num(h) + ".step",
                  [&] { gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, h, r); });
}

std::string cone_step(double r, double h) {
  return generate("cone_r" + num(r) + "_h" + num(h) + ".step",
                  [&] { gmsh::model::occ::addCone(0, 0, 0, 0, 0, h, r, 0); });
}

std::string extruded_cylinder_step(double r, double h) {
  return generate("extruded_cylinder_r" + num(r) + "_h" + num(h) + ".step", [&] {
    gmsh::vectorpair out;
    gmsh::model::occ::extrude({{2, gmsh::model::occ::addDisk(0, 0, 0, r, r)}}, 0, 0, h, out);
  });
}

std::string bspline_cylinder_brep(double r, double h) {
  return generate("bspline_cylinder_r" + num(r) + "_h" + num(h) + ".brep", [&] {
    std::vector<int> loops;
    for (double z : {0.0, 0.5 * h, h}) loops.push_back(gmsh::model::occ::addCurveLoop({gmsh::model::occ::addCircle(0, 0, z, r)}));
    gmsh::vectorpair out;
    gmsh::model::occ::addThruSections(loops, out, -1, true, false);
  });
}

std::string spline_prism_step(double h) {
  return generate("spline_prism_h" + num(h) + ".step", [&] {
    std::vector<int> pts;
    for (int k = 0; k < 8; ++k) pts.push_back(gmsh::model::occ::addPoint(2 * std::cos(k * M_PI / 4), std::sin(k * M_PI / 4), 0));
    pts.push_back(pts.front());
    const int curve = gmsh::model::occ::addSpline(pts);
    const int face = gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop({curve})});
    gmsh::vectorpair out;
    gmsh::model::occ::extrude({{2, face}}, 0, 0, h, out);
  });
}

std::string elliptic_cylinder_step(double h) {
  return generate("elliptic_cylinder_h" + num(h) + ".step", [&] {
    const int e = gmsh::model::occ::addEllipse(0, 0, 0, 2, 1);
    const int face = gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop({e})});
    gmsh::vectorpair out;
    gmsh::model::occ::extrude({{2, face}}, 0, 0, h, out);
  });
}

std::string torus_segment_step(double R, double r, double degrees) {
  return generate("torus_segment_R" + num(R) + "_r" + num(r) + "_a" + num(degrees) + ".step",
                  [&] { gmsh::model::occ::addTorus(0, 0, 0, R, r, -1, degrees * M_PI / 180); });
}

std::string plate_with_pin_step() {
  return generate("plate_with_pin.step", [] {
    const int plate = gmsh::model::occ::addBox(0, 0, 0, 10, 10, 4);
    const int pin = gmsh::model::occ::addCylinder(5, 5, 4, 0, 0, 3, 1);
    fuse({{3, plate}}, {{3, pin}});
  });
}

std::string l_bracket_with_hole_step() {
  return generate("l_bracket_with_hole.step", [] {
    const int base = gmsh::model::occ::addBox(0, 0, 0, 60, 40, 5);
    const int up = gmsh::model::occ::addBox(0, 0, 0, 5, 40, 50);
    const gmsh::vectorpair fused = fuse({{3, base}}, {{3, up}});
    const int hole = gmsh::model::occ::addCylinder(35, 20, -1, 0, 0, 7, 4);
    const gmsh::vectorpair out = cut(fused, {{3, hole}});
    // A general transformation (here by 1) turns every face into a B-spline surface, as some
    // exporters write them.
    gmsh::model::occ::dilate(out, 0, 0, 0, 1, 1, 1);
  });
}

std::string box_minus_corner_sphere_step(double side, double radius) {
  std::ostringstream name;
  name << "box_minus_corner_sphere_" << side << "_" << radius << ".step";
  return generate(name.str(), [side, radius] {
    const int box = gmsh::model::occ::addBox(0, 0, 0, side, side, side);
    const int ball = gmsh::model::occ::addSphere(0, 0, side, radius);
    cut({{3, box}}, {{3, ball}});
  });
}

std::string sphere_step(double r) {
  return generate("sphere_r" + num(r) + ".step", [&] { gmsh::model::occ::addSphere(0, 0, 0, r); });
}

std::string scaled_sphere_step(double r, double a, double b, double c) {
  return generate("scaled_sphere_r" + num(r) + "_" + num(a) + "_" + num(b) + "_" + num(c) + ".step", [&] {
    const int s = gmsh::model::occ::addSphere(0, 0, 0, r);
    gmsh::model::occ::dilate({{3, s}}, 0, 0, 0, a, b, c);
  });
}

std::string torus_step(double R, double r) {
  return generate("torus_R" + num(R) + "_r" + num(r) + ".step", [&] { gmsh::model::occ::addTorus(0, 0, 0, R, r); });
}

std::string bent_pipe_step(double R, double r_out, double r_in, double degrees) {
  return generate("bent_pipe_" + num(R) + "_" + num(r_out) + "_" + num(r_in) + "_" + num(degrees) + ".step", [&] {
    const double a = degrees * M_PI / 180;
    const int outer = gmsh::model::occ::addTorus(0, 0, 0, R, r_out, -1, a);
    const int inner = gmsh::model::occ::addTorus(0, 0, 0, R, r_in, -1, a);
    cut({{3, outer}}, {{3, inner}});
  });
}

std::string tube_step(double r_out, double r_in, double h, double ox, double oy, double dx, double dy, double dz) {
  const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
  return generate("tube_" + num(r_out) + "_" + num(r_in) + "_" + num(h) + "_" + num(ox) + "_" + num(oy) + "_" + num(dx) + "_" +
                      num(dy) + "_" + num(dz) + ".step",
                  [&] {
                    const int outer = gmsh::model::occ::addCylinder(ox, oy, 0, dx * h / l, dy * h / l, dz * h / l, r_out);
                    const int inner = gmsh::model::occ::addCylinder(ox, oy, 0, dx * h / l, dy * h / l, dz * h / l, r_in);
                    cut({{3, outer}}, {{3, inner}});
                  });
}

std::string flattened_bent_pipe_step() {
  return generate("bent_pipe_flattened_x.step", [] {
    const int outer = gmsh::model::occ::addTorus(0, 0, 0, 5, 1, -1, M_PI / 2);
    const int inner = gmsh::model::occ::addTorus(0, 0, 0, 5, 0.8, -1, M_PI / 2);
    const int cutter = gmsh::model::occ::addBox(5.9, -10, -10, 10, 20, 20);
    cut({{3, outer}}, {{3, inner}, {3, cutter}});
  });
}

std::string pipe_run_step(double turned) {
  return generate("pipe_run_" + num(turned) + ".step", [&] {
    auto hollow = [](int outer, int inner) { return cut({{3, outer}}, {{3, inner}}); };
    gmsh::vectorpair bend = hollow(gmsh::model::occ::addTorus(0, 0, 0, 5, 1, -1, M_PI / 2),
                                   gmsh::model::occ::addTorus(0, 0, 0, 5, 0.8, -1, M_PI / 2));
    gmsh::vectorpair a = hollow(gmsh::model::occ::addCylinder(5, 0, 0, 0, -3, 0, 1), gmsh::model::occ::addCylinder(5, 0, 0, 0, -3, 0, 0.8));
    gmsh::vectorpair b = hollow(gmsh::model::occ::addCylinder(0, 5, 0, -2, 0, 0, 1), gmsh::model::occ::addCylinder(0, 5, 0, -2, 0, 0, 0.8));
    if (turned != 0) gmsh::model::occ::rotate(b, 0, 5, 0, 1, 0, 0, turned);
    a.insert(a.end(), b.begin(), b.end());
    fuse(bend, a);
  });
}

std::string rounded_box_step(double lx, double ly, double lz, double radius) {
  return generate("rounded_box_" + num(lx) + "x" + num(ly) + "x" + num(lz) + "_r" + num(radius) + ".step", [&] {
    const int b = gmsh::model::occ::addBox(0, 0, 0, lx, ly, lz);
    gmsh::model::occ::synchronize();
    gmsh::vectorpair faces, edges;
    gmsh::model::getBoundary({{3, b}}, faces, false, false, false);
    gmsh::model::getBoundary(faces, edges, false, false, false);
    std::vector<int> curves;
    for (const auto& [dim, tag] : edges) curves.push_back(std::abs(tag));
    std::sort(curves.begin(), curves.end());
    curves.erase(std::unique(curves.begin(), curves.end()), curves.end());
    gmsh::vectorpair out;
    gmsh::model::occ::fillet({b}, curves, {radius}, out);
  });
}

std::string revolved_l_step(double degrees) {
  return generate("revolved_l_" + num(degrees) + ".step", [&] {
    std::vector<int> pts;
    for (auto [x, z] : std::vector<std::pair<double, double>>{{2, 0}, {4, 0}, {4, 0.5}, {2.5, 0.5}, {2.5, 2}, {2, 2}})
      pts.push_back(gmsh::model::occ::addPoint(x, 0, z));
    std::vector<int> lines;
    for (std::size_t i = 0; i < pts.size(); ++i) lines.push_back(gmsh::model::occ::addLine(pts[i], pts[(i + 1) % pts.size()]));
    const int s = gmsh::model::occ::addPlaneSurface({gmsh::model::occ::addCurveLoop(lines)});
    gmsh::vectorpair out;
    gmsh::model::occ::revolve({{2, s}}, 0, 0, 0, 0, 0, 1, degrees * M_PI / 180, out);
  });
}

std::string edge_touching_boxes_brep() {
  return generate("edge_touching_boxes.brep", [] {
    gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
    gmsh::model::occ::addBox(1, 1, 0, 1, 1, 1);
    gmsh::vectorpair out;
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::fragment({{3, 1}}, {{3, 2}}, out, map);  // the common edge becomes one curve
    gmsh::model::occ::synchronize();
    gmsh::vectorpair faces;
    gmsh::model::getBoundary({{3, 1}, {3, 2}}, faces, false, false, false);
    std::vector<int> tags;
    for (const auto& f : faces) tags.push_back(std::abs(f.second));
    gmsh::model::occ::remove({{3, 1}, {3, 2}});
    gmsh::model::occ::addVolume({gmsh::model::occ::addSurfaceLoop(tags, -1, false)});
  });
}

std::string plate_with_hole_step(double lx, double ly, double t, double hole_r) {
  return generate("plate_hole_" + num(lx) + "x" + num(ly) + "x" + num(t) + "_r" + num(hole_r) + ".step", [&] {
    int plate = gmsh::model::occ::addBox(0, 0, 0, lx, ly, t);
    int hole = gmsh::model::occ::addCylinder(lx / 2, ly / 2, -t, 0, 0, 3 * t, hole_r);
    cut({{3, plate}}, {{3, hole}});
  });
}

std::string l_bracket_step(double a, double b, double t, double w) {
  return generate("l_bracket_" + num(a) + "_" + num(b) + "_" + num(t) + "_" + num(w) + ".step",
                  [&] { extrude_xz_polygon({{0, 0}, {a, 0}, {a, t}, {t, t}, {t, b}, {0, b}}, w); });
}

std::string t_junction_step(double a, double t, double t2, double h, double w) {
  return generate("t_junction_" + num(a) + "_" + num(t) + "_" + num(t2) + "_" + num(h) + "_" + num(w) + ".step", [&] {
    double x0 = a / 2 - t2 / 2, x1 = a / 2 + t2 / 2;
    extrude_xz_polygon({{0, 0}, {a, 0}, {a, t}, {x1, t}, {x1, t + h}, {x0, t + h}, {x0, t}, {0, t}}, w);
  });
}

std::string box_with_boss_step() {
  return generate("box_with_boss.step", [] {
    int box = gmsh::model::occ::addBox(0, 0, 0, 4, 3, 1);
    int boss = gmsh::model::occ::addCylinder(2, 1.5, 1, 0, 0, 1, 0.6);
    fuse({{3, box}}, {{3, boss}});
  });
}

namespace {
void fuse_boxes(const std::vector<std::array<double, 6>>& boxes) {
  std::vector<std::pair<int, int>> tools;
  int first = -1;
  for (const auto& b : boxes) {
    int t = gmsh::model::occ::addBox(b[0], b[1], b[2], b[3], b[4], b[5]);
    if (first < 0) first = t;
    else tools.push_back({3, t});
  }
  fuse({{3, first}}, tools);
}
}  // namespace

std::string thin_plate_with_boss_step() {
  return generate("thin_plate_with_boss.step", [] {
    int plate = gmsh::model::occ::addBox(0, 0, 0, 8, 6, 0.5);
    int boss = gmsh::model::occ::addCylinder(4, 3, 0.5, 0, 0, 1.5, 1);
    fuse({{3, plate}}, {{3, boss}});
  });
}

std::string tube_between_plates_step() {
  return generate("tube_between_plates.step", [] {
    namespace occ = gmsh::model::occ;
    const gmsh::vectorpair tube = cut({{3, occ::addCylinder(0, 0, 2, 0, 0, 10, 6)}}, {{3, occ::addCylinder(0, 0, 2, 0, 0, 10, 5)}});
    gmsh::vectorpair rest{{3, occ::addBox(-20, -20, 12, 40, 40, 2)}};
    rest.insert(rest.end(), tube.begin(), tube.end());
    fuse({{3, occ::addBox(-20, -20, 0, 40, 40, 2)}}, rest);
  });
}

std::string open_box_tray_step() {
  return generate("open_box_tray.step", [] {
    namespace occ = gmsh::model::occ;
    cut({{3, occ::addBox(0, 0, 0, 60, 40, 20)}}, {{3, occ::addBox(2, 2, 2, 56, 36, 20)}});
  });
}

std::string ribbed_plate_step() {
  return generate("ribbed_plate.step", [] {
    namespace occ = gmsh::model::occ;
    int plate = occ::addBox(0, 0, 0, 12, 8, 0.6);
    int b1 = occ::addCylinder(3, 4, 0.6, 0, 0, 1.2, 0.8), b2 = occ::addCylinder(9, 4, 0.6, 0, 0, 1.2, 0.8);
    int rib = occ::addBox(3, 3.85, 0.6, 6, 0.3, 0.8);
    const gmsh::vectorpair body = fuse({{3, plate}}, {{3, b1}, {3, b2}, {3, rib}});
    int hole = occ::addCylinder(6, 1.5, -1, 0, 0, 3, 0.5);
    cut(body, {{3, hole}});
  });
}

std::string short_web_t_junction_step() {
  return generate("short_web_t_junction.step", [] { fuse_boxes({{0, 0, 0, 6, 4, 0.6}, {2.8, 1, 0.6, 0.4, 2, 2.4}}); });
}

std::string two_thickness_l_step() {
  return generate("two_thickness_l.step", [] { fuse_boxes({{0, 0, 0, 6, 4, 0.5}, {0, 0, 0.5, 1, 2.5, 4}}); });
}

std::string crossing_ribs_step(double t2) {
  return generate("crossing_ribs_" + std::to_string(t2) + ".step", [t2] {
    fuse_boxes({{0, 0, 0, 6, 6, 0.5}, {2.75, 0.5, 0.5, 0.5, 5, 2}, {0.5, 3 - t2 / 2, 0.5, 5, t2, 2}});
  });
}

std::string loft_step() {
  return generate("loft.step", [] {
    int c0 = gmsh::model::occ::addCircle(0, 0, 0, 1);
    int w0 = gmsh::model::occ::addWire({c0});
    int c1 = gmsh::model::occ::addEllipse(0, 0, 2, 1.5, 0.8);
    int w1 = gmsh::model::occ::addWire({c1});
    gmsh::vectorpair out;
    gmsh::model::occ::addThruSections({w0, w1}, out, -1, true, false);
  });
}

std::string flat_stl() {
  std::vector<std::array<Vec3, 3>> tris = {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}},
                                           {Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{1, 0, 0}}};
  std::string path = (fs::path(solid_fixture_dir()) / "flat.stl").string();
  write_stl_triangles_ascii(tris, path);
  return path;
}

std::string two_boxes_step() {
  return generate("two_boxes.step", [] {
    gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
    gmsh::model::occ::addBox(3, 0, 0, 1, 1, 1);
  });
}

std::string surfaces_only_step() {
  return generate("surfaces_only.step", [] {
    int box = gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
    gmsh::model::occ::remove({{3, box}}, false);  // keeps its six faces
  });
}

void write_stl_ascii(const Solid& solid, const std::string& path) { write_stl_triangles_ascii(triangles_of(solid), path); }

void write_stl_binary(const Solid& solid, const std::string& path) {
  std::string b(80, ' ');
  b.replace(0, 18, "medmesh test solid");
  std::uint32_t n = static_cast<std::uint32_t>(solid.boundary.triangles.size());
  b.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : triangles_of(solid)) {
    Vec3 nn = normalized(cross(t[1] - t[0], t[2] - t[0]));
    for (double c : {nn.x, nn.y, nn.z}) put_float(b, static_cast<float>(c));
    for (const Vec3& p : t)
      for (double c : {p.x, p.y, p.z}) put_float(b, static_cast<float>(c));
    b.append(2, '\0');
  }
  std::ofstream out(path, std::ios::binary);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string open_stl() {
  // A unit cube of 12 triangles with one missing.
  std::vector<Vec3> c;
  for (int k = 0; k < 8; ++k) c.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
  std::vector<std::array<Vec3, 3>> tris = {
      {c[0], c[2], c[3]}, {c[0], c[3], c[1]},  // z = 0
      {c[4], c[5], c[7]}, {c[4], c[7], c[6]},  // z = 1
      {c[0], c[1], c[5]}, {c[0], c[5], c[4]},  // y = 0
      {c[2], c[6], c[7]}, {c[2], c[7], c[3]},  // y = 1
      {c[0], c[4], c[6]}, {c[0], c[6], c[2]},  // x = 0
      {c[1], c[3], c[7]},                      // x = 1, one of two
  };
  std::string path = (fs::path(solid_fixture_dir()) / "open_box.stl").string();
  write_stl_triangles_ascii(tris, path);
  return path;
}

std::string non_manifold_edge_stl() {
  auto t1 = tetrahedron({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  auto t2 = tetrahedron({0, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 0, -1});  // shares the edge (0,0,0)-(1,0,0)
  t1.insert(t1.end(), t2.begin(), t2.end());
  std::string path = (fs::path(solid_fixture_dir()) / "non_manifold_edge.stl").string();
  write_stl_triangles_ascii(t1, path);
  return path;
}

std::string non_manifold_vertex_stl() {
  auto t1 = tetrahedron({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  auto t2 = tetrahedron({0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1});  // shares only the origin
  t1.insert(t1.end(), t2.begin(), t2.end());
  std::string path = (fs::path(solid_fixture_dir()) / "non_manifold_vertex.stl").string();
  write_stl_triangles_ascii(t1, path);
  return path;
}

std::string write_bytes(const std::string& name, const std::string& bytes) {
  std::string path = (fs::path(solid_fixture_dir()) / name).string();
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

}  // namespace medmesh::test
