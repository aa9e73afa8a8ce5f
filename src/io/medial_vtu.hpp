// The medial surface as a VTK XML UnstructuredGrid (.vtu, ASCII), for ParaView and meshio
// (issue 4, item 6). VTK file format documentation, "XML File Formats".
//
// Points: the nodes of every medial face, then the polyline nodes of every medial edge (shared
// nodes are repeated: each medial entity is its own piece of the grid).
// Cells: the triangles of the medial faces (VTK_TRIANGLE), then one VTK_LINE per polyline
// segment of the medial edges.
// Point data: `radius` (Float64).
// Cell data (Int32): `medial_face` (face index; -1 on edge segments), `medial_edge` (edge index;
// -1 on triangles), `primary` (1 primary, 0 flap), and `solid` (the solid id; -1 without a solid).
#pragma once
#include <string>
#include <vector>

#include "medial/medial_object.hpp"

namespace medmesh {

/// The .vtu text of the medial objects (several solids of one file go into one grid, told apart
/// by the cell data `solid`). Coordinates and radii with 17 significant digits (round trip).
/// \throw InvalidArgument for a triangle or edge index out of range.
std::string medial_to_vtu(const std::vector<const MedialObject*>& mos);

/// Writes medial_to_vtu(mos) to `path` atomically (write_file_atomic).
/// \throw InputError if the file cannot be written; what medial_to_vtu throws.
void write_medial_vtu(const std::string& path, const std::vector<const MedialObject*>& mos);

}  // namespace medmesh
