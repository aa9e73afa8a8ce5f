// Solids built in memory with exact plane geometry, for tests that must not depend on a CAD
// reader: an axis-aligned box with ids like Gmsh's for occ.addBox (faces 1..6: x-, x+, y-, y+,
// z-, z+), a triangulated boundary and an exact SurfaceGeometry.
#pragma once
#include "geometry/solid.hpp"

namespace medmesh::test {

/// Box [0, lx] x [0, ly] x [0, lz]; every face triangulated by an n x n grid (2 n^2 triangles).
SolidPtr make_box_solid(double lx, double ly, double lz, int n = 4);

}  // namespace medmesh::test

namespace medmesh::test {

/// Cylinder of radius r from z = 0 to z = h on the z axis: faces 1 lateral, 2 bottom (z = 0),
/// 3 top (z = h), exact geometry; boundary triangulated with n segments around.
SolidPtr make_cylinder_solid(double r, double h, int n = 48);

/// Sphere of radius r centred at the origin: one face (id 1), exact geometry.
SolidPtr make_sphere_solid(double r, int n = 48);

/// Torus around the z axis, core circle of radius big_r, tube radius small_r: one face (id 1).
SolidPtr make_torus_solid(double big_r, double small_r, int n = 64);

}  // namespace medmesh::test
