// The mapped (transfinite interpolation) hex mesher on CAD logical cubes: exact counts and volume
// on a box, a curved-top block within 0.5% of OpenCASCADE's volume, facets on their faces, and
// solids that are not logical cubes rejected with the reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "meshing/mapped_mesher.hpp"
#include "meshing/mesh_assembly_check.hpp"
#include "meshing/quality.hpp"
#include "support/test_solids.hpp"

namespace medmesh::meshing {
namespace {

double mesh_volume(const Mesh& m) {
  double v = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c) v += signed_cell_volume(m, c);
  return v;
}

TEST(MappedMesher, BoxExactCountsAndVolume) {
  const std::vector<Solid> s = read_solids(test::box_step(4, 3, 1));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(logical_cube_problem(s[0]).empty());
  MappedMeshOptions o;
  o.size = 0.5;
  o.kernel = 2;
  const Mesh m = mapped_mesh(s[0], o);
  EXPECT_EQ(m.num_cells(), 8u * 6u * 2u);
  EXPECT_EQ(m.nodes.size(), 9u * 7u * 3u);
  EXPECT_EQ(m.num_facets(), 2u * (8 * 6 + 6 * 2 + 8 * 2));
  EXPECT_NEAR(mesh_volume(m), 12.0, 1e-9);
  for (int k : m.cell_kernel) EXPECT_EQ(k, 2);
  const QualityReport q = quality_report(m);
  EXPECT_NEAR(q.min_scaled_jacobian, 1.0, 1e-9);
  EXPECT_TRUE(check_assembly(m, 1e-9).valid());
  std::set<int> faces;
  for (const SolidFace& f : s[0].faces) faces.insert(f.id);
  const std::vector<int> ents = m.facet_entities();
  EXPECT_EQ(std::set<int>(ents.begin(), ents.end()), faces);
  for (std::size_t f = 0; f < m.num_facets(); ++f)
    for (int v : m.facet(f))
      EXPECT_LT(s[0].geometry->closest_point(m.facet_entity[f], m.nodes[static_cast<std::size_t>(v)]).distance, 1e-9);
}

TEST(MappedMesher, GivenEdgeNodesAreUsedAndSetTheCount) {
  const std::vector<Solid> s = read_solids(test::box_step(4, 3, 1));
  // The edge along x at y = z = 0 with 5 unevenly spaced intervals.
  const SolidEdge* along_x = nullptr;
  for (const SolidEdge& e : s[0].edges) {
    const Vec3 a = s[0].vertices[static_cast<std::size_t>(s[0].vertex_index(e.v0))].point;
    const Vec3 b = s[0].vertices[static_cast<std::size_t>(s[0].vertex_index(e.v1))].point;
    if (std::fabs(a.y) + std::fabs(b.y) + std::fabs(a.z) + std::fabs(b.z) < 1e-12 && std::fabs(std::fabs(a.x - b.x) - 4) < 1e-12) along_x = &e;
  }
  ASSERT_TRUE(along_x);
  const Vec3 a = s[0].vertices[static_cast<std::size_t>(s[0].vertex_index(along_x->v0))].point;
  const Vec3 b = s[0].vertices[static_cast<std::size_t>(s[0].vertex_index(along_x->v1))].point;
  std::vector<Vec3> pts;
  for (double t : {0.0, 0.1, 0.3, 0.6, 0.8, 1.0}) pts.push_back(a + (b - a) * t);
  MappedMeshOptions o;
  o.size = 0.5;
  o.edge_nodes[along_x->id] = pts;
  const Mesh m = mapped_mesh(s[0], o);
  EXPECT_EQ(m.num_cells(), 5u * 6u * 2u);  // 5 along x (given), 6 along y, 2 along z
  for (const Vec3& p : pts) {
    double nearest = 1e300;
    for (const Vec3& q : m.nodes) nearest = std::min(nearest, dist(p, q));
    EXPECT_LT(nearest, 1e-12);
  }
  EXPECT_NEAR(mesh_volume(m), 12.0, 1e-9);
  EXPECT_TRUE(check_assembly(m, 1e-9).valid());
}

TEST(MappedMesher, CurvedTopBlock) {
  const std::string path = test::solid_fixture_dir() + "/mapped_curved_top.brep";
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::model::add("mapped-curved-top");
  const int box = gmsh::model::occ::addBox(0, 0, 0, 1, 1, 2);
  const int ball = gmsh::model::occ::addSphere(3, 3, -3, 5.5);  // pole and seam outside the box
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> map;
  gmsh::model::occ::intersect({{3, box}}, {{3, ball}}, out, map);
  gmsh::model::occ::synchronize();
  gmsh::write(path);
  gmsh::model::remove();
  const std::vector<Solid> s = read_solids(path);
  ASSERT_EQ(s.size(), 1u);
  ASSERT_TRUE(logical_cube_problem(s[0]).empty()) << logical_cube_problem(s[0]);
  MappedMeshOptions o;
  o.size = 0.1;
  const Mesh m = mapped_mesh(s[0], o);
  EXPECT_NEAR(mesh_volume(m), s[0].volume, 0.005 * s[0].volume);
  EXPECT_EQ(quality_report(m).non_positive, 0u);
  EXPECT_TRUE(check_assembly(m, 1e-9).valid());
  // Nodes of the facets on their faces: up to the reader's trimming (by its triangulation's chords,
  // edges of 0.02 diag), far below the element size.
  double worst = 0;
  for (std::size_t f = 0; f < m.num_facets(); ++f)
    for (int v : m.facet(f))
      worst = std::max(worst, s[0].geometry->closest_point(m.facet_entity[f], m.nodes[static_cast<std::size_t>(v)]).distance);
  EXPECT_LT(worst, 1e-3 * s[0].diagonal());
}

TEST(MappedMesher, NotALogicalCube) {
  for (const std::string& path : {test::cylinder_step(), test::plate_with_hole_step(), test::l_bracket_step()}) {
    const std::vector<Solid> s = read_solids(path);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_FALSE(logical_cube_problem(s[0]).empty()) << path;
    EXPECT_THROW(mapped_mesh(s[0], MappedMeshOptions{}), InputError) << path;
  }
  const std::vector<Solid> box = read_solids(test::box_step());
  MappedMeshOptions o;
  o.size = 0;
  EXPECT_THROW(mapped_mesh(box[0], o), InvalidArgument);
}

}  // namespace
}  // namespace medmesh::meshing
