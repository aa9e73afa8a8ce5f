#include "subdivide/subdivide.hpp"

namespace medmesh::subdivide {
std::string_view layer_name() { return "subdivide"; }
}  // namespace medmesh::subdivide
