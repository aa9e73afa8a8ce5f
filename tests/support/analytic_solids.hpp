// Solids built in memory with exact plane geometry, for tests that must not depend on a CAD
// reader: an axis-aligned box with ids like Gmsh's for occ.addBox (faces 1..6: x-, x+, y-, y+,
// z-, z+), a triangulated boundary and an exact SurfaceGeometry.
#pragma once
#include "geometry/solid.hpp"

namespace medmesh::test {

/// Box [0, lx] x [0, ly] x [0, lz]; every face triangulated by an n x n grid (2 n^2 triangles).
SolidPtr make_box_solid(double lx, double ly, double lz, int n = 4);

}  // namespace medmesh::test
