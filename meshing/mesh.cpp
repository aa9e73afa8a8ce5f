#include "meshing/mesh.hpp"

#include "subdivide/subdivide.hpp"

namespace medmesh::meshing {
std::string_view layer_name() { return "meshing"; }
}  // namespace medmesh::meshing
