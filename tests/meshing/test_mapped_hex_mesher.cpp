// Mapped-hex recognition and meshing (transfinite interpolation on logical cubes) on CAD solids made
// here with Gmsh OCC: a box (exact: every hex a cuboid, scaled Jacobian 1), a frustum of a square
// pyramid (not a translational sweep), a block with a cylindrical top, and solids that are not
// logical cubes. Every mesh must satisfy the all-hex invariants of support/hex_mesh_checks.hpp and
// have the CAD volume within 0.5%.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "meshing/mapped_hex_mesher.hpp"
#include "meshing/quality.hpp"
#include "subdivide/mapped_recognition.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "support/hex_mesh_checks.hpp"
#include "support/test_solids.hpp"

namespace medmesh::meshing {
namespace {

namespace fs = std::filesystem;
using testing::check_hex_mesh;
using testing::Checked;

// A solid made by `build` (Gmsh OCC calls), written once per process as NAME.brep.
template <class Build>
std::string occ_solid(const std::string& name, Build build) {
  const fs::path path = fs::path(test::solid_fixture_dir()) / (name + ".brep");
  if (fs::exists(path)) return path.string();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add(name);
  build();
  gmsh::model::occ::synchronize();
  gmsh::write(path.string());
  gmsh::model::remove();
  return path.string();
}

// Frustum of a square pyramid: a 2 x 2 base at z = 0, a 1 x 1 top at z = 1.5 (volume 3.5).
std::string frustum_brep() {
  return occ_solid("frustum", [] {
    auto square = [](double h, double z) {
      std::vector<int> p, l;
      for (auto [x, y] : {std::pair{-h, -h}, {h, -h}, {h, h}, {-h, h}}) p.push_back(gmsh::model::occ::addPoint(x, y, z));
      for (int i = 0; i < 4; ++i) l.push_back(gmsh::model::occ::addLine(p[i], p[(i + 1) % 4]));
      return gmsh::model::occ::addCurveLoop(l);
    };
    const int a = square(1.0, 0), b = square(0.5, 1.5);
    gmsh::vectorpair out;
    gmsh::model::occ::addThruSections({a, b}, out, -1, true, true);
  });
}

// A block [0, 3] x [0, 2] with a curved top: a loft (ruled) from the profile at y = 0, whose top is a
// spline from z = 0.7 at the sides up to 0.9 in the middle, to the profile at y = 2 rising to 1.1.
// Not a translational sweep; its top face is a B-spline surface.
std::string curved_top_brep() {
  return occ_solid("curved_top_block", [] {
    auto profile = [](double y, double mid) {
      using gmsh::model::occ::addPoint;
      const int p0 = addPoint(0, y, 0), p1 = addPoint(3, y, 0), p2 = addPoint(3, y, 0.7),
                pm = addPoint(1.5, y, mid), p3 = addPoint(0, y, 0.7);
      return gmsh::model::occ::addCurveLoop(
          {gmsh::model::occ::addLine(p0, p1), gmsh::model::occ::addLine(p1, p2),
           gmsh::model::occ::addSpline({p2, pm, p3}), gmsh::model::occ::addLine(p3, p0)});
    };
    gmsh::vectorpair out;
    gmsh::model::occ::addThruSections({profile(0, 0.9), profile(2, 1.1)}, out, -1, true, true);
  });
}

struct Mapped {
  Solid solid;
  subdivide::MappedRecognition rec;
  Mesh mesh;
  MappedHexStats stats;
};

Mapped map_file(const std::string& path, double size) {
  auto solids = read_solids(path);
  EXPECT_EQ(solids.size(), 1u);
  Mapped m{solids.at(0), {}, {}, {}};
  m.rec = subdivide::recognise_mapped(m.solid);
  EXPECT_TRUE(m.rec.mappable) << path << ": " << m.rec.reason;
  if (!m.rec.mappable) return m;
  // The six sides are six distinct faces of the solid; the corners are its eight vertices.
  const std::set<int> faces(m.rec.spec.faces.begin(), m.rec.spec.faces.end());
  EXPECT_EQ(faces.size(), 6u);
  for (int f : faces) EXPECT_GE(m.solid.face_index(f), 0);
  const std::set<int> corners(m.rec.spec.corners.begin(), m.rec.spec.corners.end());
  EXPECT_EQ(corners.size(), 8u);
  MappedHexOptions o;
  o.size = size;
  m.mesh = mapped_hex_mesh(m.solid, m.rec.spec, o, &m.stats);
  return m;
}

TEST(MappedHexMesher, BoxIsExact) {
  Mapped m = map_file(test::box_step(2, 1, 1), 0.25);
  ASSERT_TRUE(m.rec.mappable);
  EXPECT_NEAR(m.rec.spec.worst_corner_deviation_degrees, 0, 1e-6);
  // 8 x 4 x 4 in some order of the logical axes.
  std::multiset<int> n(m.stats.intervals.begin(), m.stats.intervals.end());
  EXPECT_EQ(n, (std::multiset<int>{4, 4, 8}));
  EXPECT_EQ(m.mesh.num_cells(), 128u);
  EXPECT_EQ(m.mesh.num_facets(), 2u * (32 + 32 + 16));
  const Checked c = check_hex_mesh(m.solid, m.mesh, 0.25);
  EXPECT_NEAR(c.volume, 2.0, 1e-9);
  EXPECT_NEAR(c.min_sj, 1.0, 1e-9);
}

TEST(MappedHexMesher, FrustumIsMappedNotSwept) {
  const std::string path = frustum_brep();
  Mapped m = map_file(path, 0.2);
  ASSERT_TRUE(m.rec.mappable);
  EXPECT_FALSE(subdivide::recognise_sweep(m.solid).sweepable);
  // Side faces lean in by atan(0.5 / 1.5): the dihedral with the base is 71.6 degrees.
  EXPECT_NEAR(m.rec.spec.worst_corner_deviation_degrees, 90 - std::atan2(1.5, 0.5) * 180 / M_PI, 0.5);
  const Checked c = check_hex_mesh(m.solid, m.mesh, 0.2);
  EXPECT_NEAR(c.volume, 3.5, 1e-9 * 3.5);  // planar faces: trilinear hexes fill the frustum exactly
  EXPECT_GT(c.min_sj, 0.8);
}

TEST(MappedHexMesher, CurvedTopBlock) {
  Mapped m = map_file(curved_top_brep(), 0.2);
  ASSERT_TRUE(m.rec.mappable);
  const Checked c = check_hex_mesh(m.solid, m.mesh, 0.2);
  EXPECT_NEAR(c.volume, m.solid.volume, 5e-3 * m.solid.volume);
  EXPECT_GT(c.min_sj, 0.8);
}

// A half tube (radii 13 and 15, length 100) at size 7: its arcs get 7 intervals from the size,
// whose chords cut 4.6% of the volume off; the volume tolerance refines that direction alone until
// the hexes keep the volume within it (the STL of the part, whose facet patches make it a logical
// cube, was meshed so by `mesh`).
std::string half_tube_brep() {
  return occ_solid("half_tube", [] {
    using namespace gmsh::model::occ;
    gmsh::vectorpair tube, half;
    std::vector<std::vector<std::pair<int, int>>> map;
    cut({{3, addCylinder(0, 0, 0, 100, 0, 0, 15)}}, {{3, addCylinder(-1, 0, 0, 102, 0, 0, 13)}}, tube, map);
    cut(tube, {{3, addBox(-1, -20, 0, 102, 40, 20)}}, half, map);
  });
}

TEST(MappedHexMesher, CurvedDirectionIsRefinedToTheVolume) {
  auto solids = read_solids(half_tube_brep());
  ASSERT_EQ(solids.size(), 1u);
  const Solid& s = solids[0];
  const auto rec = subdivide::recognise_mapped(s);
  ASSERT_TRUE(rec.mappable) << rec.reason;
  EXPECT_NEAR(s.volume, 0.5 * M_PI * (225 - 169) * 100, 1e-6 * s.volume);
  MappedHexOptions o;
  o.size = 7;
  o.volume_tolerance = 0;  // the counts from the size alone
  MappedHexStats coarse, fine;
  auto volume = [](const Mesh& m) {
    double v = 0;
    for (std::size_t c = 0; c < m.num_cells(); ++c) v += signed_cell_volume(m, c);
    return v;
  };
  const double v0 = volume(mapped_hex_mesh(s, rec.spec, o, &coarse));
  o.volume_tolerance = 0.0025;
  const Mesh m1 = mapped_hex_mesh(s, rec.spec, o, &fine);
  EXPECT_LT(v0, (1 - 0.02) * s.volume);  // the old counts: more than 2% short
  EXPECT_NEAR(volume(m1), s.volume, 0.0025 * s.volume);
  // Only the direction along the arcs has more intervals.
  int changed = 0;
  for (int d = 0; d < 3; ++d) {
    if (fine.intervals[d] != coarse.intervals[d]) {
      ++changed;
      EXPECT_GT(fine.intervals[d], 2 * coarse.intervals[d]);
    }
  }
  EXPECT_EQ(changed, 1);
  EXPECT_EQ(m1.num_cells(), static_cast<std::size_t>(fine.intervals[0] * fine.intervals[1] * fine.intervals[2]));
  EXPECT_GT(fine.min_scaled_jacobian, 0.9);
  // Boundary nodes on their faces' surfaces (normal offset, as check_hex_mesh measures it): within
  // 1e-3 of the radius, not check_hex_mesh's 1e-6 of the diagonal, since the arcs' nodes are
  // interpolated between the points of the edges' polylines, which are now sparser than they are.
  double worst = 0;
  for (std::size_t f = 0; f < m1.num_facets(); ++f)
    for (int v : m1.facet(f)) {
      const SurfacePoint q = s.geometry->closest_point(m1.facet_entity[f], m1.nodes[v]);
      worst = std::max(worst, std::fabs(dot(m1.nodes[v] - q.point, q.normal)));
    }
  EXPECT_LT(worst, 1e-3 * 15);
  RecordProperty("volume_error", std::to_string(v0 / s.volume - 1) + " -> " + std::to_string(volume(m1) / s.volume - 1));
  RecordProperty("worst_node_offset", std::to_string(worst));
  o.volume_tolerance = -1;
  EXPECT_THROW(mapped_hex_mesh(s, rec.spec, o), InvalidArgument);
}

TEST(MappedHexMesher, FixedIntervals) {
  auto solids = read_solids(frustum_brep());
  const auto rec = subdivide::recognise_mapped(solids.at(0));
  ASSERT_TRUE(rec.mappable);
  MappedHexOptions o;
  o.intervals = {3, 5, 2};
  MappedHexStats st;
  const Mesh m = mapped_hex_mesh(solids[0], rec.spec, o, &st);
  EXPECT_EQ(st.intervals, (std::array<int, 3>{3, 5, 2}));
  EXPECT_EQ(m.num_cells(), 30u);
  o.size = 0;
  EXPECT_THROW(mapped_hex_mesh(solids[0], rec.spec, o), InvalidArgument);
}

TEST(MappedHexMesher, GivenEdgeNodesAreKept) {
  // Nodes graded along one edge (as a neighbouring kernel might have them) are used as they are,
  // set the count of their direction, and the mesh stays valid; a second edge of the same direction
  // with another count is refused.
  auto solids = read_solids(test::box_step(2, 1, 1));
  const Solid& s = solids.at(0);
  const auto rec = subdivide::recognise_mapped(s);
  ASSERT_TRUE(rec.mappable);
  const int e0 = rec.spec.edges[0];
  const SolidEdge& edge = s.edges[static_cast<std::size_t>(s.edge_index(e0))];
  const Vec3 a = s.vertices[static_cast<std::size_t>(s.vertex_index(edge.v0))].point;
  const Vec3 b = s.vertices[static_cast<std::size_t>(s.vertex_index(edge.v1))].point;
  std::vector<Vec3> pts;
  for (double t : {0.0, 0.1, 0.25, 0.45, 0.7, 1.0}) pts.push_back(a * (1 - t) + b * t);
  MappedHexOptions o;
  o.size = 0.25;
  o.edge_nodes[e0] = pts;
  MappedHexStats st;
  const Mesh m = mapped_hex_mesh(s, rec.spec, o, &st);
  EXPECT_EQ(st.intervals[0], 5);
  for (const Vec3& p : pts) {
    double best = INFINITY;
    for (const Vec3& q : m.nodes) best = std::min(best, dist(p, q));
    EXPECT_LT(best, 1e-12);
  }
  const Checked c = check_hex_mesh(s, m, 0.25);
  EXPECT_NEAR(c.volume, 2.0, 1e-9);
  const int e1 = rec.spec.edges[1];
  const SolidEdge& other = s.edges[static_cast<std::size_t>(s.edge_index(e1))];
  const Vec3 c0 = s.vertices[static_cast<std::size_t>(s.vertex_index(other.v0))].point;
  const Vec3 c1 = s.vertices[static_cast<std::size_t>(s.vertex_index(other.v1))].point;
  o.edge_nodes[e1] = {c0, (c0 + c1) * 0.5, c1};
  EXPECT_THROW(mapped_hex_mesh(s, rec.spec, o), InputError);
}

TEST(MappedRecognition, RejectsWhatIsNotALogicalCube) {
  for (const std::string& path : {test::cylinder_step(), test::l_bracket_step(), test::plate_with_hole_step()}) {
    auto solids = read_solids(path);
    const auto rec = subdivide::recognise_mapped(solids.at(0));
    EXPECT_FALSE(rec.mappable) << path;
    EXPECT_NE(rec.reason.find("not a logical cube"), std::string::npos) << path << ": " << rec.reason;
  }
}

TEST(MappedRecognition, RejectsSharpWedges) {
  // A wedge-like hexahedron: a cube topology whose top face is pinched to a 20-degree edge angle.
  const std::string path = occ_solid("sharp_block", [] {
    std::vector<int> p;
    for (auto [x, y, z] : {std::tuple{0.0, 0.0, 0.0}, {4.0, 0.0, 0.0}, {4.0, 1.0, 0.0}, {0.0, 1.0, 0.0},
                           {0.0, 0.0, 0.35}, {4.0, 0.0, 0.35}, {4.0, 1.0, 1.5}, {0.0, 1.0, 1.5}})
      p.push_back(gmsh::model::occ::addPoint(x, y, z));
    auto loop = [&](int a, int b, int c, int d) {
      return gmsh::model::occ::addCurveLoop({gmsh::model::occ::addLine(p[a], p[b]), gmsh::model::occ::addLine(p[b], p[c]),
                                             gmsh::model::occ::addLine(p[c], p[d]), gmsh::model::occ::addLine(p[d], p[a])});
    };
    // Bottom rectangle and a sloped top, joined by ThruSections (ruled): a logical cube.
    gmsh::vectorpair out;
    gmsh::model::occ::addThruSections({loop(0, 1, 5, 4), loop(3, 2, 6, 7)}, out, -1, true, true);
  });
  auto solids = read_solids(path);
  const auto rec = subdivide::recognise_mapped(solids.at(0));
  EXPECT_FALSE(rec.mappable);
  EXPECT_NE(rec.reason.find("from a right angle"), std::string::npos) << rec.reason;
}

}  // namespace
}  // namespace medmesh::meshing
