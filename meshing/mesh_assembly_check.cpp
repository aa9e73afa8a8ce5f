#include "meshing/mesh_assembly_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>
#include <vector>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"

namespace medmesh::meshing {

AssemblyCheck check_assembly(const Mesh& m, double node_tolerance) {
  if (m.dimension != 3) throw InvalidArgument("check_assembly: the mesh is not 3D");
  AssemblyCheck r;
  // Duplicate nodes: a grid of cell size tolerance, each node compared with the 27 cells around it.
  if (node_tolerance > 0) {
    struct Hash {
      std::size_t operator()(const std::array<long long, 3>& k) const {
        return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
      }
    };
    std::unordered_map<std::array<long long, 3>, std::vector<std::size_t>, Hash> grid;
    auto key = [&](const Vec3& p) {
      return std::array<long long, 3>{static_cast<long long>(std::floor(p.x / node_tolerance)),
                                      static_cast<long long>(std::floor(p.y / node_tolerance)),
                                      static_cast<long long>(std::floor(p.z / node_tolerance))};
    };
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      const auto k = key(m.nodes[i]);
      bool dup = false;
      for (long long a = -1; a <= 1 && !dup; ++a)
        for (long long b = -1; b <= 1 && !dup; ++b)
          for (long long c = -1; c <= 1 && !dup; ++c) {
            auto it = grid.find({k[0] + a, k[1] + b, k[2] + c});
            if (it == grid.end()) continue;
            for (std::size_t j : it->second)
              if (dist(m.nodes[i], m.nodes[j]) < node_tolerance) dup = true;
          }
      r.duplicate_nodes += dup;
      grid[k].push_back(i);
    }
  }
  std::vector<char> used(m.nodes.size(), 0);
  std::map<FacetKey, int> faces;  // cell face -> number of cells
  std::vector<int> ids;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    if (cell_dimension(m.cell_types[c]) != 3) throw InvalidArgument("check_assembly: cell " + std::to_string(c) + " is not a volume");
    if (c >= m.cell_kernel.size() || m.cell_kernel[c] < 0) ++r.cells_without_kernel;
    const auto cell = m.cell(c);
    for (int v : cell) used[static_cast<std::size_t>(v)] = 1;
    for (const LocalFacet& f : local_facets(m.cell_types[c])) {
      ids.clear();
      for (int i = 0; i < f.n; ++i) ids.push_back(cell[static_cast<std::size_t>(f.v[static_cast<std::size_t>(i)])]);
      ++faces[facet_key(ids)];
    }
  }
  r.unused_nodes = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  std::map<FacetKey, int> facets;
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    const auto fn = m.facet(f);
    ids.assign(fn.begin(), fn.end());
    ++facets[facet_key(ids)];
  }
  for (const auto& [k, n] : faces) {
    if (n == 2) ++r.interior_faces;
    if (n > 2) ++r.non_manifold_faces;
    if (n == 1) {
      ++r.boundary_faces;
      if (!facets.count(k)) ++r.open_faces;
    }
  }
  for (const auto& [k, n] : facets) {
    r.duplicate_facets += static_cast<std::size_t>(n - 1);
    auto it = faces.find(k);
    if (it == faces.end() || it->second != 1) ++r.stray_facets;
  }
  return r;
}

}  // namespace medmesh::meshing
