// Sweep recognition and the sweep mesher on CAD solids written with Gmsh OCC
// (tests/support/test_solids.hpp, plus a plate with three holes made here): all hex, no inverted
// hex, volume within 0.5% of OpenCASCADE's, conformal (every interior face shared by exactly two
// hexes), every boundary face of the cells given once as a boundary facet, tagged with the CAD
// face its nodes lie on, and oriented outwards.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/kernel_intervals.hpp"
#include "meshing/quality.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "support/hex_mesh_checks.hpp"
#include "support/test_solids.hpp"

namespace medmesh::meshing {
namespace {

namespace fs = std::filesystem;
using testing::check_hex_mesh;
using testing::Checked;

struct Swept {
  Solid solid;
  subdivide::SweepRecognition rec;
  Mesh mesh;
  SweepMeshStats stats;
};

Swept sweep_file(const std::string& path, double size, int layers = 0) {
  auto solids = read_solids(path);
  EXPECT_EQ(solids.size(), 1u);
  Swept s{solids.at(0), {}, {}, {}};
  s.rec = subdivide::recognise_sweep(s.solid);
  EXPECT_TRUE(s.rec.sweepable) << path << ": " << s.rec.reason;
  if (!s.rec.sweepable) return s;
  SweepMeshOptions o;
  o.size = size;
  o.layers = layers;
  s.mesh = sweep_mesh(s.solid, s.rec.sweep, o, &s.stats);
  return s;
}

TEST(SweepMesher, BoxIsExact) {
  Swept s = sweep_file(test::box_step(4, 3, 1), 0.25);
  ASSERT_TRUE(s.rec.sweepable);
  // Fewest layers: the sweep runs along z (height 1), the smallest extent.
  EXPECT_NEAR(std::fabs(s.rec.sweep.direction.z), 1.0, 1e-12);
  EXPECT_NEAR(s.rec.sweep.height, 1.0, 1e-9);
  EXPECT_EQ(s.rec.sweep.linking_faces.size(), 4u);
  EXPECT_EQ(s.rec.sweep.linking_face_of_edge.size(), 4u);
  EXPECT_EQ(s.stats.layers, 4);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.25);
  EXPECT_NEAR(c.volume, 12.0, 1e-9);
  EXPECT_NEAR(s.solid.volume, 12.0, 1e-9);
  EXPECT_GT(c.min_sj, 0.99);  // a box meshes with boxes
  // Layers given explicitly.
  SweepMeshOptions o;
  o.size = 0.25;
  o.layers = 7;
  SweepMeshStats st;
  Mesh m = sweep_mesh(s.solid, s.rec.sweep, o, &st);
  EXPECT_EQ(st.layers, 7);
  EXPECT_EQ(m.num_cells(), st.source_quads * 7);
}

TEST(SweepMesher, PlateWithHole) {
  Swept s = sweep_file(test::plate_with_hole_step(6, 4, 0.5, 1), 0.3);
  ASSERT_TRUE(s.rec.sweepable);
  EXPECT_NEAR(s.rec.sweep.height, 0.5, 1e-9);
  EXPECT_EQ(s.rec.sweep.linking_faces.size(), 5u);  // four walls and the hole's cylinder
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.3);
  const double exact = 6 * 4 * 0.5 - M_PI * 0.5;
  EXPECT_NEAR(s.solid.volume, exact, 1e-6 * exact);
  EXPECT_NEAR(c.volume, exact, 0.005 * exact);
  EXPECT_GE(c.volume, exact * (1 - 1e-9));  // the hole's chords cut off less than its circle
  EXPECT_GT(c.min_sj, 0.2);
}

TEST(SweepMesher, LBracketExtrusion) {
  Swept s = sweep_file(test::l_bracket_step(4, 3, 0.5, 2), 0.25);
  ASSERT_TRUE(s.rec.sweepable);
  EXPECT_NEAR(std::fabs(s.rec.sweep.direction.y), 1.0, 1e-9);
  EXPECT_NEAR(s.rec.sweep.height, 2.0, 1e-9);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.25);
  EXPECT_NEAR(c.volume, s.solid.volume, 1e-9 * s.solid.volume);  // straight profile: exact
  EXPECT_GT(c.min_sj, 0.3);
}

TEST(SweepMesher, TJunctionExtrusion) {
  Swept s = sweep_file(test::t_junction_step(), 0.2);
  ASSERT_TRUE(s.rec.sweepable);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.2);
  EXPECT_NEAR(c.volume, s.solid.volume, 1e-9 * s.solid.volume);
}

// A plate with three holes of different radii, made here with Gmsh OCC.
std::string plate_with_holes_step() {
  const fs::path path = fs::path(test::solid_fixture_dir()) / "plate_three_holes.step";
  if (fs::exists(path)) return path.string();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("plate_three_holes");
  const int plate = gmsh::model::occ::addBox(0, 0, 0, 10, 5, 0.8);
  gmsh::vectorpair tools;
  tools.push_back({3, gmsh::model::occ::addCylinder(2, 2.5, -1, 0, 0, 3, 1.0)});
  tools.push_back({3, gmsh::model::occ::addCylinder(5.5, 1.8, -1, 0, 0, 3, 0.6)});
  tools.push_back({3, gmsh::model::occ::addCylinder(8, 3, -1, 0, 0, 3, 1.2)});
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> map;
  gmsh::model::occ::cut({{3, plate}}, tools, out, map);
  gmsh::model::occ::synchronize();
  gmsh::write(path.string());
  gmsh::model::remove();
  return path.string();
}

TEST(SweepMesher, PlateWithThreeHoles) {
  Swept s = sweep_file(plate_with_holes_step(), 0.3);
  ASSERT_TRUE(s.rec.sweepable);
  EXPECT_NEAR(s.rec.sweep.height, 0.8, 1e-9);
  EXPECT_EQ(s.rec.sweep.linking_faces.size(), 7u);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.3);
  const double exact = (50 - M_PI * (1.0 + 0.36 + 1.44)) * 0.8;
  EXPECT_NEAR(s.solid.volume, exact, 1e-6 * exact);
  EXPECT_NEAR(c.volume, exact, 0.005 * exact);
  EXPECT_GT(c.min_sj, 0.2);
}

TEST(SweepRecognition, NotSweepableSaysWhy) {
  for (const std::string& path : {test::sphere_step(1), test::box_with_boss_step(), test::torus_step()}) {
    auto solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u);
    const auto rec = subdivide::recognise_sweep(solids[0]);
    EXPECT_FALSE(rec.sweepable) << path;
    EXPECT_FALSE(rec.reason.empty()) << path;
    EXPECT_EQ(rec.reason.find('\n'), std::string::npos);
  }
  // A cylinder sweeps along its axis (the lateral face contains it).
  auto cyl = read_solids(test::cylinder_step(1, 5));
  const auto rec = subdivide::recognise_sweep(cyl.at(0));
  ASSERT_TRUE(rec.sweepable) << rec.reason;
  EXPECT_NEAR(std::fabs(rec.sweep.direction.z), 1.0, 1e-9);
  EXPECT_NEAR(rec.sweep.height, 5.0, 1e-9);
}

TEST(SweepMesher, CylinderVolume) {
  Swept s = sweep_file(test::cylinder_step(1, 2), 0.2);
  ASSERT_TRUE(s.rec.sweepable);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.2);
  EXPECT_NEAR(c.volume, 2 * M_PI, 0.005 * 2 * M_PI);
  EXPECT_EQ(s.stats.layers, 10);
}

// A source face bounded by a B-spline (a polyline edge, no arc): its chords get intervals from the
// same area budget as arcs, and the prism's volume holds (it was 1% short with the size alone).
TEST(SweepMesher, SplineProfileKeepsTheVolume) {
  Swept s = sweep_file(test::spline_prism_step(1), 0.5);
  ASSERT_TRUE(s.rec.sweepable);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 0.5);
  EXPECT_NEAR(c.volume, s.solid.volume, 0.005 * s.solid.volume);
}

// Rotational sweeps: a pipe bend and a revolved L section are turned about the z axis; the hex
// mesh meets the torus and ring faces (check_hex_mesh: nodes on their faces) and holds the
// exact volume to the chord error.
TEST(SweepMesher, PipeBendIsARotationalSweep) {
  Swept s = sweep_file(test::bent_pipe_step(5, 1, 0.8, 90), 0.25);
  ASSERT_TRUE(s.rec.sweepable);
  const subdivide::SweepSpec& sw = s.rec.sweep;
  EXPECT_TRUE(sw.rotational);
  EXPECT_NEAR(sw.angle, M_PI / 2, 1e-9);
  EXPECT_NEAR(std::fabs(sw.axis.z), 1, 1e-9);
  EXPECT_NEAR(std::hypot(sw.axis_point.x, sw.axis_point.y), 0, 1e-9);
  EXPECT_NEAR(sw.height, M_PI / 2 * 5, 1e-6);  // the arc through the annulus' centre
  EXPECT_EQ(sw.linking_faces.size(), 2u);
  EXPECT_EQ(s.stats.layers, static_cast<int>(std::lround(sw.height / 0.25)));
  // (Distances to the trimmed faces are checked at 1% of 1, not of the size: the reader's
  // closest point near a face's edge follows its triangulation's chords, whose sagitta on these
  // radii exceeds 1% of the size; the normal offsets are checked exactly.)
  const Checked c = check_hex_mesh(s.solid, s.mesh, 1.0);
  const double exact = M_PI / 2 * 5 * M_PI * (1 - 0.64);
  EXPECT_NEAR(c.volume, exact, 0.005 * exact);
  EXPECT_NEAR(c.volume, s.solid.volume, 0.005 * s.solid.volume);
  // Every node at its distance from the core circle: between the tube's radii.
  for (const Vec3& p : s.mesh.nodes) {
    const double rho = std::hypot(std::hypot(p.x, p.y) - 5, p.z);
    EXPECT_GT(rho, 0.8 - 1e-9);
    EXPECT_LT(rho, 1 + 1e-9);
  }
  // The other way round: the same mesh from the target end.
  SweepMeshOptions o;
  o.size = 0.25;
  const Mesh back = sweep_mesh(s.solid, subdivide::reversed_sweep(s.solid, sw), o);
  const Checked cb = check_hex_mesh(s.solid, back, 1.0);
  EXPECT_NEAR(cb.volume, c.volume, 1e-9 * c.volume);
  EXPECT_EQ(back.num_cells(), s.mesh.num_cells());
}

// A bend meshed coarse (size 1 on a bend of radius 5): from the size alone it would get 8 layers
// of 11.25 degrees, whose straight-edged hexes hold sin(theta) / theta of its volume (0.64% short
// with the section's chords on top). The layers come from the bend's volume budget instead:
// min_sweep_layers, 29 for 90 degrees at 0.0005; a looser budget gives fewer, fixed layers stay.
TEST(SweepMesher, CoarseBendGetsTheLayersItsVolumeNeeds) {
  Swept s = sweep_file(test::bent_pipe_step(5, 1, 0.8, 90), 1.0);
  ASSERT_TRUE(s.rec.sweepable);
  const subdivide::SweepSpec& sw = s.rec.sweep;
  ASSERT_TRUE(sw.rotational);
  EXPECT_EQ(std::lround(sw.height / 1.0), 8);
  EXPECT_EQ(min_sweep_layers(sw, 0.001), 21);
  EXPECT_EQ(min_sweep_layers(sw, SweepMeshOptions{}.bend_volume_budget), 29);  // 0.0005
  EXPECT_EQ(s.stats.layers, 29);
  const double exact = M_PI / 2 * 5 * M_PI * (1 - 0.64);
  const Checked c = check_hex_mesh(s.solid, s.mesh, 1.0);
  EXPECT_NEAR(c.volume, exact, 0.0045 * exact);
  EXPECT_NEAR(c.volume, s.solid.volume, 0.0045 * s.solid.volume);
  SweepMeshOptions o;
  o.size = 1.0;
  o.bend_volume_budget = 0.01;  // 6.6 layers: then the size's 8
  SweepMeshStats st;
  sweep_mesh(s.solid, sw, o, &st);
  EXPECT_EQ(st.layers, 8);
  o.layers = 5;  // fixed: taken as asked
  sweep_mesh(s.solid, sw, o, &st);
  EXPECT_EQ(st.layers, 5);
  o.layers = 0;
  o.bend_volume_budget = 0;
  EXPECT_THROW(sweep_mesh(s.solid, sw, o), InvalidArgument);
  // Translational sweeps need no more than one layer.
  subdivide::SweepSpec straight = sw;
  straight.rotational = false;
  EXPECT_EQ(min_sweep_layers(straight, 0.001), 1);
}

TEST(SweepMesher, RevolvedSectionWithPlanarRings) {
  for (double degrees : {120.0, 270.0}) {
    SCOPED_TRACE(degrees);
    Swept s = sweep_file(test::revolved_l_step(degrees), 0.2);
    ASSERT_TRUE(s.rec.sweepable);
    EXPECT_TRUE(s.rec.sweep.rotational);
    EXPECT_NEAR(s.rec.sweep.angle, degrees * M_PI / 180, 1e-9);
    const Checked c = check_hex_mesh(s.solid, s.mesh, 1.0);  // as above
    // Pappus: the L's area (1 + 0.75) times the path of its centroid.
    const double area = 2 * 0.5 + 0.5 * 1.5;
    const double xc = (1.0 * 3 + 0.75 * 2.25) / area;
    const double exact = area * xc * degrees * M_PI / 180;
    EXPECT_NEAR(c.volume, exact, 0.005 * exact);
  }
}

TEST(SweepRecognition, BentPipeWithAFlatSideIsNoRotation) {
  // A bend whose outer wall is cut flat by a plane x = const: no surface of revolution about the
  // axis (a plane z = const is one, and is meshed).
  const std::string path = test::flattened_bent_pipe_step();
  auto solids = read_solids(path);
  ASSERT_EQ(solids.size(), 1u);
  const subdivide::SweepRecognition rec = subdivide::recognise_sweep(solids[0]);
  EXPECT_FALSE(rec.sweepable);
  EXPECT_FALSE(rec.reason.empty());
  EXPECT_EQ(rec.reason.find('\n'), std::string::npos);
}

// Quads given for the source face (a neighbour's) are swept as they are: the source facets of the
// mesh are exactly those quads, not the quad mesher's.
TEST(SweepMesher, GivenSourceQuadsAreSweptAsTheyAre) {
  Swept s = sweep_file(test::box_step(4, 3, 1), 0.25);
  ASSERT_TRUE(s.rec.sweepable);
  const subdivide::SweepSpec& sw = s.rec.sweep;
  // A 5 x 3 grid of the source face z = 0 (the quad mesher makes 16 x 12 at this size), with one
  // row of nodes moved off the uniform spacing.
  SweepMeshOptions o;
  o.size = 0.25;
  std::vector<std::array<Vec3, 4>> given;
  auto x_at = [](int i) { return i == 2 ? 1.3 : 0.8 * i; };
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j)
      given.push_back({Vec3{x_at(i), 1.0 * j, 0}, Vec3{x_at(i + 1), 1.0 * j, 0}, Vec3{x_at(i + 1), 1.0 * j + 1, 0},
                       Vec3{x_at(i), 1.0 * j + 1, 0}});
  ASSERT_NEAR(std::fabs(sw.direction.z), 1, 1e-12);
  o.source_quads[sw.source_face] = given;
  const Mesh m = sweep_mesh(s.solid, sw, o);
  const Checked c = check_hex_mesh(s.solid, m, 0.25);
  EXPECT_NEAR(c.volume, 12.0, 1e-9);
  EXPECT_EQ(m.num_cells(), 15u * 4u);  // 4 layers of the 15 given quads
  std::size_t on_source = 0;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    if (m.facet_entity[f] != sw.source_face) continue;
    ++on_source;
    Vec3 lo{1e9, 1e9, 1e9};
    for (int v : m.facet(f)) lo = {std::min(lo.x, m.nodes[v].x), std::min(lo.y, m.nodes[v].y), std::min(lo.z, m.nodes[v].z)};
    bool found = false;  // its lowest corner is a given quad's
    for (const auto& q : given) found = found || dist(q[0], lo) < 1e-12;
    EXPECT_TRUE(found);
  }
  EXPECT_EQ(on_source, 15u);
}

TEST(SweepMesher, BadArguments) {
  subdivide::SweepSpec spec;
  spec.height = 1;
  SweepMeshOptions o;
  o.size = 0;
  auto solids = read_solids(test::box_step());
  EXPECT_THROW(sweep_mesh(solids.at(0), spec, o), InvalidArgument);
}

}  // namespace
}  // namespace medmesh::meshing
