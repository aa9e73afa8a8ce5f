#include "meshing/cell_topology.hpp"

#include <algorithm>

namespace medmesh::meshing {
namespace {

// Outward orientation for positively oriented cells (counter-clockwise quads/tris seen from +z;
// volumes with positive Jacobian in Gmsh order).
constexpr LocalFacet kTriEdges[] = {{2, {0, 1}}, {2, {1, 2}}, {2, {2, 0}}};
constexpr LocalFacet kQuadEdges[] = {{2, {0, 1}}, {2, {1, 2}}, {2, {2, 3}}, {2, {3, 0}}};
constexpr LocalFacet kTetFaces[] = {
    {3, {0, 2, 1}}, {3, {0, 1, 3}}, {3, {1, 2, 3}}, {3, {0, 3, 2}}};
constexpr LocalFacet kHexFaces[] = {
    {4, {0, 3, 2, 1}}, {4, {4, 5, 6, 7}}, {4, {0, 1, 5, 4}},
    {4, {1, 2, 6, 5}}, {4, {2, 3, 7, 6}}, {4, {3, 0, 4, 7}}};
constexpr LocalFacet kPrismFaces[] = {
    {3, {0, 2, 1}}, {3, {3, 4, 5}}, {4, {0, 1, 4, 3}}, {4, {1, 2, 5, 4}}, {4, {2, 0, 3, 5}}};
constexpr LocalFacet kPyramidFaces[] = {
    {4, {0, 3, 2, 1}}, {3, {0, 1, 4}}, {3, {1, 2, 4}}, {3, {2, 3, 4}}, {3, {3, 0, 4}}};

}  // namespace

std::span<const LocalFacet> local_facets(CellType t) {
  switch (t) {
    case CellType::Line2: return {};
    case CellType::Tri3: return kTriEdges;
    case CellType::Quad4: return kQuadEdges;
    case CellType::Tet4: return kTetFaces;
    case CellType::Hex8: return kHexFaces;
    case CellType::Prism6: return kPrismFaces;
    case CellType::Pyramid5: return kPyramidFaces;
  }
  return {};
}

FacetKey facet_key(std::span<const int> ids) {
  FacetKey k;
  const std::size_t n = std::min<std::size_t>(ids.size(), 4);
  std::copy_n(ids.begin(), n, k.v.begin());
  std::sort(k.v.begin(), k.v.begin() + static_cast<std::ptrdiff_t>(n));
  return k;
}

}  // namespace medmesh::meshing
