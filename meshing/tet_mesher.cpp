// Tetrahedral mesher: boundary checks, pyramids on quads, TetGen in three pieces (convert in, run,
// convert out) as libigl's tetgen wrapper does, and a check of the result. See tet_mesher.hpp.
#include "meshing/tet_mesher.hpp"

#include "core/module_loader.hpp"


#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <new>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/quality.hpp"

#include "meshing/detail/tetgen_call.hpp"

#ifndef MEDMESH_TETGEN_MODULE
#define MEDMESH_TETGEN_MODULE "libmedmesh_tetgen.so"
#endif

namespace medmesh::meshing {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
std::string pt(const Vec3& p) { return "(" + fmt(p.x) + ", " + fmt(p.y) + ", " + fmt(p.z) + ")"; }

double tet_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return dot(b - a, cross(c - a, d - a)) / 6.0;
}

// ------------------------------------------------------------------ boundary checks

struct DirectedEdge {
  int a, b;   // a -> b as seen in the facet
  int facet;
  int corner;  // index of the facet's corner a in BoundaryTopology::across
  int lo() const { return std::min(a, b); }
  int hi() const { return std::max(a, b); }
};

/// The boundary's facets as closed shells: per facet its shell, and per corner the facet across
/// the edge that leaves it.
struct BoundaryTopology {
  std::vector<int> shell;  // per facet: its shell (components connected through edges)
  int num_shells = 0;
  std::vector<std::size_t> first;  // per facet: its first corner in `across` (nf + 1 entries)
  std::vector<int> across;         // per corner k of facet f: the facet across edge ids[k] -> ids[k + 1]
  /// The facet across edge k (ids[k] -> ids[k + 1]) of facet f.
  int neighbour(std::size_t f, std::size_t k) const { return across[first[f] + k]; }
};

// Checks that the facets form closed, manifold, consistently oriented shells. Arrays throughout
// (a boundary has tens of thousands of facets); messages are built only for the error thrown.
BoundaryTopology check_boundary(const Mesh& m) {
  const std::size_t nf = m.num_facets();
  if (nf == 0) throw InputError("tet mesher: the boundary has no facet");
  if (m.facet_entity.size() != nf)
    throw InvalidArgument("tet mesher: facet_entity has " + std::to_string(m.facet_entity.size()) +
                          " entries for " + std::to_string(nf) + " facets");
  BoundaryTopology top;
  top.first.assign(nf + 1, 0);
  std::vector<DirectedEdge> edges;
  for (std::size_t f = 0; f < nf; ++f) {
    const CellType t = m.facet_types[f];
    if (t != CellType::Tri3 && t != CellType::Quad4)
      throw InputError("tet mesher: facet " + std::to_string(f) + " is a " + std::string(to_string(t)) +
                       " (only triangles and quads bound a volume)");
    const auto ids = m.facet(f);
    const int n = static_cast<int>(ids.size());
    top.first[f + 1] = top.first[f] + static_cast<std::size_t>(n);
    for (int i = 0; i < n; ++i) {
      if (ids[i] < 0 || ids[i] >= static_cast<int>(m.nodes.size()))
        throw InvalidArgument("tet mesher: facet " + std::to_string(f) + " has node id " +
                              std::to_string(ids[i]) + " out of range");
      for (int j = i + 1; j < n; ++j)
        if (ids[i] == ids[j])
          throw InputError("tet mesher: facet " + std::to_string(f) + " repeats node " + std::to_string(ids[i]));
    }
    // Degenerate (zero-area) facets: the area against the squared longest edge.
    Vec3 area{};
    double l2 = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3& p = m.nodes[static_cast<std::size_t>(ids[i])];
      const Vec3& q = m.nodes[static_cast<std::size_t>(ids[(i + 1) % n])];
      area = area + cross(p, q);
      l2 = std::max(l2, dot(q - p, q - p));
    }
    if (!(norm(area) * 0.5 > 1e-12 * l2))
      throw InputError("tet mesher: facet " + std::to_string(f) + " has zero area (at " +
                       pt(m.nodes[static_cast<std::size_t>(ids[0])]) + ")");
    for (int i = 0; i < n; ++i)
      edges.push_back({ids[i], ids[(i + 1) % n], static_cast<int>(f), static_cast<int>(top.first[f]) + i});
  }
  top.across.assign(top.first[nf], -1);
  std::sort(edges.begin(), edges.end(), [](const DirectedEdge& x, const DirectedEdge& y) {
    return std::pair(x.lo(), x.hi()) < std::pair(y.lo(), y.hi());
  });
  // Union-find of facets over shared edges (shells).
  std::vector<int> parent(nf);
  for (std::size_t f = 0; f < nf; ++f) parent[f] = static_cast<int>(f);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo() == edges[i].lo() && edges[j].hi() == edges[i].hi()) ++j;
    const DirectedEdge& e = edges[i];
    auto where = [&] {
      return "edge (" + std::to_string(e.a) + ", " + std::to_string(e.b) + ") at " +
             pt(m.nodes[static_cast<std::size_t>(e.a)]) + " of facet " + std::to_string(e.facet);
    };
    if (j - i == 1) throw InputError("tet mesher: the boundary is open: " + where() + " belongs to no other facet");
    if (j - i > 2)
      throw InputError("tet mesher: the boundary is non-manifold: " + where() + " is shared by " +
                       std::to_string(j - i) + " facets");
    if (edges[i].a == edges[i + 1].a)
      throw InputError("tet mesher: the boundary is not consistently oriented: " + where() + " runs the same way in facet " +
                       std::to_string(edges[i + 1].facet));
    top.across[static_cast<std::size_t>(edges[i].corner)] = edges[i + 1].facet;
    top.across[static_cast<std::size_t>(edges[i + 1].corner)] = edges[i].facet;
    parent[static_cast<std::size_t>(find(edges[i].facet))] = find(edges[i + 1].facet);
    i = j;
  }
  // Non-manifold vertices: the facets around a vertex must form one fan (one cycle of corners).
  // Corner (f, v) is followed by the corner at v of the facet across f's edge leaving v.
  std::vector<char> seen(top.first[nf], 0);  // per corner
  std::vector<int> cycles_at(m.nodes.size(), 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fi = m.facet(f);
    for (std::size_t k0 = 0; k0 < fi.size(); ++k0) {
      if (seen[top.first[f] + k0]) continue;
      const int v = fi[k0];
      ++cycles_at[static_cast<std::size_t>(v)];
      std::size_t g = f, k = k0;
      while (!seen[top.first[g] + k]) {
        seen[top.first[g] + k] = 1;
        g = static_cast<std::size_t>(top.neighbour(g, k));
        const auto ids = m.facet(g);
        k = 0;
        while (ids[k] != v) ++k;
      }
    }
  }
  for (std::size_t v = 0; v < cycles_at.size(); ++v)
    if (cycles_at[v] > 1)
      throw InputError("tet mesher: the boundary is non-manifold at node " + std::to_string(v) + " " +
                       pt(m.nodes[v]) + " (" + std::to_string(cycles_at[v]) +
                       " separate fans of facets meet there)");
  std::vector<int> shell_of_root(nf, -1);
  top.shell.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    int& id = shell_of_root[static_cast<std::size_t>(find(static_cast<int>(f)))];
    if (id < 0) id = top.num_shells++;
    top.shell[f] = id;
  }
  return top;
}

// ------------------------------------------------------------------ geometry helpers

// Möller-Trumbore: distance t > 0 along unit d from o to triangle (a, b, c), or +inf.
double ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = cross(d, e2);
  const double det = dot(e1, p);
  const double scale = norm(e1) * norm(e2);
  if (std::fabs(det) <= 1e-14 * scale) return INFINITY;
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  const double u = dot(s, p) * inv;
  if (u < -1e-12 || u > 1 + 1e-12) return INFINITY;
  const Vec3 q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < -1e-12 || u + v > 1 + 1e-12) return INFINITY;
  const double t = dot(e2, q) * inv;
  return t > 0 ? t : INFINITY;
}

// A triangle of the surface TetGen sees (input triangles, pyramid sides, or quad halves), with
// the facet it comes from (for ray casts that must skip the facet they start on).
struct SurfTri {
  std::array<int, 3> v;  // ids in the extended node array
  int facet;
};

struct RayIndex {
  // Brute force with a bounding-box cull; the number of rays is the number of quads plus shells.
  const std::vector<Vec3>* nodes;
  const std::vector<SurfTri>* tris;
  std::vector<std::array<Vec3, 2>> boxes;
  void build() {
    boxes.clear();
    for (const SurfTri& t : *tris) {
      Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
      for (int v : t.v) {
        const Vec3& p = (*nodes)[static_cast<std::size_t>(v)];
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
      boxes.push_back({lo, hi});
    }
  }
  // Nearest hit along unit d from o, skipping triangles of facet `skip` and those touching any of
  // the node ids in `touch` (the neighbours of the start facet).
  double cast(const Vec3& o, const Vec3& d, int skip, double tmax) const {
    double best = tmax;
    for (std::size_t i = 0; i < tris->size(); ++i) {
      const SurfTri& t = (*tris)[i];
      if (t.facet == skip) continue;
      // Slab test against the box, up to the best distance so far.
      const auto& [lo, hi] = boxes[i];
      double t0 = 0, t1 = best;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        const double ok = k == 0 ? o.x : k == 1 ? o.y : o.z;
        const double dk = k == 0 ? d.x : k == 1 ? d.y : d.z;
        const double lk = k == 0 ? lo.x : k == 1 ? lo.y : lo.z;
        const double hk = k == 0 ? hi.x : k == 1 ? hi.y : hi.z;
        if (std::fabs(dk) < 1e-300) {
          if (ok < lk || ok > hk) miss = true;
          continue;
        }
        double a = (lk - ok) / dk, b = (hk - ok) / dk;
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        if (t0 > t1 * (1 + 1e-12) + 1e-300) miss = true;
      }
      if (miss) continue;
      const auto& n = *nodes;
      best = std::min(best, ray_triangle(o, d, n[static_cast<std::size_t>(t.v[0])], n[static_cast<std::size_t>(t.v[1])],
                                         n[static_cast<std::size_t>(t.v[2])]));
    }
    return best;
  }
};

// Newell normal (area vector) of a polygon.
Vec3 area_vector(const std::vector<Vec3>& nodes, std::span<const int> ids) {
  Vec3 a{};
  const std::size_t n = ids.size();
  for (std::size_t i = 0; i < n; ++i)
    a = a + cross(nodes[static_cast<std::size_t>(ids[i])], nodes[static_cast<std::size_t>(ids[(i + 1) % n])]);
  return a * 0.5;
}

// ------------------------------------------------------------------ pyramids

// Places the apex of quad facet f (outward, nodes q[0..3]) inward along its normal. The height is
// the one of the pyramid with equal edges (mean edge / sqrt 2), lowered so that (1) at every quad
// edge the pyramid's side face leaves the tets part of the material wedge between the quad and its
// neighbour facet (a third of it; half of the rest when the neighbour is a quad with its own
// pyramid), (2) the apex stays at most a third of the way to the surface met straight inward.
// `scale` < 1 lowers it further (retry after TetGen found an intersection).
Vec3 place_apex(const Mesh& m, std::size_t f, const BoundaryTopology& top, const RayIndex& rays, double scale) {
  const auto q = m.facet(f);
  std::array<Vec3, 4> p;
  for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = m.nodes[static_cast<std::size_t>(q[i])];
  const Vec3 nq = normalized(area_vector(m.nodes, q));
  const Vec3 c = (p[0] + p[1] + p[2] + p[3]) * 0.25;
  double mean_edge = 0;
  for (std::size_t i = 0; i < 4; ++i) mean_edge += dist(p[i], p[(i + 1) % 4]) * 0.25;
  double h = mean_edge / std::numbers::sqrt2;
  auto where = [&] { return "quad facet " + std::to_string(f) + " at " + pt(c); };
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 a = p[i], b = p[(i + 1) % 4];
    const Vec3 e = normalized(b - a);
    // Direction in the quad's plane, normal to the edge, into the quad; and the foot's distance.
    Vec3 tq = (c - a) - e * dot(c - a, e);
    const double d = norm(tq);
    tq = tq / d;
    const Vec3 mq = -nq;
    // Neighbour across the edge (it runs b -> a there).
    const int g = top.neighbour(f, i);
    const auto gi = m.facet(static_cast<std::size_t>(g));
    Vec3 gc{};
    for (int v : gi) gc = gc + m.nodes[static_cast<std::size_t>(v)];
    gc = gc / static_cast<double>(gi.size());
    Vec3 tg = (gc - a) - e * dot(gc - a, e);
    tg = normalized(tg);
    // Material angle at the edge, from the quad's half-plane through the inside to the neighbour's.
    double theta = std::atan2(dot(tg, mq), dot(tg, tq));
    if (theta <= 0) theta += 2 * std::numbers::pi;
    const bool quad_neighbour = m.facet_types[static_cast<std::size_t>(g)] == CellType::Quad4;
    const double room = theta * 2.0 / 3.0;
    double phi = quad_neighbour ? room / 2 : room;
    phi = std::min(phi, std::numbers::pi / 2 * 0.9);
    h = std::min(h, d * std::tan(phi));
  }
  const double straight = rays.cast(c, -nq, static_cast<int>(f), INFINITY);
  h = std::min(h, straight / 3.0);
  h *= scale;
  if (!(h > 0.05 * mean_edge))
    throw InputError("tet mesher: no room for the pyramid on " + where() +
                     " (a sharp edge or a nearby surface leaves a height of " + fmt(h) + " for edges of " +
                     fmt(mean_edge) + ")");
  const Vec3 apex = c - nq * h;
  // Base reversed: the pyramid's base normal points to the apex (inward).
  const std::array<Vec3, 5> pyr{p[0], p[3], p[2], p[1], apex};
  const double sj = pyramid_scaled_jacobian(pyr);
  if (!(sj > 0))
    throw InputError("tet mesher: " + where() + " is not convex or too warped for a pyramid (scaled Jacobian " +
                     fmt(sj) + ")");
  return apex;
}

// ------------------------------------------------------------------ TetGen

// The TetGen module (see detail/tetgen_call.hpp), opened once: next to the running executable,
// then where the build put it.
detail::TetgenEntry tetgen_entry() {
  // RTLD_DEEPBIND: libgmsh carries a different TetGen under the same symbol names.
  static const ModuleSymbol m = load_module_symbol(MEDMESH_TETGEN_MODULE, detail::kTetgenEntrySymbol, true);
  if (!m.symbol) throw InternalError("tet mesher: cannot load the TetGen module: " + m.error);
  return reinterpret_cast<detail::TetgenEntry>(m.symbol);
}

struct TetgenResult {
  std::vector<Vec3> points;             // TetGen's output points (input points first)
  std::vector<std::array<int, 4>> tets;
};

struct TetgenSwitches {
  double radius_edge_ratio = 1.5, min_dihedral = 10;
  double max_volume = -1;  // <= 0: none
  int steiner_left = -1;   // < 0: no bound
  const std::atomic<bool>* cancel = nullptr;
};

// The three pieces: our triangles -> the module's arrays (-> tetgenio), tetrahedralize, back.
// Throws TetGen's int code on failure (the caller turns it into our errors).
TetgenResult run_tetgen(const std::vector<Vec3>& points, const std::vector<std::array<int, 3>>& tris,
                        const std::vector<Vec3>& holes, const TetgenSwitches& s) {
  detail::TetgenInput in;
  for (const Vec3& p : points) in.points.insert(in.points.end(), {p.x, p.y, p.z});
  for (const auto& t : tris) in.triangles.insert(in.triangles.end(), {t[0], t[1], t[2]});
  for (const Vec3& p : holes) in.holes.insert(in.holes.end(), {p.x, p.y, p.z});
  in.radius_edge_ratio = s.radius_edge_ratio;
  in.min_dihedral = s.min_dihedral;
  in.max_volume = s.max_volume;
  in.steiner_left = s.steiner_left;
  in.cancel = s.cancel;
  detail::TetgenOutput out;
  tetgen_entry()(in, out);
  if (out.code == -3) throw Cancelled("tet mesher: cancelled");
  if (out.code == -1) throw std::bad_alloc();
  if (out.code == -2) throw InternalError("tet mesher: TetGen failed: " + out.message);
  if (out.code != 0) throw out.code;
  TetgenResult r;
  r.points.resize(out.points.size() / 3);
  for (std::size_t i = 0; i < r.points.size(); ++i)
    r.points[i] = {out.points[3 * i], out.points[3 * i + 1], out.points[3 * i + 2]};
  r.tets.resize(out.tets.size() / 4);
  for (std::size_t i = 0; i < r.tets.size(); ++i)
    for (std::size_t k = 0; k < 4; ++k) r.tets[i][k] = out.tets[4 * i + k];
  return r;
}

std::string tetgen_failure(int code) {
  switch (code) {
    case 1: return "out of memory";
    case 3: return "the boundary intersects itself";
    case 4: return "a boundary feature is smaller than TetGen's tolerance (nearly coincident points or facets)";
    case 5: return "two boundary edges intersect (the boundary intersects itself)";
    case 6: return "two boundary facets overlap (the boundary intersects itself)";
    case 10: return "the boundary has no volume TetGen can mesh";
    default: return "internal error " + std::to_string(code);
  }
}
bool is_input_failure(int code) { return code == 3 || code == 4 || code == 5 || code == 6 || code == 10; }

void check_options(const TetMeshOptions& o) {
  if (!(o.size >= 0) || !std::isfinite(o.size)) throw InvalidArgument("tet mesher: size must be >= 0, got " + fmt(o.size));
  if (!(o.radius_edge_ratio > 1) || !std::isfinite(o.radius_edge_ratio))
    throw InvalidArgument("tet mesher: radius_edge_ratio must be > 1, got " + fmt(o.radius_edge_ratio));
  if (!(o.min_dihedral_degrees >= 0 && o.min_dihedral_degrees < 60))
    throw InvalidArgument("tet mesher: min_dihedral_degrees must be in [0, 60), got " + fmt(o.min_dihedral_degrees));
  if (o.kernel < 0) throw InvalidArgument("tet mesher: kernel must be >= 0");
  if (o.max_steiner_points < 0) throw InvalidArgument("tet mesher: max_steiner_points must be >= 0");
  if (!(o.volume_factor > 0) || !std::isfinite(o.volume_factor))
    throw InvalidArgument("tet mesher: volume_factor must be > 0, got " + fmt(o.volume_factor));
}

}  // namespace

Mesh mesh_volume_tets(const Mesh& boundary, const TetMeshOptions& options, TetMeshStats* stats) {
  const auto t0 = Clock::now();
  check_options(options);
  if (boundary.dimension != 3) throw InvalidArgument("tet mesher: the boundary mesh must have dimension 3");
  const BoundaryTopology top = check_boundary(boundary);
  const std::vector<int>& shell = top.shell;
  const int num_shells = top.num_shells;
  const std::size_t nf = boundary.num_facets();

  // The result starts as the boundary: its nodes and facets (quads split when pyramids are off).
  Mesh out;
  out.dimension = 3;
  out.nodes = boundary.nodes;
  out.kernel_names = boundary.kernel_names;

  // Enclosed volume per shell (fan triangles from each facet's first node; exact for planar facets).
  std::vector<double> shell_volume(static_cast<std::size_t>(num_shells), 0.0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto ids = boundary.facet(f);
    for (std::size_t i = 1; i + 1 < ids.size(); ++i)
      shell_volume[static_cast<std::size_t>(shell[f])] +=
          tet_volume({}, boundary.nodes[static_cast<std::size_t>(ids[0])], boundary.nodes[static_cast<std::size_t>(ids[i])],
                     boundary.nodes[static_cast<std::size_t>(ids[i + 1])]);
  }
  double enclosed = 0;
  for (double v : shell_volume) enclosed += v;
  if (!(enclosed > 0))
    throw InputError("tet mesher: the boundary encloses no positive volume (" + fmt(enclosed) +
                     "; are its facets oriented inward?)");

  // Surface triangles for TetGen; quads either split or covered by pyramids (apexes added below).
  std::vector<SurfTri> surf;
  std::vector<std::size_t> quads;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto ids = boundary.facet(f);
    if (ids.size() == 3) {
      surf.push_back({{ids[0], ids[1], ids[2]}, static_cast<int>(f)});
      continue;
    }
    // Shorter diagonal (for the split and for the ray casts when pyramids are placed).
    const auto& n = boundary.nodes;
    const bool d02 = dist(n[static_cast<std::size_t>(ids[0])], n[static_cast<std::size_t>(ids[2])]) <=
                     dist(n[static_cast<std::size_t>(ids[1])], n[static_cast<std::size_t>(ids[3])]);
    if (d02) {
      surf.push_back({{ids[0], ids[1], ids[2]}, static_cast<int>(f)});
      surf.push_back({{ids[0], ids[2], ids[3]}, static_cast<int>(f)});
    } else {
      surf.push_back({{ids[0], ids[1], ids[3]}, static_cast<int>(f)});
      surf.push_back({{ids[1], ids[2], ids[3]}, static_cast<int>(f)});
    }
    quads.push_back(f);
  }
  if (!options.pyramids) {
    // Output facets: triangles in facet order, the quads replaced by their two halves.
    for (const SurfTri& t : surf) out.add_facet(CellType::Tri3, t.v, boundary.facet_entity[static_cast<std::size_t>(t.facet)]);
    quads.clear();
  } else {
    for (std::size_t f = 0; f < nf; ++f) out.add_facet(boundary.facet_types[f], boundary.facet(f), boundary.facet_entity[f]);
  }

  RayIndex rays{&out.nodes, &surf, {}};
  rays.build();

  // Hole points: one inside every cavity (a shell of negative volume), half-way from one of its
  // facets to the first surface met along that facet's outward normal (which points into the cavity).
  std::vector<Vec3> holes;
  for (int s = 0; s < num_shells; ++s) {
    if (shell_volume[static_cast<std::size_t>(s)] > 0) continue;
    std::size_t best = surf.size();
    double best_area = -1;
    for (std::size_t i = 0; i < surf.size(); ++i) {
      if (shell[static_cast<std::size_t>(surf[i].facet)] != s) continue;
      const double a = norm(area_vector(out.nodes, surf[i].v));
      if (a > best_area) best_area = a, best = i;
    }
    const SurfTri& t = surf[best];
    const Vec3 c = (out.nodes[static_cast<std::size_t>(t.v[0])] + out.nodes[static_cast<std::size_t>(t.v[1])] +
                    out.nodes[static_cast<std::size_t>(t.v[2])]) / 3.0;
    const Vec3 n = normalized(area_vector(out.nodes, t.v));
    const double hit = rays.cast(c, n, t.facet, INFINITY);
    if (!std::isfinite(hit))
      throw InputError("tet mesher: the shell of facet " + std::to_string(t.facet) + " at " + pt(c) +
                       " is oriented inward but lies inside no other shell");
    holes.push_back(c + n * (hit / 2));
  }

  // Quality and volume switches: p PLC, Y keep the boundary, q quality, a volume, S bound, z from 0, Q quiet.
  long steiner = options.max_steiner_points;
  if (steiner == 0) {
    double est = static_cast<double>(boundary.nodes.size());
    if (options.size > 0) est += enclosed / (std::pow(options.size, 3) / (6 * std::numbers::sqrt2)) / 5.0;
    steiner = static_cast<long>(std::min(std::max(1e5, 20 * est), static_cast<double>(INT_MAX)));
  }
  TetgenSwitches sw;
  sw.radius_edge_ratio = options.radius_edge_ratio;
  sw.min_dihedral = options.min_dihedral_degrees;
  if (options.size > 0) sw.max_volume = options.volume_factor * std::pow(options.size, 3) / (6 * std::numbers::sqrt2);
  sw.steiner_left = static_cast<int>(std::min<long>(steiner, INT_MAX));
  sw.cancel = options.cancel;

  // Pyramid apexes; if TetGen rejects the surface (self-intersecting) and there are pyramids, try
  // once more with lower pyramids before blaming the input.
  const std::size_t nb = boundary.nodes.size();
  TetgenResult tg;
  std::vector<int> to_out;  // TetGen point -> our node
  std::vector<std::array<int, 5>> pyramids;
  double tetgen_seconds = 0;
  for (int attempt = 0;; ++attempt) {
    out.nodes.resize(nb);
    pyramids.clear();
    std::vector<SurfTri> plc;
    for (const SurfTri& t : surf) {
      if (!quads.empty() && boundary.facet_types[static_cast<std::size_t>(t.facet)] == CellType::Quad4) continue;
      plc.push_back(t);
    }
    const double scale = attempt == 0 ? 1.0 : 0.5;
    std::vector<Vec3> apexes;
    for (std::size_t f : quads) apexes.push_back(place_apex(boundary, f, top, rays, scale));
    for (std::size_t k = 0; k < quads.size(); ++k) {
      const auto q = boundary.facet(quads[k]);
      const int apex = out.add_node(apexes[k]);
      pyramids.push_back({q[0], q[3], q[2], q[1], apex});
      for (int i = 0; i < 4; ++i) plc.push_back({{q[i], q[(i + 1) % 4], apex}, static_cast<int>(quads[k])});
    }
    // Compact the points TetGen sees (only those on the PLC), in our order.
    std::vector<int> to_tg(out.nodes.size(), -1);
    std::vector<Vec3> pts;
    to_out.clear();
    std::vector<std::array<int, 3>> tris;
    for (const SurfTri& t : plc) {
      std::array<int, 3> tt;
      for (int k = 0; k < 3; ++k) {
        int& id = to_tg[static_cast<std::size_t>(t.v[static_cast<std::size_t>(k)])];
        if (id < 0) {
          id = static_cast<int>(pts.size());
          pts.push_back(out.nodes[static_cast<std::size_t>(t.v[static_cast<std::size_t>(k)])]);
          to_out.push_back(t.v[static_cast<std::size_t>(k)]);
        }
        tt[static_cast<std::size_t>(k)] = id;
      }
      tris.push_back(tt);
    }
    const auto t1 = Clock::now();
    try {
      tg = run_tetgen(pts, tris, holes, sw);
      tetgen_seconds += seconds_since(t1);
      break;
    } catch (int code) {
      tetgen_seconds += seconds_since(t1);
      if (is_input_failure(code) && attempt == 0 && !quads.empty()) continue;
      if (is_input_failure(code))
        throw InputError("tet mesher: TetGen cannot mesh the boundary: " + tetgen_failure(code) + " (" +
                         std::to_string(nf) + " facets)");
      throw InternalError("tet mesher: TetGen failed: " + tetgen_failure(code));
    } catch (const std::bad_alloc&) {
      throw InternalError("tet mesher: TetGen ran out of memory");
    }
  }

  // Piece 3: TetGen's points and tets into our mesh. Input points come back first, unchanged.
  const std::size_t nin = to_out.size();
  if (tg.points.size() < nin) throw InternalError("tet mesher: TetGen returned fewer points than it was given");
  for (std::size_t i = 0; i < nin; ++i)
    if (!(tg.points[i] == out.nodes[static_cast<std::size_t>(to_out[i])]))
      throw InternalError("tet mesher: TetGen moved boundary node " + std::to_string(to_out[i]));
  to_out.resize(tg.points.size());
  for (std::size_t i = nin; i < tg.points.size(); ++i) to_out[i] = out.add_node(tg.points[i]);

  TetMeshStats st;
  st.min_dihedral_degrees = INFINITY;
  st.min_tet_scaled_jacobian = INFINITY;
  st.min_pyramid_scaled_jacobian = 1;
  for (const auto& pyr : pyramids) {
    std::array<Vec3, 5> p;
    for (std::size_t k = 0; k < 5; ++k) p[k] = out.nodes[static_cast<std::size_t>(pyr[k])];
    st.min_pyramid_scaled_jacobian = std::min(st.min_pyramid_scaled_jacobian, pyramid_scaled_jacobian(p));
    st.volume += tet_volume(p[0], p[1], p[2], p[4]) + tet_volume(p[0], p[2], p[3], p[4]);
    out.add_cell(CellType::Pyramid5, pyr, options.kernel);
  }
  for (const auto& t : tg.tets) {
    std::array<int, 4> ids;
    for (std::size_t k = 0; k < 4; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(to_out.size())) throw InternalError("tet mesher: TetGen returned a bad node id");
      ids[k] = to_out[static_cast<std::size_t>(t[k])];
    }
    std::array<Vec3, 4> p;
    for (std::size_t k = 0; k < 4; ++k) p[k] = out.nodes[static_cast<std::size_t>(ids[k])];
    double v = tet_volume(p[0], p[1], p[2], p[3]);
    if (v < 0) {  // our (Gmsh's) orientation: (p1-p0, p2-p0, p3-p0) right-handed
      std::swap(ids[1], ids[2]);
      std::swap(p[1], p[2]);
      v = -v;
    }
    if (!(v > 0)) throw InternalError("tet mesher: TetGen returned a flat tet at " + pt(p[0]));
    st.volume += v;
    st.min_tet_scaled_jacobian = std::min(st.min_tet_scaled_jacobian, tet_scaled_jacobian(p));
    st.min_dihedral_degrees = std::min(st.min_dihedral_degrees, tet_min_dihedral_angle(p) * 180 / std::numbers::pi);
    out.add_cell(CellType::Tet4, ids, options.kernel);
  }
  if (tg.tets.empty()) throw InternalError("tet mesher: TetGen returned no tet");

  // The result's boundary must be exactly the given facets: each a face of one cell, every other
  // cell face shared by two cells.
  // (Every cell face's key, sorted: equal keys side by side.)
  std::vector<FacetKey> keys;
  keys.reserve(4 * out.num_cells() + pyramids.size());
  for (std::size_t c = 0; c < out.num_cells(); ++c) {
    const auto ids = out.cell(c);
    for (const LocalFacet& lf : local_facets(out.cell_types[c])) {
      std::array<int, 4> g{};
      for (int k = 0; k < lf.n; ++k) g[static_cast<std::size_t>(k)] = ids[static_cast<std::size_t>(lf.v[static_cast<std::size_t>(k)])];
      keys.push_back(facet_key(std::span<const int>(g.data(), static_cast<std::size_t>(lf.n))));
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<FacetKey> once;  // the keys of one cell's face only, sorted
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i > 2) throw InternalError("tet mesher: a face is shared by " + std::to_string(j - i) + " cells");
    if (j - i == 1) once.push_back(keys[i]);
    i = j;
  }
  const std::size_t boundary_faces = once.size();
  for (std::size_t f = 0; f < out.num_facets(); ++f)
    if (!std::binary_search(once.begin(), once.end(), facet_key(out.facet(f))))
      throw InternalError("tet mesher: TetGen did not keep boundary facet " + std::to_string(f));
  if (boundary_faces != out.num_facets())
    throw InternalError("tet mesher: the tets have " + std::to_string(boundary_faces) + " boundary faces for " +
                        std::to_string(out.num_facets()) + " boundary facets");

  st.tets = tg.tets.size();
  st.pyramids = pyramids.size();
  st.boundary_nodes = nb;
  st.added_nodes = out.nodes.size() - nb;
  st.tetgen_seconds = tetgen_seconds;
  st.seconds = seconds_since(t0);
  if (stats) *stats = st;
  return out;
}

Mesh solid_boundary_mesh(const Solid& solid) {
  Mesh m;
  m.dimension = 3;
  m.nodes = solid.boundary.nodes;
  if (solid.boundary.triangle_face.size() != solid.boundary.triangles.size())
    throw InvalidArgument("tet mesher: solid boundary has " + std::to_string(solid.boundary.triangle_face.size()) +
                          " face ids for " + std::to_string(solid.boundary.triangles.size()) + " triangles");
  for (std::size_t t = 0; t < solid.boundary.triangles.size(); ++t)
    m.add_facet(CellType::Tri3, solid.boundary.triangles[t], solid.boundary.triangle_face[t]);
  return m;
}

Mesh mesh_solid_tets(const Solid& solid, double size, const TetMeshOptions& options, TetMeshStats* stats) {
  if (!(size > 0) || !std::isfinite(size)) throw InvalidArgument("tet mesher: size must be > 0, got " + fmt(size));
  TetMeshOptions o = options;
  o.size = size;
  try {
    return mesh_volume_tets(solid_boundary_mesh(solid), o, stats);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (solid " + std::to_string(solid.id) +
                     (solid.source.empty() ? "" : " of " + solid.source) + ")");
  }
}

}  // namespace medmesh::meshing
