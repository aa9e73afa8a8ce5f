// STL solids (binary and ASCII): coincident vertices merged, the surface checked closed and
// manifold and oriented outward, split into object faces by a feature angle (issue 4, item 1).
#pragma once
#include <string>
#include <vector>

#include "geometry/solid.hpp"
#include "io/solid_reader.hpp"

namespace medmesh {

/// Triangles of an STL file (binary or ASCII, detected from the contents), unmerged: three
/// corners per triangle. \throw InputError for a missing, empty, truncated or garbage file.
std::vector<std::array<Vec3, 3>> read_stl_triangles(const std::string& path);

/// The solid of an STL file: object faces are the patches of triangles connected across edges
/// whose normals differ by less than options.feature_angle (ids from 1, largest patch first is
/// not guaranteed: ids follow the first triangle of each patch in file order); object edges are
/// the chains of patch-boundary edges between the same two patches, split at object vertices
/// (points where three or more patches meet, or chain ends). The geometry is the triangles.
/// \throw InputError for the problems of read_stl_triangles, an open or non-manifold surface, or
///        a non-positive volume.
Solid read_stl_solid(const std::string& path, const SolidReadOptions& options = {});

}  // namespace medmesh
