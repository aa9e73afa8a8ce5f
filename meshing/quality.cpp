#include "meshing/quality.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"

namespace medmesh::meshing {
namespace {

constexpr double kTriNorm = 2.0 / std::numbers::sqrt3;  // 1 / sin(60 deg)

// Unit triple product det(a, b, c) / (|a| |b| |c|); 0 if an edge has zero length.
double unit_triple(Vec3 a, Vec3 b, Vec3 c) {
  const double l = norm(a) * norm(b) * norm(c);
  return l > 0 ? dot(a, cross(b, c)) / l : 0.0;
}

// 2D corner value cross(e_next, e_prev) / (|e_next| |e_prev|) in the xy plane.
double unit_cross_xy(Vec3 next, Vec3 prev) {
  const Vec2 a = next.xy(), b = prev.xy();
  const double l = norm(a) * norm(b);
  return l > 0 ? cross(a, b) / l : 0.0;
}

template <std::size_t N>
double polygon_min_corner(std::span<const Vec3, N> p) {
  double m = INFINITY;
  for (std::size_t i = 0; i < N; ++i) {
    const Vec3 o = p[i];
    m = std::min(m, unit_cross_xy(p[(i + 1) % N] - o, p[(i + N - 1) % N] - o));
  }
  return m;
}

void check_cell_dimensions(const Mesh& m, const char* who) {
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    if (cell_dimension(m.cell_types[c]) != m.dimension)
      throw InvalidArgument(std::string(who) + ": cell " + std::to_string(c) + " is a " +
                            std::string(to_string(m.cell_types[c])) + " in a " +
                            std::to_string(m.dimension) + "D mesh");
}

struct FacetUse {
  FacetKey key;
  int cell;
  bool operator<(const FacetUse& o) const { return key < o.key; }
};

// All (facet, cell) incidences sorted by facet, so that equal facets are adjacent.
std::vector<FacetUse> sorted_facet_uses(const Mesh& m) {
  std::vector<FacetUse> uses;
  std::size_t total = 0;
  for (CellType t : m.cell_types) total += local_facets(t).size();
  uses.reserve(total);
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const auto ids = m.cell(c);
    for (const LocalFacet& f : local_facets(m.cell_types[c])) {
      std::array<int, 4> g{};
      for (int i = 0; i < f.n; ++i) g[static_cast<std::size_t>(i)] = ids[static_cast<std::size_t>(f.v[i])];
      uses.push_back({facet_key(std::span<const int>(g.data(), static_cast<std::size_t>(f.n))),
                      static_cast<int>(c)});
    }
  }
  std::sort(uses.begin(), uses.end());
  return uses;
}

// Walks the runs of equal facets; calls on_boundary(key) for facets used by one cell.
template <class F>
ConformityReport scan_runs(const std::vector<FacetUse>& uses, F&& on_boundary) {
  ConformityReport r;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i + 1;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    ++r.num_facets;
    if (j - i == 1) {
      ++r.boundary_facets;
      on_boundary(uses[i].key);
    } else if (j - i > 2) {
      ++r.non_manifold_facets;
    }
    i = j;
  }
  return r;
}

}  // namespace

double quad_scaled_jacobian(std::span<const Vec3, 4> p) { return polygon_min_corner(p); }

double tri_scaled_jacobian(std::span<const Vec3, 3> p) { return kTriNorm * polygon_min_corner(p); }

double tet_scaled_jacobian(std::span<const Vec3, 4> p) {
  const Vec3 e01 = p[1] - p[0], e02 = p[2] - p[0], e03 = p[3] - p[0];
  const Vec3 e12 = p[2] - p[1], e13 = p[3] - p[1], e23 = p[3] - p[2];
  const double det = dot(e01, cross(e02, e03));
  const double l01 = norm(e01), l02 = norm(e02), l03 = norm(e03);
  const double l12 = norm(e12), l13 = norm(e13), l23 = norm(e23);
  const double lmax = std::max({l01 * l02 * l03, l01 * l12 * l13, l02 * l12 * l23, l03 * l13 * l23});
  return lmax > 0 ? std::numbers::sqrt2 * det / lmax : 0.0;
}

double hex_scaled_jacobian(std::span<const Vec3, 8> p) {
  // Neighbours of each corner in right-handed order for a positive hex.
  static constexpr int kCorner[8][4] = {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
                                        {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3}};
  double m = INFINITY;
  for (const auto& k : kCorner) {
    const Vec3 o = p[static_cast<std::size_t>(k[0])];
    m = std::min(m, unit_triple(p[static_cast<std::size_t>(k[1])] - o, p[static_cast<std::size_t>(k[2])] - o,
                                p[static_cast<std::size_t>(k[3])] - o));
  }
  return m;
}

double prism_scaled_jacobian(std::span<const Vec3, 6> p) {
  static constexpr int kCorner[6][4] = {{0, 1, 2, 3}, {1, 2, 0, 4}, {2, 0, 1, 5},
                                        {3, 5, 4, 0}, {4, 3, 5, 1}, {5, 4, 3, 2}};
  double m = INFINITY;
  for (const auto& k : kCorner) {
    const Vec3 o = p[static_cast<std::size_t>(k[0])];
    m = std::min(m, unit_triple(p[static_cast<std::size_t>(k[1])] - o, p[static_cast<std::size_t>(k[2])] - o,
                                p[static_cast<std::size_t>(k[3])] - o));
  }
  return kTriNorm * m;
}

double pyramid_scaled_jacobian(std::span<const Vec3, 5> p) {
  double m = INFINITY;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 o = p[i];
    m = std::min(m, unit_triple(p[(i + 1) % 4] - o, p[(i + 3) % 4] - o, p[4] - o));
  }
  return std::min(1.0, std::numbers::sqrt2 * m);
}

double tet_min_dihedral_angle(std::span<const Vec3, 4> p) {
  // Face f is opposite node f; its normal is made to point away from that node (outward).
  Vec3 n[4];
  for (std::size_t f = 0; f < 4; ++f) {
    const Vec3 a = p[(f + 1) % 4], b = p[(f + 2) % 4], c = p[(f + 3) % 4];
    Vec3 v = cross(b - a, c - a);
    if (dot(v, p[f] - a) > 0) v = -v;
    n[f] = normalized(v);
  }
  double best = INFINITY;
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = i + 1; j < 4; ++j) {
      // Interior dihedral angle at the edge shared by faces i and j.
      const double c = std::clamp(dot(n[i], n[j]), -1.0, 1.0);
      best = std::min(best, std::numbers::pi - std::acos(c));
    }
  return best;
}

double signed_cell_volume(const Mesh& m, std::size_t c) {
  const auto ids = m.cell(c);
  const CellType t = m.cell_types[c];
  if (t == CellType::Line2) throw InvalidArgument("signed_cell_volume: a line has no volume");
  auto P = [&](int local) { return m.nodes[static_cast<std::size_t>(ids[static_cast<std::size_t>(local)])]; };
  if (cell_dimension(t) == 2) {
    double a = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const Vec3 p = P(static_cast<int>(i)), q = P(static_cast<int>((i + 1) % ids.size()));
      a += p.x * q.y - q.x * p.y;
    }
    return a / 2;
  }
  // Relative to the first node, to keep the sums small.
  const Vec3 o = P(0);
  double v = 0;
  for (const LocalFacet& f : local_facets(t)) {
    Vec3 centre{};
    for (int k = 0; k < f.n; ++k) centre = centre + (P(f.v[k]) - o);
    centre = centre / static_cast<double>(f.n);
    for (int k = 0; k < f.n; ++k) {
      const Vec3 a = P(f.v[k]) - o, b = P(f.v[(k + 1) % f.n]) - o;
      v += dot(centre, cross(a, b));
    }
  }
  return v / 6;
}

double cell_scaled_jacobian(const Mesh& m, std::size_t c) {
  const auto ids = m.cell(c);
  std::array<Vec3, 8> p{};
  for (std::size_t i = 0; i < ids.size() && i < 8; ++i) p[i] = m.nodes[static_cast<std::size_t>(ids[i])];
  switch (m.cell_types[c]) {
    case CellType::Tri3: return tri_scaled_jacobian(std::span<const Vec3, 3>(p.data(), 3));
    case CellType::Quad4: return quad_scaled_jacobian(std::span<const Vec3, 4>(p.data(), 4));
    case CellType::Tet4: return tet_scaled_jacobian(std::span<const Vec3, 4>(p.data(), 4));
    case CellType::Hex8: return hex_scaled_jacobian(std::span<const Vec3, 8>(p.data(), 8));
    case CellType::Prism6: return prism_scaled_jacobian(std::span<const Vec3, 6>(p.data(), 6));
    case CellType::Pyramid5: return pyramid_scaled_jacobian(std::span<const Vec3, 5>(p.data(), 5));
    case CellType::Line2: break;
  }
  throw InvalidArgument("cell_scaled_jacobian: cell " + std::to_string(c) + " is a line");
}

ConformityReport check_conformity(const Mesh& m) {
  check_cell_dimensions(m, "check_conformity");
  return scan_runs(sorted_facet_uses(m), [](const FacetKey&) {});
}

QualityReport quality_report(const Mesh& m) {
  check_cell_dimensions(m, "quality_report");
  QualityReport r;
  r.dimension = m.dimension;
  r.num_cells = m.num_cells();
  r.scaled_jacobian.resize(m.num_cells());
  const std::size_t nbins = r.histogram.counts.size();
  const double width = (r.histogram.hi - r.histogram.lo) / static_cast<double>(nbins);
  double sum = 0, mn = INFINITY;
  for (std::size_t c = 0; c < m.num_cells(); ++c) {
    const double q = cell_scaled_jacobian(m, c);
    r.scaled_jacobian[c] = q;
    sum += q;
    mn = std::min(mn, q);
    if (!(q > 0)) ++r.non_positive;  // NaN (non-finite coordinates) counts as invalid too
    const double b = std::isnan(q) ? 0.0 : std::floor((q - r.histogram.lo) / width);
    const auto bin = static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(nbins - 1)));
    ++r.histogram.counts[bin];
  }
  if (m.num_cells() > 0) {
    r.min_scaled_jacobian = mn;
    r.mean_scaled_jacobian = sum / static_cast<double>(m.num_cells());
  }

  std::vector<char> on_boundary(m.nodes.size(), 0);
  r.conformity = scan_runs(sorted_facet_uses(m), [&](const FacetKey& k) {
    for (int v : k.v)
      if (v >= 0) on_boundary[static_cast<std::size_t>(v)] = 1;
  });
  r.boundary_nodes = static_cast<std::size_t>(std::count(on_boundary.begin(), on_boundary.end(), 1));

  if (m.dimension == 2) {
    std::vector<int> incident(m.nodes.size(), 0);
    for (int v : m.cell_nodes) ++incident[static_cast<std::size_t>(v)];
    std::size_t irregular = 0;
    for (std::size_t v = 0; v < m.nodes.size(); ++v)
      if (incident[v] > 0 && !on_boundary[v] && incident[v] != 4) ++irregular;
    r.irregular_interior_nodes = irregular;
  }
  return r;
}

nlohmann::json to_json(const QualityReport& r) {
  nlohmann::json j;
  j["dimension"] = r.dimension;
  j["cells"] = r.num_cells;
  j["scaled_jacobian"] = {{"min", r.min_scaled_jacobian},
                          {"mean", r.mean_scaled_jacobian},
                          {"non_positive", r.non_positive},
                          {"histogram", {{"lo", r.histogram.lo}, {"hi", r.histogram.hi},
                                         {"counts", r.histogram.counts}}}};
  j["boundary_nodes"] = r.boundary_nodes;
  j["irregular_interior_nodes"] =
      r.irregular_interior_nodes ? nlohmann::json(*r.irregular_interior_nodes) : nlohmann::json(nullptr);
  j["conformity"] = {{"facets", r.conformity.num_facets},
                     {"boundary_facets", r.conformity.boundary_facets},
                     {"non_manifold_facets", r.conformity.non_manifold_facets},
                     {"conforming", r.conformity.conforming()}};
  return j;
}

}  // namespace medmesh::meshing
