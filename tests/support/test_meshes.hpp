// Small meshes shared by the mesh tests.
#pragma once
#include <array>
#include <cmath>

#include "meshing/mesh.hpp"

namespace medmesh::testing {

/// One hex (kernel 0), a prism on its x = 1 face (kernel 0), a pyramid on its top (kernel 1) and a
/// tet on the pyramid's y = 0 side (kernel 1); cells only, no facets.
inline meshing::Mesh mixed3d_cells() {
  using meshing::CellType;
  meshing::Mesh m;
  m.dimension = 3;
  for (Vec3 p : {Vec3{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},
                 {2, 0, 0}, {2, 1, 0}, {0.5, 0.5, 1 + std::sqrt(0.5)}, {0.5, -0.5, 1.3}})
    m.add_node(p);
  const std::array<int, 8> hex{0, 1, 2, 3, 4, 5, 6, 7};
  const std::array<int, 6> prism{1, 5, 8, 2, 6, 9};
  const std::array<int, 5> pyr{4, 5, 6, 7, 10};
  const std::array<int, 4> tet{4, 5, 10, 11};
  m.add_cell(CellType::Hex8, hex, 0);
  m.add_cell(CellType::Prism6, prism, 0);
  m.add_cell(CellType::Pyramid5, pyr, 1);
  m.add_cell(CellType::Tet4, tet, 1);
  return m;
}

}  // namespace medmesh::testing
