// Applications on the medial object (kernel subdivision, extruded-region isolation, shelling,
// detail suppression, dimensional reduction). Depends on the core library only.
// Issue 3 brings the 2D kernel subdivision here; for now the target exists to fix the layering.
#pragma once
#include <string_view>

namespace medmesh::subdivide {
/// Name of this library layer (used by the CLI's --version).
std::string_view layer_name();
}  // namespace medmesh::subdivide
