// Gmsh MSH 4.1 / 2.2 ASCII writer (format reference: the Gmsh manual, "MSH file format").
//
// Geometric entities are synthesised from the groups: one entity of the mesh dimension per kernel
// (tag k + 1) and one of dimension - 1 per boundary CAD entity (tag = its index + 1 among the
// sorted ids), each carrying exactly one physical tag, so every element is in a physical group.
// Each node is defined in the node block of the entity of the first cell using it (else of the
// first facet using it): Gmsh needs every referenced node defined in some block, not in the
// block of the element's own entity.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "meshing/detail/text_buffer.hpp"
#include "meshing/mesh_writers.hpp"

namespace medmesh::meshing {
namespace {

int gmsh_type(CellType t) {
  switch (t) {
    case CellType::Line2: return 1;
    case CellType::Tri3: return 2;
    case CellType::Quad4: return 3;
    case CellType::Tet4: return 4;
    case CellType::Hex8: return 5;
    case CellType::Prism6: return 6;
    case CellType::Pyramid5: return 7;
  }
  return 0;
}

struct Entity {
  int dim = 0, tag = 0, physical = 0;
  std::string name;
  std::array<double, 6> box{INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
  void add(const Vec3& p) {
    box = {std::min(box[0], p.x), std::min(box[1], p.y), std::min(box[2], p.z),
           std::max(box[3], p.x), std::max(box[4], p.y), std::max(box[5], p.z)};
  }
};

std::string quoted(std::string s) {
  for (char& c : s)
    if (c == '"' || c == '\n' || c == '\r') c = c == '"' ? '\'' : ' ';
  return '"' + s + '"';
}

struct Layout {
  std::vector<Entity> entities;     // kernels first (dimension D), then boundary entities (D - 1)
  std::vector<int> cell_entity;     // index into entities
  std::vector<int> facet_entity;
  std::vector<int> node_entity;     // entity whose node block defines the node
};

Layout build_layout(const Mesh& m, const MeshWriteOptions& options) {
  Layout L;
  std::vector<int> kernels = m.cell_kernel;
  std::sort(kernels.begin(), kernels.end());
  kernels.erase(std::unique(kernels.begin(), kernels.end()), kernels.end());
  const std::vector<int> cad = m.facet_entities();
  const int kmax = kernels.empty() ? -1 : kernels.back();

  std::map<int, int> kernel_index, cad_index;
  for (int k : kernels) {
    kernel_index[k] = static_cast<int>(L.entities.size());
    L.entities.push_back({m.dimension, k + 1, k + 1, "kernel_" + std::to_string(k)});
  }
  for (std::size_t i = 0; i < cad.size(); ++i) {
    const int e = cad[i];
    std::string name = (m.dimension == 2 ? "edge_" : "face_") + std::to_string(e);
    if (static_cast<std::size_t>(e) < options.entity_names.size() && !options.entity_names[e].empty())
      name = options.entity_names[e];
    cad_index[e] = static_cast<int>(L.entities.size());
    L.entities.push_back({m.dimension - 1, static_cast<int>(i) + 1, kmax + 2 + static_cast<int>(i), name});
  }

  L.node_entity.assign(m.nodes.size(), -1);
  L.cell_entity.resize(m.num_cells());
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const int ei = kernel_index[m.cell_kernel[c]];
    L.cell_entity[c] = ei;
    for (int v : m.cell(c)) {
      L.entities[static_cast<std::size_t>(ei)].add(m.nodes[static_cast<std::size_t>(v)]);
      if (L.node_entity[static_cast<std::size_t>(v)] < 0) L.node_entity[static_cast<std::size_t>(v)] = ei;
    }
  }
  L.facet_entity.resize(m.num_facets());
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    const int ei = cad_index[m.facet_entity[f]];
    L.facet_entity[f] = ei;
    for (int v : m.facet(f)) {
      L.entities[static_cast<std::size_t>(ei)].add(m.nodes[static_cast<std::size_t>(v)]);
      if (L.node_entity[static_cast<std::size_t>(v)] < 0) L.node_entity[static_cast<std::size_t>(v)] = ei;
    }
  }
  // Nodes used by nothing still belong to some block (the first entity) so that node numbering
  // stays 1..n like in the other formats.
  for (int& e : L.node_entity)
    if (e < 0) e = 0;
  return L;
}

void physical_names(detail::TextBuffer& out, const Layout& L) {
  out << "$PhysicalNames\n" << L.entities.size() << '\n';
  for (const Entity& e : L.entities) out << e.dim << ' ' << e.physical << ' ' << quoted(e.name) << '\n';
  out << "$EndPhysicalNames\n";
}

// Element blocks: (entity, gmsh type) -> element tags; cells are tags 1..C in mesh order,
// facets C + 1 .. C + F.
struct Block {
  int entity, type;
  std::vector<int> elements;  // >= 0: cell index; < 0: -(facet index) - 1
};

std::vector<Block> element_blocks(const Mesh& m, const Layout& L) {
  std::map<std::pair<int, int>, std::size_t> index;
  std::vector<Block> blocks;
  auto block_of = [&](int entity, int type) -> Block& {
    auto [it, fresh] = index.try_emplace({entity, type}, blocks.size());
    if (fresh) blocks.push_back({entity, type, {}});
    return blocks[it->second];
  };
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    block_of(L.cell_entity[c], gmsh_type(m.cell_types[c])).elements.push_back(static_cast<int>(c));
  for (std::size_t f = 0; f < m.num_facets(); ++f)
    block_of(L.facet_entity[f], gmsh_type(m.facet_types[f])).elements.push_back(-static_cast<int>(f) - 1);
  std::sort(blocks.begin(), blocks.end(),
            [](const Block& a, const Block& b) { return std::pair(a.entity, a.type) < std::pair(b.entity, b.type); });
  return blocks;
}

void element_line(detail::TextBuffer& out, const Mesh& m, int e) {
  const std::size_t nc = m.num_cells();
  const bool is_cell = e >= 0;
  const std::size_t i = is_cell ? static_cast<std::size_t>(e) : static_cast<std::size_t>(-e - 1);
  out << (is_cell ? i + 1 : nc + i + 1);
  for (int v : is_cell ? m.cell(i) : m.facet(i)) out << ' ' << v + 1;
  out << '\n';
}

std::string msh41(const Mesh& m, const Layout& L, int precision) {
  detail::TextBuffer out(precision);
  out.reserve(m.nodes.size() * 64 + m.cell_nodes.size() * 10);
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  physical_names(out, L);

  // $Entities: counts per dimension 0..3, then each entity with its box and physical tag; no
  // bounding entities (optional in the format, not needed by the mesh).
  std::array<int, 4> count{};
  for (const Entity& e : L.entities) ++count[static_cast<std::size_t>(e.dim)];
  out << "$Entities\n" << count[0] << ' ' << count[1] << ' ' << count[2] << ' ' << count[3] << '\n';
  for (int d = 0; d <= 3; ++d)
    for (const Entity& e : L.entities) {
      if (e.dim != d) continue;
      out << e.tag;
      for (std::size_t k = 0; k < (d == 0 ? 3u : 6u); ++k) out << ' ' << e.box[k];
      out << " 1 " << e.physical;
      if (d > 0) out << " 0";
      out << '\n';
    }
  out << "$EndEntities\n";

  // $Nodes: one block per entity that defines nodes, tags 1..n.
  std::vector<std::vector<int>> by_entity(L.entities.size());
  for (std::size_t v = 0; v < m.nodes.size(); ++v)
    by_entity[static_cast<std::size_t>(L.node_entity[v])].push_back(static_cast<int>(v));
  std::size_t nblocks = 0;
  for (const auto& b : by_entity) nblocks += !b.empty();
  const std::size_t n = m.nodes.size();
  out << "$Nodes\n" << nblocks << ' ' << n << ' ' << (n ? 1 : 0) << ' ' << n << '\n';
  for (std::size_t ei = 0; ei < L.entities.size(); ++ei) {
    const auto& b = by_entity[ei];
    if (b.empty()) continue;
    out << L.entities[ei].dim << ' ' << L.entities[ei].tag << " 0 " << b.size() << '\n';
    for (int v : b) out << v + 1 << '\n';
    for (int v : b) {
      const Vec3& p = m.nodes[static_cast<std::size_t>(v)];
      out << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
  }
  out << "$EndNodes\n";

  const auto blocks = element_blocks(m, L);
  const std::size_t ne = m.num_cells() + m.num_facets();
  out << "$Elements\n" << blocks.size() << ' ' << ne << ' ' << (ne ? 1 : 0) << ' ' << ne << '\n';
  for (const Block& b : blocks) {
    const Entity& e = L.entities[static_cast<std::size_t>(b.entity)];
    out << e.dim << ' ' << e.tag << ' ' << b.type << ' ' << b.elements.size() << '\n';
    for (int el : b.elements) element_line(out, m, el);
  }
  out << "$EndElements\n";
  return out.str();
}

std::string msh22(const Mesh& m, const Layout& L, int precision) {
  detail::TextBuffer out(precision);
  out.reserve(m.nodes.size() * 64 + m.cell_nodes.size() * 12);
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  physical_names(out, L);
  out << "$Nodes\n" << m.nodes.size() << '\n';
  for (std::size_t v = 0; v < m.nodes.size(); ++v) {
    const Vec3& p = m.nodes[v];
    out << v + 1 << ' ' << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  out << "$EndNodes\n";
  // Each element line: tag type 2 physical elementary nodes...
  const auto blocks = element_blocks(m, L);
  out << "$Elements\n" << m.num_cells() + m.num_facets() << '\n';
  for (const Block& b : blocks) {
    const Entity& e = L.entities[static_cast<std::size_t>(b.entity)];
    for (int el : b.elements) {
      const bool is_cell = el >= 0;
      const std::size_t i = is_cell ? static_cast<std::size_t>(el) : static_cast<std::size_t>(-el - 1);
      out << (is_cell ? i + 1 : m.num_cells() + i + 1) << ' ' << b.type << " 2 " << e.physical << ' ' << e.tag;
      for (int v : is_cell ? m.cell(i) : m.facet(i)) out << ' ' << v + 1;
      out << '\n';
    }
  }
  out << "$EndElements\n";
  return out.str();
}

}  // namespace

void write_msh(const std::string& path, const Mesh& m, const MeshWriteOptions& options) {
  const bool v41 = std::abs(options.msh_version - 4.1) < 1e-9;
  const bool v22 = std::abs(options.msh_version - 2.2) < 1e-9;
  if (!v41 && !v22)
    throw UsageError("cannot write mesh " + path + ": unsupported MSH version " +
                     std::to_string(options.msh_version) + " (expected 4.1 or 2.2)");
  validate_mesh_for_writing(m);
  if (m.num_cells() == 0 && m.num_facets() == 0 && !m.nodes.empty())
    throw InvalidArgument("write_msh: mesh has nodes but no cells or facets to attach them to");
  const Layout L = build_layout(m, options);
  write_file_atomic(path, v41 ? msh41(m, L, options.precision) : msh22(m, L, options.precision));
}

}  // namespace medmesh::meshing
