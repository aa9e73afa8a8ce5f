// Checks and orientation of a closed triangulated surface (the boundary of a solid): every edge
// in exactly two triangles, a single fan of triangles around every vertex, consistent
// orientation, and outward normals (each shell oriented so that the material is on its inner
// side: outer shells have positive signed volume, cavity shells negative).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/vec.hpp"

namespace medmesh {

/// Signed volume enclosed by the triangles (divergence theorem): positive when they are
/// oriented counter-clockwise seen from outside.
double signed_volume(const std::vector<Vec3>& nodes, const std::vector<std::array<int, 3>>& triangles);

/// Makes `triangles` a consistently and outward-oriented closed 2-manifold, flipping triangles
/// as needed. Returns "" on success, otherwise a short description of the first problem found
/// ("open: edge (x, y, z)-(x, y, z) is in only one triangle", "non-manifold: ...",
/// "non-orientable", "a triangle has a repeated or degenerate vertex") and leaves the
/// orientation unspecified.
/// \pre every index is a valid index of `nodes`; coincident nodes are merged already.
std::string orient_closed_surface(const std::vector<Vec3>& nodes, std::vector<std::array<int, 3>>& triangles);

}  // namespace medmesh
