// Invariants of an all-hex mesh of a CAD solid, shared by the sweep and mapped mesher tests: all
// hex, no inverted hex, conformal (every interior face shared by exactly two hexes), every boundary
// face of the cells given once as a boundary facet, tagged with the CAD face its nodes lie on, and
// oriented outwards; the hexes' volume equals the volume the facets enclose.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "geometry/solid.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/mesh.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing::testing {

// Signed volume enclosed by outward facets (quads split at their centroid into 4 triangles).
inline double enclosed_volume(const Mesh& m, const std::vector<std::vector<int>>& faces) {
  double v = 0;
  for (const auto& f : faces) {
    Vec3 c{};
    for (int i : f) c = c + m.nodes[i];
    c = c / static_cast<double>(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Vec3 a = m.nodes[f[i]], b = m.nodes[f[(i + 1) % f.size()]];
      v += dot(c, cross(a, b)) / 6.0;
    }
  }
  return v;
}

inline double hex_volume(const Mesh& m, std::size_t c) {
  const auto ids = m.cell(c);
  std::vector<std::vector<int>> faces;
  for (const LocalFacet& f : local_facets(m.cell_types[c])) {
    std::vector<int> g;
    for (int k = 0; k < f.n; ++k) g.push_back(ids[static_cast<std::size_t>(f.v[k])]);
    faces.push_back(g);
  }
  return enclosed_volume(m, faces);
}

struct Checked {
  double volume = 0;
  double min_sj = 0;
};

// Every invariant of a swept mesh of `solid`.
inline Checked check_hex_mesh(const Solid& solid, const Mesh& m, double size) {
  Checked out;
  EXPECT_EQ(m.dimension, 3);
  EXPECT_GT(m.num_cells(), 0u);
  double vol = 0;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    EXPECT_EQ(m.cell_types[c], CellType::Hex8);
    EXPECT_GE(m.cell_kernel[c], 0);
    vol += hex_volume(m, c);
  }
  out.volume = vol;
  const QualityReport q = quality_report(m);
  EXPECT_EQ(q.non_positive, 0u);
  EXPECT_TRUE(q.conformity.conforming());
  out.min_sj = q.min_scaled_jacobian;

  // Faces of the cells: used once (boundary) or twice (interior), never more.
  std::map<FacetKey, int> uses;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const auto ids = m.cell(c);
    for (const LocalFacet& f : local_facets(m.cell_types[c])) {
      std::array<int, 4> g{};
      for (int k = 0; k < f.n; ++k) g[static_cast<std::size_t>(k)] = ids[static_cast<std::size_t>(f.v[k])];
      ++uses[facet_key(std::span<const int>(g.data(), static_cast<std::size_t>(f.n)))];
    }
  }
  std::size_t boundary = 0;
  for (const auto& [k, n] : uses) {
    EXPECT_LE(n, 2);
    boundary += n == 1;
  }
  // Boundary facets: exactly the faces used once, each once, on their CAD face, outward.
  EXPECT_EQ(m.num_facets(), boundary);
  std::map<FacetKey, int> facet_seen;
  const double tol = 1e-6 * solid.diagonal();
  std::vector<std::vector<int>> bfaces;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    EXPECT_EQ(m.facet_types[f], CellType::Quad4);
    const auto ids = m.facet(f);
    const FacetKey k = facet_key(ids);
    EXPECT_EQ(uses[k], 1) << "facet " << f;
    EXPECT_EQ(++facet_seen[k], 1) << "facet " << f << " given twice";
    const int face = m.facet_entity[f];
    if (solid.face_index(face) < 0) {
      ADD_FAILURE() << "facet " << f << " tagged with unknown face " << face;
      continue;
    }
    Vec3 c{};
    for (int v : ids) {
      // On the face's surface (normal offset; the reader's trimmed-face closest point follows the
      // boundary polyline, so a node exactly on a circle edge may be a chord's sagitta away) and
      // near the trimmed face itself.
      const SurfacePoint np = solid.geometry->closest_point(face, m.nodes[v]);
      EXPECT_LT(std::fabs(dot(m.nodes[v] - np.point, np.normal)), tol) << "facet " << f << " face " << face;
      EXPECT_LT(np.distance, 0.01 * size) << "facet " << f << " face " << face;
      c = c + m.nodes[v];
    }
    // Outward: the facet normal agrees with the CAD face's outward normal at its centre.
    c = c / 4.0;
    const Vec3 n = cross(m.nodes[ids[1]] - m.nodes[ids[0]], m.nodes[ids[3]] - m.nodes[ids[0]]);
    const SurfacePoint sp = solid.geometry->closest_point(face, c);
    EXPECT_GT(dot(n, sp.normal), 0) << "facet " << f << " on face " << face << " points inwards";
    EXPECT_LT(sp.distance, 0.05 * size) << "facet " << f << " is off face " << face;
    bfaces.emplace_back(ids.begin(), ids.end());
  }
  EXPECT_NEAR(enclosed_volume(m, bfaces), vol, 1e-9 * vol);
  return out;
}

}  // namespace medmesh::meshing::testing
