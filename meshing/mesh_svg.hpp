// An SVG picture of a 2D mesh: elements filled by scaled Jacobian (red poor, white good),
// kernel borders and boundary edges drawn thicker.
#pragma once
#include <string>

#include "meshing/mesh.hpp"

namespace medmesh::meshing {

/// \pre mesh.dimension == 2.
std::string mesh_to_svg(const Mesh& mesh, int pixels = 1000);

}  // namespace medmesh::meshing
