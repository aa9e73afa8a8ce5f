// Meshers and mesh output (mesh data structure, interval assignment, mapped/TFI, sweep, TetGen
// adapter, assembly, quality, writers). Depends on subdivide and core.
// Issue 3 brings the mesh data structure and writers here; for now the target fixes the layering.
#pragma once
#include <string_view>

namespace medmesh::meshing {
/// Name of this library layer (used by the CLI's --version).
std::string_view layer_name();
}  // namespace medmesh::meshing
