// Shared by the two Gmsh backends that size boundary triangulations by curvature (the solid reader,
// src/io/cad_solid_gmsh.cpp, and the kernels' surface mesher, meshing/gmsh_surface_module.cpp): the
// volume budget's chords for the current Gmsh model, and the sizes at its points. Each backend finds
// the faces' radii its own way. Internal to those two files (it includes gmsh.h).
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <gmsh.h>

#include "geometry/curvature_size.hpp"

namespace medmesh::gmsh_io {

/// volume_chord_lengths for the current model: face `tags[i]` is `faces[i]`; every volume keeps its
/// own volume within `volume_tolerance` (a small kernel next to a big one, each solid of a file).
/// Where Gmsh cannot tell a volume's faces or mass, no chord bound (infinite chords: the per-circle
/// sizes alone, as before the budget).
inline std::vector<double> model_volume_chords(const std::vector<int>& tags, const std::vector<CurvedFace>& faces,
                                               double volume_tolerance) try {
  std::map<int, int> index_of;
  for (std::size_t i = 0; i < tags.size(); ++i) index_of[tags[i]] = static_cast<int>(i);
  gmsh::vectorpair volumes;
  gmsh::model::getEntities(volumes, 3);
  std::vector<std::vector<int>> volume_faces;
  std::vector<double> volume;
  for (const auto& [dim, v] : volumes) {
    std::vector<int> up, down;
    gmsh::model::getAdjacencies(3, v, up, down);
    volume_faces.emplace_back();
    for (int f : down)
      if (auto it = index_of.find(f); it != index_of.end()) volume_faces.back().push_back(it->second);
    double m = 0;
    gmsh::model::occ::getMass(3, v, m);
    volume.push_back(std::fabs(m));
  }
  return volume_chord_lengths(faces, volume_faces, volume, volume_tolerance);
} catch (...) {
  return std::vector<double>(faces.size(), INFINITY);
}

/// Mesh sizes at the model's points: the smallest of `face_size` over the faces of the curves at
/// each point, at most `size_max` (used with Mesh.MeshSizeFromPoints).
inline void set_point_sizes_from_faces(const std::map<int, double>& face_size, double size_max) {
  gmsh::vectorpair points;
  gmsh::model::getEntities(points, 0);
  for (const auto& [dim, p] : points) {
    double size = size_max;
    std::vector<int> curves, down;
    gmsh::model::getAdjacencies(0, p, curves, down);
    for (int c : curves) {
      std::vector<int> fs, d2;
      gmsh::model::getAdjacencies(1, c, fs, d2);
      for (int f : fs)
        if (auto it = face_size.find(f); it != face_size.end()) size = std::min(size, it->second);
    }
    gmsh::model::mesh::setSize({{0, p}}, size);
  }
}

}  // namespace medmesh::gmsh_io
