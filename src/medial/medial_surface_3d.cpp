// The medial surface of a solid by the domain-Delaunay approach of Sheehy, Armstrong & Robinson,
// "Shape description by medial surface construction" (IEEE TVCG 2(1), 1996):
//   1. sample the boundary, each sample tagged with its object face, at a spacing adapted to the
//      local size (a coarse pass estimates the local medial radius from the Voronoi poles, the
//      final pass adds samples to its own, each boundary triangle at a spacing proportional to
//      that radius, bounded by the step), samples snapped onto the exact surface;
//   2. the Delaunay triangulation of the samples (CGAL: the coarse pass's, then the final pass's
//      samples added as one range, which CGAL sorts spatially);
//   3. the inner Voronoi vertices (tetrahedron circumcentres inside the solid) get the set of
//      object faces of their four samples: two faces = a point of a medial face (sheet), three = of
//      a medial edge, four = a medial vertex; one curved face whose samples surround the centre =
//      a degenerate touch (a cylinder's axis, a sphere's centre, a torus's core circle);
//   4. every such point that the result keeps is refined onto the exact equidistant locus of its
//      defining faces with closest-point queries (Newton's method on the distance differences), so
//      that the accuracy does not depend on the sampling (the points inside sheets, most of which
//      coarsening drops, only once 5 has kept them);
//   5. medial faces are the Voronoi facets dual to Delaunay edges between samples of two faces,
//      grouped by face pair and connectivity; medial edges are the chains of Voronoi edges dual to
//      Delaunay triangles with three faces; their ends and the four-face points are the vertices.
// CGAL stays in this file.
#include "medial/medial_surface_3d.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Dense>
#include <boost/container/small_vector.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <exception>
#include <map>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include <omp.h>

#include "core/errors.hpp"
#include "core/union_find.hpp"
#include "geometry/curve_order.hpp"
#include "geometry/point_grid.hpp"
#include "medial/degenerate_edges_3d.hpp"

namespace medmesh {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using DT = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Sample {
  Vec3 p, n;     // snapped point and outward normal
  int face = -1; // object face id
  int tri = -1;  // boundary triangle it came from
};

Point to_cgal(const Vec3& v) { return Point(v.x, v.y, v.z); }
Vec3 from_cgal(const Point& p) { return {p.x(), p.y(), p.z()}; }

// ------------------------------------------------------------------------------------------------
// Sampling

/// Where sample_boundary puts samples besides its grids.
struct SamplingRule {
  bool nodes = true;     ///< one per mesh node
  double place_as = 0;   ///< feature-edge points pushed as at this spacing (0: the triangle's)
  double nested_in = 0;  ///< if > 0: no point where a pass at this spacing everywhere has one (it has run)
};

/// Points strictly inside a mesh edge of length `len` at spacing s: at i / n, 0 < i < n.
int edge_divisions(double len, double s) { return static_cast<int>(std::ceil(len / s - 1e-9)); }
/// A triangle's interior grid at spacing s: points at (i / n, j / n), i, j >= 1, i + j < n; about
/// one point per spacing squared (the grid has n^2 / 2 points), and not much sparser than the
/// spacing along the longest side `len`.
int grid_divisions(double area, double len, double s) {
  return static_cast<int>(std::ceil(std::max(std::sqrt(2 * area) / s, len / (1.5 * s)) - 1e-9));
}

/// Boundary samples: one per mesh node, points along mesh edges and inside triangles at each
/// triangle's spacing. Points on feature edges (between two object faces) are moved a little into
/// each side's triangle, so that every sample belongs to exactly one face. If `node_sample` is
/// given, it gets the index of each mesh node's first sample (-1: a node no triangle uses).
/// \pre with rule.nested_in, every spacing is at most rule.nested_in
std::vector<Sample> sample_boundary(const Solid& solid, const std::vector<double>& spacing, std::vector<int>* node_sample = nullptr,
                                    const SamplingRule& rule = {}) {
  const BoundaryMesh& m = solid.boundary;
  const std::size_t nt = m.triangles.size();
  // Mesh edges: (a, b) with a < b -> triangles.
  std::unordered_map<std::uint64_t, std::array<int, 2>> edge_tris;
  edge_tris.reserve(nt * 2);
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)); };
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = edge_tris.try_emplace(key(m.triangles[t][k], m.triangles[t][(k + 1) % 3]), std::array<int, 2>{static_cast<int>(t), -1});
      if (!fresh) it->second[1] = static_cast<int>(t);
    }
  std::vector<char> feature_node(m.nodes.size(), 0);
  std::vector<int> node_face(m.nodes.size(), -1);
  for (std::size_t t = 0; t < nt; ++t)
    for (int a : m.triangles[t]) {
      if (node_face[a] == -1) node_face[a] = m.triangle_face[t];
      else if (node_face[a] != m.triangle_face[t]) feature_node[a] = 1;
    }
  std::vector<Vec3> centroid(nt);
  for (std::size_t t = 0; t < nt; ++t)
    centroid[t] = (m.nodes[m.triangles[t][0]] + m.nodes[m.triangles[t][1]] + m.nodes[m.triangles[t][2]]) / 3.0;

  std::vector<Sample> out;
  auto push_inward = [&](Vec3 p, int t) {
    // Into triangle t by a quarter of its spacing (at most a quarter of the way to its centroid).
    Vec3 d = centroid[t] - p;
    double len = norm(d);
    double s = std::min(0.25 * (rule.place_as > 0 ? rule.place_as : spacing[t]), 0.25 * len);
    if (len > 0) p = p + d * (s / len);
    out.push_back({p, {}, m.triangle_face[t], static_cast<int>(t)});
  };
  // Nodes.
  std::vector<std::vector<int>> node_tris(m.nodes.size());
  for (std::size_t t = 0; t < nt; ++t)
    for (int a : m.triangles[t]) node_tris[a].push_back(static_cast<int>(t));
  if (node_sample) node_sample->assign(m.nodes.size(), -1);
  for (std::size_t a = 0; a < m.nodes.size() && rule.nodes; ++a) {
    if (node_tris[a].empty()) continue;
    if (node_sample) (*node_sample)[a] = static_cast<int>(out.size());
    if (!feature_node[a]) {
      out.push_back({m.nodes[a], {}, node_face[a], node_tris[a][0]});
      continue;
    }
    std::vector<int> done;
    for (int t : node_tris[a])
      if (std::find(done.begin(), done.end(), m.triangle_face[t]) == done.end()) {
        done.push_back(m.triangle_face[t]);
        push_inward(m.nodes[a], t);
      }
  }
  // Edges.
  for (const auto& [k, tris] : edge_tris) {
    int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xFFFFFFFFu);
    double s = spacing[tris[0]];
    if (tris[1] >= 0) s = std::min(s, spacing[tris[1]]);
    double len = dist(m.nodes[a], m.nodes[b]);
    int n = edge_divisions(len, s);
    if (n <= 1) continue;
    bool feature = tris[1] >= 0 && m.triangle_face[tris[0]] != m.triangle_face[tris[1]];
    // The nested pass's points along this edge (at i / nc): those within half a spacing are it.
    const int nc = rule.nested_in > 0 ? edge_divisions(len, rule.nested_in) : 0;
    for (int i = 1; i < n; ++i) {
      if (nc > 1) {
        const int ic = static_cast<int>(std::lround(static_cast<double>(i) * nc / n));
        if (ic >= 1 && ic < nc && std::fabs(static_cast<double>(i) / n - static_cast<double>(ic) / nc) < 0.5 / n) continue;
      }
      Vec3 p = m.nodes[a] + (m.nodes[b] - m.nodes[a]) * (static_cast<double>(i) / n);
      if (!feature) {
        out.push_back({p, {}, m.triangle_face[tris[0]], tris[0]});
      } else {
        push_inward(p, tris[0]);
        push_inward(p, tris[1]);
      }
    }
  }
  // Triangle interiors.
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3 &A = m.nodes[m.triangles[t][0]], &B = m.nodes[m.triangles[t][1]], &C = m.nodes[m.triangles[t][2]];
    double len = std::max({dist(A, B), dist(B, C), dist(C, A)});
    double area = 0.5 * norm(cross(B - A, C - A));
    int n = grid_divisions(area, len, spacing[t]);
    const int nc = rule.nested_in > 0 ? grid_divisions(area, len, rule.nested_in) : 0;
    for (int i = 1; i < n; ++i)
      for (int j = 1; i + j < n; ++j) {
        double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
        if (nc > 2) {  // the nested pass's grid point nearest (u, v)
          const int ic = static_cast<int>(std::lround(u * nc)), jc = static_cast<int>(std::lround(v * nc));
          if (ic >= 1 && jc >= 1 && ic + jc < nc && std::fabs(u - static_cast<double>(ic) / nc) < 0.5 / n &&
              std::fabs(v - static_cast<double>(jc) / nc) < 0.5 / n)
            continue;
        }
        out.push_back({A * (1 - u - v) + B * u + C * v, {}, m.triangle_face[t], static_cast<int>(t)});
      }
  }
  return out;
}

/// A reproducible pseudo-random number in [-1, 1) from an index (splitmix64).
double hash_unit(std::uint64_t i) {
  std::uint64_t z = i + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) / static_cast<double>(1ull << 52) - 1.0;
}

/// Snaps samples first ... end onto the exact faces (parallel; closest_point is thread-safe), after
/// a small reproducible jitter (by sample index; 0.15 of the triangle's spacing, or of `place_as`
/// if it is > 0): regular grids on opposite faces give cospherical sample sets whose nearly flat
/// tetrahedra have unstable circumcentres.
void snap_samples(const Solid& solid, std::vector<Sample>& samples, const std::vector<double>& spacing, int threads,
                  long first = 0, double place_as = 0) {
  std::exception_ptr failure;
  const long n = static_cast<long>(samples.size());
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (long i = first; i < n; ++i) {
    try {
      const double j = 0.15 * (place_as > 0 ? place_as : spacing[samples[i].tri]);
      Vec3 p = samples[i].p + Vec3{hash_unit(3 * i), hash_unit(3 * i + 1), hash_unit(3 * i + 2)} * j;
      SurfacePoint sp = solid.geometry->closest_point(samples[i].face, p);
      samples[i].p = sp.point;
      samples[i].n = sp.normal;
    } catch (...) {
#pragma omp critical(medial3d_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

/// f(0) ... f(n - 1) on `threads` threads, handed out `chunk` at a time (1 for a few big items).
template <class F>
void parallel_for(int threads, long n, F&& f, int chunk = 64) {
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, chunk) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    try {
      f(i);
    } catch (...) {
#pragma omp critical(medial3d_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

/// The indices 0 ... n - 1, largest `size(i)` first: handed out in that order, the big items
/// (sheets of many nodes) start first instead of last, and the threads finish together.
template <class Size>
std::vector<long> largest_first(long n, Size&& size) {
  std::vector<std::pair<std::size_t, long>> by_size(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) by_size[i] = {size(i), i};
  std::sort(by_size.begin(), by_size.end(), [](const auto& x, const auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
  std::vector<long> order(by_size.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = by_size[k].second;
  return order;
}

// ------------------------------------------------------------------------------------------------
// The triangulation and its inner Voronoi vertices

struct Cell {
  Vec3 c;              // circumcentre
  double R = 0;        // circumradius
  std::array<int, 4> labels{};  // distinct face ids, sorted
  int nlabels = 0;
  bool inner = false;
  // Refinement result.
  bool ok = false;
  Vec3 x;
  double r = 0;
  std::vector<TouchingPoint> touch;
};

struct Triangulation {
  DT dt;
  std::vector<DT::Cell_handle> cells;  // finite cells by index (cell info)
  std::vector<Cell> cell;
  // The finite cells' samples, copied out of CGAL's cells once: most traversals below read this
  // plain array instead of hopping through handles (the neighbours are read where needed: copying
  // them all costs a cache miss per neighbour).
  std::vector<std::array<int, 4>> cv;
  /// The index of cell c's k-th neighbour (-1: infinite).
  int neighbour(int c, int k) const { return cells[c]->neighbor(k)->info(); }
};

/// Adds samples first ... end to T's triangulation (empty or of the samples before `first`), each
/// with its index: one range, which CGAL sorts spatially.
void build_triangulation(const std::vector<Sample>& samples, Triangulation& T, std::size_t first = 0) {
  std::vector<std::pair<Point, int>> pts;
  pts.reserve(samples.size() - first);
  for (std::size_t i = first; i < samples.size(); ++i) pts.emplace_back(to_cgal(samples[i].p), static_cast<int>(i));
  T.dt.insert(pts.begin(), pts.end());
}

void classify_cells(const std::vector<Sample>& samples, Triangulation& T, const Solid& solid, int threads, bool sort = false) {
  T.cells.clear();
  for (auto c : T.dt.all_cell_handles()) {
    if (T.dt.is_infinite(c)) c->info() = -1;
    else T.cells.push_back(c);
  }
  const long n = static_cast<long>(T.cells.size());
  T.cv.resize(T.cells.size());
  if (sort) {
    // The cells by their lowest sample (a counting sort, stable: ties in CGAL's order). CGAL's
    // storage order, after the insertions, is scattered; the samples come face by face, and each
    // later step reads a cell's neighbours and the cells around its samples.
    std::vector<std::array<int, 4>> v(T.cells.size());
    std::vector<int> lowest(T.cells.size());
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < n; ++i) {
      for (int k = 0; k < 4; ++k) v[i][k] = T.cells[i]->vertex(k)->info();
      lowest[i] = *std::min_element(v[i].begin(), v[i].end());
    }
    // In `parts` ranges of cells, one per thread: each counts its cells per sample, then places
    // them after those of the same sample in the ranges before it (the order of one pass).
    const int parts = std::max(1, threads);
    const std::size_t ns = samples.size();
    auto range = [&](int t) { return std::pair<long, long>{n * t / parts, n * (t + 1) / parts}; };
    std::vector<std::vector<std::size_t>> at(parts, std::vector<std::size_t>(ns, 0));
#pragma omp parallel for schedule(static, 1) num_threads(parts)
    for (int t = 0; t < parts; ++t) {
      const auto [i0, i1] = range(t);
      for (long i = i0; i < i1; ++i) ++at[t][lowest[i]];
    }
    std::size_t next = 0;
    for (std::size_t smp = 0; smp < ns; ++smp)
      for (int t = 0; t < parts; ++t) {
        const std::size_t count = at[t][smp];
        at[t][smp] = next;
        next += count;
      }
    std::vector<DT::Cell_handle> by_sample(T.cells.size());
#pragma omp parallel for schedule(static, 1) num_threads(parts)
    for (int t = 0; t < parts; ++t) {
      const auto [i0, i1] = range(t);
      for (long i = i0; i < i1; ++i) {
        const std::size_t to = at[t][lowest[i]]++;
        by_sample[to] = T.cells[i];
        T.cv[to] = v[i];
      }
    }
    T.cells.swap(by_sample);
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < n; ++i) T.cells[i]->info() = static_cast<int>(i);
  T.cell.assign(T.cells.size(), Cell{});
  const double diag = solid.diagonal();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    auto ch = T.cells[i];
    if (!sort)
      for (int k = 0; k < 4; ++k) T.cv[i][k] = ch->vertex(k)->info();
    Cell& C = T.cell[i];
    const Sample* s[4];
    for (int k = 0; k < 4; ++k) s[k] = &samples[T.cv[i][k]];
    // The vertices' points are the samples' (to_cgal): read from the samples, not the vertices.
    Point cc = CGAL::circumcenter(to_cgal(s[0]->p), to_cgal(s[1]->p), to_cgal(s[2]->p), to_cgal(s[3]->p));
    C.c = from_cgal(cc);
    C.R = dist(C.c, s[0]->p);
    std::array<int, 4> l{s[0]->face, s[1]->face, s[2]->face, s[3]->face};
    std::sort(l.begin(), l.end());
    C.nlabels = static_cast<int>(std::unique(l.begin(), l.end()) - l.begin());
    C.labels = l;
    if (!std::isfinite(C.R) || C.R > diag) continue;
    bool in = true;
    for (int k = 0; k < 4 && in; ++k) in = dot(C.c - s[k]->p, s[k]->n) < 0;
    C.inner = in;
  }
}

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32) |
         static_cast<std::uint32_t>(std::max(a, b));
}

/// A Delaunay edge (sample pair `key`) with one cell and the indices of its ends there.
struct EdgeRef {
  std::uint64_t key;
  int cell;
  std::int8_t i, j;
  bool operator<(const EdgeRef& o) const { return key < o.key || (key == o.key && cell < o.cell); }
};

/// The samples' Delaunay neighbours in one array: those of sample v are list[start[v] .. start[v + 1]),
/// in increasing order.
struct Adjacency {
  std::vector<int> start, list;
  struct Range {
    const int *b, *e;
    const int* begin() const { return b; }
    const int* end() const { return e; }
    int operator[](std::size_t k) const { return b[k]; }
    std::size_t size() const { return static_cast<std::size_t>(e - b); }
  };
  Range operator()(int v) const { return {list.data() + start[v], list.data() + start[v + 1]}; }
};

/// The Delaunay graph of the finite cells: every sample's neighbours (`adjacency`) and, if
/// `edges` is given, every edge once, sorted by key, with its lowest cell. From the cells around
/// each sample, in parallel: each sample's neighbours are the other corners of its cells, the
/// first cell each appears in is the edge's lowest. (Listing the six vertex pairs of every cell
/// and sorting them moves four times the data; CGAL's edge iterator circulates around every edge.)
void delaunay_graph(const Triangulation& T, std::size_t ns, int threads, Adjacency& adjacency, std::vector<EdgeRef>* edges) {
  const auto& cv = T.cv;
  // The cells around each sample, in increasing order: `parts` ranges of cells, one per thread,
  // each counting and then filling its own slice of every sample's list (slices in cell order).
  const int parts = std::max(1, threads);
  const std::size_t nc = cv.size();
  auto cell_range = [&](int t) { return std::pair<std::size_t, std::size_t>{nc * t / parts, nc * (t + 1) / parts}; };
  std::vector<std::vector<int>> count(parts, std::vector<int>(ns, 0));
  parallel_for(parts, parts, [&](long t) {
    auto [c0, c1] = cell_range(static_cast<int>(t));
    for (std::size_t c = c0; c < c1; ++c)
      for (int k = 0; k < 4; ++k) ++count[t][cv[c][k]];
  }, 1);
  std::vector<std::size_t> first(ns + 1, 0);
  for (std::size_t v = 0; v < ns; ++v) {
    std::size_t at = first[v];
    for (int t = 0; t < parts; ++t) {
      const int n = count[t][v];
      count[t][v] = static_cast<int>(at - first[v]);  // now the slice's offset in v's list
      at += static_cast<std::size_t>(n);
    }
    first[v + 1] = at;
  }
  std::vector<int> around(first[ns]);
  parallel_for(parts, parts, [&](long t) {
    auto [c0, c1] = cell_range(static_cast<int>(t));
    std::vector<int>& fill = count[t];
    for (std::size_t c = c0; c < c1; ++c)
      for (int k = 0; k < 4; ++k) {
        const int v = cv[c][k];
        around[first[v] + static_cast<std::size_t>(fill[v]++)] = static_cast<int>(c);
      }
  }, 1);
  count.clear();
  // Each range of samples' neighbours and upper edges into its own buffers, joined in order.
  struct Near {
    int w, cell;
    std::int8_t i, j;
    bool operator<(const Near& o) const { return w < o.w; }
  };
  std::vector<std::vector<int>> part_list(parts), part_degree(parts);
  std::vector<std::vector<EdgeRef>> part_edges(parts);
  auto sample_range = [&](int t) { return std::pair<std::size_t, std::size_t>{ns * t / parts, ns * (t + 1) / parts}; };
  parallel_for(parts, parts, [&](long t) {
    auto [v0, v1] = sample_range(static_cast<int>(t));
    std::vector<int>& list = part_list[t];
    std::vector<int>& degree = part_degree[t];
    degree.reserve(v1 - v0);
    list.reserve(16 * (v1 - v0));
    if (edges) part_edges[t].reserve(8 * (v1 - v0));
    std::vector<int> seen(ns, -1);
    std::vector<Near> near;
    for (std::size_t v = v0; v < v1; ++v) {
      near.clear();
      const int vi = static_cast<int>(v);
      for (std::size_t q = first[v]; q < first[v + 1]; ++q) {
        const int c = around[q];
        int pv = 0;
        while (cv[c][pv] != vi) ++pv;
        for (int k = 0; k < 4; ++k) {
          const int w = cv[c][k];
          if (k == pv || seen[w] == vi) continue;
          seen[w] = vi;
          near.push_back({w, c, static_cast<std::int8_t>(std::min(pv, k)), static_cast<std::int8_t>(std::max(pv, k))});
        }
      }
      std::sort(near.begin(), near.end());
      degree.push_back(static_cast<int>(near.size()));
      for (const Near& n : near) {
        list.push_back(n.w);
        if (edges && n.w > vi) part_edges[t].push_back({pair_key(vi, n.w), n.cell, n.i, n.j});
      }
    }
  }, 1);
  adjacency.start.assign(ns + 1, 0);
  std::size_t total = 0, total_edges = 0;
  for (int t = 0; t < parts; ++t) total += part_list[t].size(), total_edges += part_edges[t].size();
  adjacency.list.clear();
  adjacency.list.reserve(total);
  for (int t = 0; t < parts; ++t) {
    const std::size_t v0 = sample_range(t).first;
    for (std::size_t k = 0; k < part_degree[t].size(); ++k)
      adjacency.start[v0 + k + 1] = adjacency.start[v0 + k] + part_degree[t][k];
    adjacency.list.insert(adjacency.list.end(), part_list[t].begin(), part_list[t].end());
  }
  if (edges) {
    edges->clear();
    edges->reserve(total_edges);
    for (int t = 0; t < parts; ++t) edges->insert(edges->end(), part_edges[t].begin(), part_edges[t].end());
  }
}

/// The sample nearest x by a greedy walk on the Delaunay graph from `from` (greedy routing on a
/// Delaunay graph always reaches the nearest site).
/// `at(i)` gives sample i's point.
template <class At>
int nearest_sample_by(At&& at, const Adjacency& adj, const Vec3& x, int from) {
  int cur = from;
  double dc = dist(at(cur), x);
  for (bool moved = true; moved;) {
    moved = false;
    for (int nb : adj(cur)) {
      double d = dist(at(nb), x);
      if (d < dc) dc = d, cur = nb, moved = true;
    }
  }
  return cur;
}
int nearest_sample(const std::vector<Sample>& samples, const Adjacency& adj, const Vec3& x, int from) {
  return nearest_sample_by([&](int i) -> const Vec3& { return samples[i].p; }, adj, x, from);
}

// ------------------------------------------------------------------------------------------------
// Refinement onto the exact equidistant loci

struct Refiner {
  const Solid& solid;
  double tol;       // convergence of the distance differences
  double max_move;  // a point that moves further than this was not near its locus

  SurfacePoint cp(int face, const Vec3& p) const { return solid.geometry->closest_point(face, p); }

  /// Moves x onto the points equidistant from the faces (2 to 4 of them): Newton's method on
  /// d_j(x) - d_0(x) = 0, least-norm steps (x moves across the locus, not along it).
  bool equidistant(const int* faces, int k, Vec3 x, Vec3& out, double& r, std::vector<TouchingPoint>* touch) const {
    const Vec3 x0 = x;
    std::array<SurfacePoint, 4> q;
    for (int it = 0; it < 30; ++it) {
      double d[4];
      Vec3 g[4];
      for (int j = 0; j < k; ++j) {
        q[j] = cp(faces[j], x);
        d[j] = q[j].distance;
        if (!(d[j] > 0)) return false;
        g[j] = (x - q[j].point) / d[j];
      }
      double err = 0;
      for (int j = 1; j < k; ++j) err = std::max(err, std::fabs(d[j] - d[0]));
      if (err < tol) {
        for (int j = 0; j < k; ++j)
          if (dot(x - q[j].point, q[j].normal) > 1e-9 * (1 + d[j])) return false;  // outside a face
        out = x;
        r = 0;
        for (int j = 0; j < k; ++j) r += d[j];
        r /= k;
        if (touch) {
          touch->clear();
          touch->reserve(static_cast<std::size_t>(k));
          for (int j = 0; j < k; ++j) touch->push_back({{EntityKind::Face, faces[j]}, q[j].point, q[j].u, q[j].v});
        }
        return true;
      }
      // At most 3 x 3: fixed maximum sizes keep the heap out of this inner loop.
      using Jac = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;
      using Sq = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
      Jac Jt(3, k - 1);
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> F(k - 1);
      for (int j = 1; j < k; ++j) {
        Vec3 row = g[j] - g[0];
        Jt.col(j - 1) << row.x, row.y, row.z;
        F(j - 1) = d[j] - d[0];
      }
      Sq JJt = Jt.transpose() * Jt;
      Eigen::LDLT<Sq> ldlt(JJt);
      if (ldlt.info() != Eigen::Success || std::fabs(JJt.determinant()) < 1e-12) return false;
      Eigen::Vector3d step = -Jt * ldlt.solve(F);
      x = x + Vec3{step(0), step(1), step(2)};
      if (!std::isfinite(x.x) || dist(x, x0) > max_move) return false;
    }
    return false;
  }

  /// Whether the ball (x, r), touching `face` at `first`, touches it round a circle through that
  /// point (a cylinder's axis) or all round (a sphere's centre), not at a few points only: a ball
  /// in an elliptic tube touches its one face on both sides at points all at distance r too (on a
  /// sheet between the face and itself, which is not produced), and no such ball lies on an axis.
  /// Some direction w normal to the first touch then reaches the face at x + r w (the circle's):
  /// the gap there, least over w (16 directions, then a golden-section search), within 1e-3 r.
  bool touches_round(int face, const Vec3& x, const Vec3& first, double r, double slack) const {
    const Vec3 d = normalized(first - x);
    const Vec3 u = normalized(cross(d, std::fabs(d.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0})), v = cross(d, u);
    const double kPi = 3.14159265358979323846;
    auto gap = [&](double phi) { return cp(face, x + (u * std::cos(phi) + v * std::sin(phi)) * r).distance; };
    const double ok = 1e-3 * r + slack;
    double best = INFINITY, at = 0;
    for (int k = 0; k < 16; ++k) {
      const double g = gap(k * kPi / 16);
      if (g < best) best = g, at = k * kPi / 16;
      if (best <= ok) return true;
    }
    double a = at - kPi / 16, b = at + kPi / 16;
    const double ratio = 0.5 * (std::sqrt(5.0) - 1);
    double c1 = b - ratio * (b - a), c2 = a + ratio * (b - a), g1 = gap(c1), g2 = gap(c2);
    for (int it = 0; it < 16 && std::min(g1, g2) > ok; ++it) {
      if (g1 < g2) {
        b = c2, c2 = c1, g2 = g1;
        c1 = b - ratio * (b - a), g1 = gap(c1);
      } else {
        a = c1, c1 = c2, g1 = g2;
        c2 = a + ratio * (b - a), g2 = gap(c2);
      }
    }
    return std::min(g1, g2) <= ok;
  }

  /// A ball touching one curved face at several points around it (a cylinder's axis, a sphere's
  /// centre): least-squares fit of centre and radius to the touch points, which are updated by
  /// closest-point queries towards each of them; a small pull towards the current centre fixes the
  /// directions the touches leave free (along a cylinder's axis).
  bool degenerate(int face, const std::vector<Vec3>& hints, Vec3 x, Vec3& out, double& r,
                  std::vector<TouchingPoint>* touch) const {
    const Vec3 x0 = x;
    std::vector<SurfacePoint> q(hints.size());
    std::vector<Vec3> h = hints;
    for (int it = 0; it < 40; ++it) {
      for (std::size_t i = 0; i < h.size(); ++i) q[i] = cp(face, (x + h[i]) * 0.5);
      Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      const double eps = 1e-3 * static_cast<double>(h.size());
      for (const auto& s : q) {
        Eigen::Vector4d m3;
        // Rows of x + r m = q: [I m] (x, r) = q.
        Eigen::Matrix<double, 3, 4> M;
        M << 1, 0, 0, s.normal.x, 0, 1, 0, s.normal.y, 0, 0, 1, s.normal.z;
        A += M.transpose() * M;
        b += M.transpose() * Eigen::Vector3d(s.point.x, s.point.y, s.point.z);
      }
      for (int j = 0; j < 3; ++j) A(j, j) += eps;
      b(0) += eps * x.x;
      b(1) += eps * x.y;
      b(2) += eps * x.z;
      Eigen::Vector4d z = A.ldlt().solve(b);
      Vec3 nx{z(0), z(1), z(2)};
      if (!std::isfinite(nx.x) || dist(nx, x0) > max_move) return false;
      // A ball that is not near touching round after a few steps will not be (the rest of the
      // fit would be spent in vain: an elliptic tube's cells).
      if (it == 3) {
        const double rq = dist(nx, q[0].point);
        if (!touches_round(face, nx, q[0].point, rq, 0.05 * rq)) return false;
      }
      double moved = dist(nx, x);
      x = nx;
      for (std::size_t i = 0; i < h.size(); ++i) h[i] = q[i].point;
      if (moved < 0.1 * tol && it > 2) break;
    }
    // Every touch at the same distance, within tolerance.
    double lo = INFINITY, hi = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      q[i] = cp(face, (x + h[i]) * 0.5);
      double d = dist(x, q[i].point);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
      if (dot(x - q[i].point, q[i].normal) > 0) return false;
    }
    SurfacePoint c = cp(face, x);  // the true distance must not be shorter
    // Within the face's accuracy and a ten-thousandth of the radius too: a free-form cylinder
    // (a B-spline through circles, a sampled surface) is round only to those.
    const double slack = 10 * tol + 2 * solid.geometry->accuracy(face) + 1e-4 * lo;
    if (!(hi - lo < slack) || c.distance < lo - slack) return false;
    // Touches that all coincide are one touch (a ball that could grow: the fit has run into
    // the face, near a rim), as for two faces in the wedge of a concave edge.
    double spread = 0;
    for (std::size_t i = 0; i < q.size(); ++i)
      for (std::size_t j = i + 1; j < q.size(); ++j) spread = std::max(spread, dist(q[i].point, q[j].point));
    if (spread < 0.2 * lo) return false;
    if (!touches_round(face, x, q[0].point, lo, slack)) return false;
    out = x;
    r = c.distance;
    if (touch) {
      touch->clear();
      for (const auto& s : q) touch->push_back({{EntityKind::Face, face}, s.point, s.u, s.v});
    }
    return true;
  }
};

// ------------------------------------------------------------------------------------------------
// Small helpers

/// What a sheet node stands for: a sample near it (to start nearest-sample walks) and the cell
/// whose Voronoi vertex it is (-1: a point added by splitting an edge, -2: such a point not yet
/// refined).
struct NodeTag {
  int sample = -1;
  int cell = -1;
};

/// A sheet's triangulation under edge collapses (b moved onto a), for coarsen_sheet and
/// remove_sheet_nodes. Interior nodes move along any edge that passes the link condition (the
/// sheet stays a manifold); border nodes only along the border and where it runs straight (within
/// 20 degrees), so that the border keeps its course; nodes at non-manifold edges stay. No triangle
/// may turn by more than 45 degrees or degenerate.
class SheetCollapser {
 public:
  SheetCollapser(MedialFace& mf, double step)
      : mf_(mf), tris_(mf.triangles), step_(step), np_(static_cast<int>(mf.points.size())),
        tris_of_(np_), alive_(tris_.size(), 1), gone_(np_, 0), pinned_(np_, 0), border_(np_, 0),
        stamp_(np_, -1), stamp_b_(np_, -1) {
    for (std::size_t t = 0; t < tris_.size(); ++t)
      for (int v : tris_[t]) tris_of_[v].push_back(static_cast<int>(t));
    // Border edges have one triangle; a node with other than two of them, or at an edge of more
    // than two triangles, stays. Each edge (v, w), v < w, is counted at v over v's triangles.
    std::vector<int> border_edges(np_, 0), seen, count_of(np_, 0);
    for (int v = 0; v < np_; ++v) {
      seen.clear();
      for (int t : tris_of_[v])
        for (int w : tris_[t])
          if (w > v) {
            if (stamp_[w] != v) stamp_[w] = v, count_of[w] = 0, seen.push_back(w);
            ++count_of[w];
          }
      for (int w : seen) {
        if (count_of[w] == 1) ++border_edges[v], ++border_edges[w];
        else if (count_of[w] > 2) pinned_[v] = pinned_[w] = 1;
      }
    }
    for (int v = 0; v < np_; ++v) {
      if (border_edges[v] != 0 && border_edges[v] != 2) pinned_[v] = 1;
      border_[v] = border_edges[v] == 2;
    }
    std::fill(stamp_.begin(), stamp_.end(), -1);
  }

  int nodes() const { return np_; }
  bool gone(int v) const { return gone_[v]; }
  bool pinned(int v) const { return pinned_[v]; }
  const Vec3& P(int v) const { return mf_.points[v].p; }

  /// Calls f(w) for each live neighbour w > v of v, once each (\pre no two calls overlap).
  template <class F>
  void for_upper_neighbours(int v, F&& f) {
    for (int t : tris_of_[v]) {
      if (!alive_[t]) continue;
      for (int w : tris_[t])
        if (w > v && stamp_b_[w] != v) {
          stamp_b_[w] = v;
          f(w);
        }
    }
  }
  /// The live neighbours of v (each once).
  std::vector<int> neighbours(int v) {
    std::vector<int> out;
    ++turn_;
    for (int t : tris_of_[v])
      if (alive_[t])
        for (int w : tris_[t])
          if (w != v && stamp_[w] != turn_) stamp_[w] = turn_, out.push_back(w);
    return out;
  }
  /// Clears the marks of for_upper_neighbours.
  void reset_marks() { std::fill(stamp_b_.begin(), stamp_b_.end(), -1); }

  /// Moves node b onto node a if that keeps the sheet valid and no edge of a longer than max_edge
  /// (and, if `straight`, a border node only where the border runs straight).
  bool collapse(int b, int a, double max_edge, bool straight = true) {
    if (pinned_[b] || gone_[a] || gone_[b]) return false;
    opposite_.clear();
    int nt_b = 0;
    for (int t : tris_of_[b]) {
      if (!alive_[t]) continue;
      ++nt_b;
      const auto& tr = tris_[t];
      const bool has_a = tr[0] == a || tr[1] == a || tr[2] == a;
      if (has_a) {
        for (int w : tr)
          if (w != a && w != b) opposite_.push_back(w);
        continue;
      }
      std::array<int, 3> nt = tr;
      for (int& w : nt)
        if (w == b) w = a;
      Vec3 n0 = normal(tr), n1 = normal(nt);
      double l0 = norm(n0), l1 = norm(n1);
      if (!(l1 > 1e-12 * step_ * step_) || dot(n0, n1) < cos_max_turn_ * l0 * l1) return false;
      for (int w : nt)
        if (w != a && dist(P(w), P(a)) > max_edge) return false;
    }
    // An inner node along an edge of two triangles; a border node along the border (an edge of
    // one triangle), onto its one neighbour there, where the border runs on straight.
    const std::size_t sides = border_[b] ? 1 : 2;
    if (opposite_.size() != sides) return false;
    ++turn_;
    for (int t : tris_of_[a])
      if (alive_[t])
        for (int w : tris_[t]) stamp_[w] = turn_;
    nb_b_.clear();
    for (int t : tris_of_[b])
      if (alive_[t])
        for (int w : tris_[t])
          if (w != b && stamp_b_[w] != turn_) stamp_b_[w] = turn_, nb_b_.push_back(w);
    if (border_[b] && straight) {
      if (nt_b < 2) return false;
      int c = -1;  // b's other border neighbour: an edge with one triangle
      for (int w : nb_b_) {
        if (w == a) continue;
        int n = 0;
        for (int t : tris_of_[b])
          if (alive_[t] && (tris_[t][0] == w || tris_[t][1] == w || tris_[t][2] == w)) ++n;
        if (n == 1) c = w;
      }
      if (c < 0) return false;
      Vec3 u = P(b) - P(a), w = P(c) - P(b);
      if (dot(u, w) < cos_max_bend_ * norm(u) * norm(w)) return false;
    }
    std::size_t common = 0;
    for (int w : nb_b_)
      if (w != a && stamp_[w] == turn_) ++common;
    if (common != sides) return false;  // link condition
    for (int t : tris_of_[b]) {
      if (!alive_[t]) continue;
      auto& tr = tris_[t];
      if (tr[0] == a || tr[1] == a || tr[2] == a) {
        alive_[t] = 0;
        continue;
      }
      for (int& w : tr)
        if (w == b) w = a;
      tris_of_[a].push_back(t);
    }
    // a's list without its dead triangles: a node that absorbs many collapses would otherwise
    // scan ever more of them.
    auto& la = tris_of_[a];
    la.erase(std::remove_if(la.begin(), la.end(), [&](int t) { return !alive_[t]; }), la.end());
    gone_[b] = 1;
    return true;
  }

  /// Writes the live triangles and the nodes they use back into the sheet (and their tags).
  void compact(std::vector<NodeTag>& anchor) {
    std::vector<int> new_id(np_, -1);
    std::vector<MedialSample> pts;
    std::vector<NodeTag> anc;
    for (int v = 0; v < np_; ++v)
      if (!gone_[v]) {
        new_id[v] = static_cast<int>(pts.size());
        pts.push_back(mf_.points[v]);
        anc.push_back(anchor[v]);
      }
    std::vector<std::array<int, 3>> kept;
    for (std::size_t t = 0; t < tris_.size(); ++t)
      if (alive_[t]) kept.push_back({new_id[tris_[t][0]], new_id[tris_[t][1]], new_id[tris_[t][2]]});
    // Nodes no triangle uses any more are dropped too.
    std::vector<int> used(pts.size(), 0);
    for (const auto& t : kept)
      for (int v : t) used[v] = 1;
    std::vector<int> id2(pts.size(), -1);
    mf_.points.clear();
    anchor.clear();
    for (std::size_t v = 0; v < pts.size(); ++v)
      if (used[v]) {
        id2[v] = static_cast<int>(mf_.points.size());
        mf_.points.push_back(pts[v]);
        anchor.push_back(anc[v]);
      }
    for (auto& t : kept)
      for (int& v : t) v = id2[v];
    tris_ = std::move(kept);
  }

 private:
  Vec3 normal(const std::array<int, 3>& t) const { return cross(P(t[1]) - P(t[0]), P(t[2]) - P(t[0])); }

  MedialFace& mf_;
  std::vector<std::array<int, 3>>& tris_;
  double step_;
  int np_;
  // Small inline lists: a node has about six triangles, and a heap block each would cost more than
  // the collapses.
  std::vector<boost::container::small_vector<int, 8>> tris_of_;
  std::vector<char> alive_, gone_, pinned_, border_;
  // Neighbours by stamps (a node is a neighbour of v's ring if its stamp is v's turn).
  std::vector<int> stamp_, stamp_b_;
  std::vector<int> nb_b_, opposite_;
  int turn_ = 0;
  const double cos_max_turn_ = std::cos(3.14159265358979323846 / 4);
  const double cos_max_bend_ = std::cos(3.14159265358979323846 / 9);
};

/// Sorts (length, key) pairs with lengths in [0, max) as std::sort does (by length, then key), in
/// one pass into buckets of equal length ranges (about two pairs each) and a small sort in each:
/// the sheets' edge lists run to hundreds of thousands.
void sort_by_length(std::vector<std::pair<double, std::uint64_t>>& items, double max) {
  const std::size_t n = items.size();
  if (n < 64 || !(max > 0)) {
    std::sort(items.begin(), items.end());
    return;
  }
  const std::size_t nb = n / 2;
  const double scale = static_cast<double>(nb) / max;
  auto bucket = [&](double l) { return std::min(nb - 1, static_cast<std::size_t>(std::max(0.0, l * scale))); };
  std::vector<std::uint32_t> start(nb + 1, 0);
  for (const auto& it : items) ++start[bucket(it.first) + 1];
  for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
  std::vector<std::pair<double, std::uint64_t>> out(n);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& it : items) out[fill[bucket(it.first)]++] = it;
  }
  for (std::size_t b = 0; b < nb; ++b)
    if (start[b + 1] - start[b] > 1) std::sort(out.begin() + start[b], out.begin() + start[b + 1]);
  items.swap(out);
}

/// Coarsens a sheet's triangulation, whose nodes (Voronoi vertices) lie much closer than the
/// step, by collapsing edges shorter than half the step onto one of their ends (SheetCollapser's
/// rules): the nodes that stay are Voronoi vertices (exact medial points once refined) and no new
/// edge is longer than the step. (Edge-collapse simplification with a length criterion, as in
/// Hoppe et al., "Mesh optimization", SIGGRAPH 1993, without the energy.)
void coarsen_sheet(MedialFace& mf, std::vector<NodeTag>& anchor, double step) {
  SheetCollapser sc(mf, step);
  const int np = sc.nodes();
  for (int pass = 0; pass < 4; ++pass) {
    // The short edges, shortest first (ties by key: the result does not depend on the order
    // the triangles came in). Each edge of the live triangles once: (v, w), v < w.
    std::vector<std::pair<double, std::uint64_t>> edges;
    sc.reset_marks();
    for (int v = 0; v < np; ++v) {
      if (sc.gone(v)) continue;
      sc.for_upper_neighbours(v, [&](int w) {
        double l = dist(sc.P(v), sc.P(w));
        if (l < 0.5 * step && !(sc.pinned(v) && sc.pinned(w))) edges.push_back({l, pair_key(v, w)});
      });
    }
    sc.reset_marks();
    sort_by_length(edges, 0.5 * step);
    int done = 0;
    for (const auto& [l, key] : edges) {
      int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xFFFFFFFFu);
      if (sc.gone(a) || sc.gone(b)) continue;
      if (sc.collapse(b, a, step) || sc.collapse(a, b, step)) ++done;
    }
    if (done == 0) break;
  }
  sc.compact(anchor);
}

/// Removes the given nodes from a sheet's triangulation, each collapsed onto the nearest of its
/// neighbours that SheetCollapser allows (a border node also where the border bends: the node is
/// to go), with no edge longer than `max_edge`; those that cannot go at first are tried again
/// once others have gone. False (the sheet unchanged) if one of them cannot go at all.
bool remove_sheet_nodes(MedialFace& mf, std::vector<NodeTag>& anchor, const std::vector<int>& nodes, double step, double max_edge) {
  SheetCollapser sc(mf, step);
  std::vector<int> left = nodes, again;
  while (!left.empty()) {
    again.clear();
    for (int b : left) {
      if (sc.gone(b)) continue;
      std::vector<int> nb = sc.neighbours(b);
      std::sort(nb.begin(), nb.end(), [&](int x, int y) {
        const double dx = dist(sc.P(x), sc.P(b)), dy = dist(sc.P(y), sc.P(b));
        return dx < dy || (dx == dy && x < y);
      });
      bool done = false;
      for (int a : nb)
        if ((done = sc.collapse(b, a, max_edge, false))) break;
      if (!done) again.push_back(b);
    }
    if (again.size() == left.size()) return false;
    left.swap(again);
  }
  sc.compact(anchor);
  return true;
}

/// Splits the edges of a sheet's triangulation longer than `step` at their midpoints, longest
/// first (one split per triangle and round, at most 12 rounds). `place(a, b, sample, tag)` gives
/// the node at the midpoint of edge (a, b), or false if there is none (the edge stays long).
template <class Place>
void split_long_edges(MedialFace& mf, std::vector<NodeTag>& anchor, double step, Place&& place) {
  std::vector<std::uint64_t> unsplittable;  // long edges without a midpoint node
  for (int round = 0; round < 12; ++round) {
    // (long edge, triangle) pairs sorted by edge: the triangles of each edge are adjacent entries.
    std::vector<std::pair<std::uint64_t, int>> et;
    for (std::size_t t = 0; t < mf.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = mf.triangles[t][k], b = mf.triangles[t][(k + 1) % 3];
        if (dist(mf.points[a].p, mf.points[b].p) > step) et.push_back({pair_key(a, b), static_cast<int>(t)});
      }
    if (et.empty()) break;
    std::sort(et.begin(), et.end());
    struct LongEdge {
      double length;
      std::uint64_t key;
      std::size_t first, count;  // range in et
    };
    std::vector<LongEdge> long_edges;
    for (std::size_t i = 0; i < et.size();) {
      std::size_t j = i;
      while (j < et.size() && et[j].first == et[i].first) ++j;
      int a = static_cast<int>(et[i].first >> 32), b = static_cast<int>(et[i].first & 0xFFFFFFFFu);
      double l = dist(mf.points[a].p, mf.points[b].p);
      if (l > step && std::find(unsplittable.begin(), unsplittable.end(), et[i].first) == unsplittable.end())
        long_edges.push_back({l, et[i].first, i, j - i});
      i = j;
    }
    if (long_edges.empty()) break;
    std::sort(long_edges.begin(), long_edges.end(), [](const LongEdge& x, const LongEdge& y) { return x.length > y.length; });
    std::vector<char> touched(mf.triangles.size(), 0);
    for (const LongEdge& le : long_edges) {
      const std::uint64_t k = le.key;
      std::vector<int> ts;
      for (std::size_t q = le.first; q < le.first + le.count; ++q) ts.push_back(et[q].second);
      bool free = true;
      for (int t : ts) free = free && !touched[t];
      if (!free) continue;
      int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xFFFFFFFFu);
      MedialSample ms;
      NodeTag tag;
      if (!place(a, b, ms, tag)) {
        unsplittable.push_back(k);
        continue;
      }
      int mid = static_cast<int>(mf.points.size());
      mf.points.push_back(ms);
      anchor.push_back(tag);
      for (int t : ts) {
        touched[t] = 1;
        auto tri = mf.triangles[t];
        // Keep the orientation: replace b by mid in one half, a by mid in the other.
        auto t1 = tri, t2 = tri;
        for (int& v : t1)
          if (v == b) v = mid;
        for (int& v : t2)
          if (v == a) v = mid;
        mf.triangles[t] = t1;
        mf.triangles.push_back(t2);
        touched.push_back(1);
      }
    }
  }
}


}  // namespace

// ------------------------------------------------------------------------------------------------

double estimated_boundary_samples(const Solid& solid, double sample_step) {
  const double step = sample_step > 0 ? sample_step : default_sample_step(solid);
  if (!(step > 0)) return 0;
  // sample_boundary's count at the step everywhere: a sample per node, the points inside each
  // edge (every edge is on two triangles of the closed mesh: half per side) and inside each triangle.
  const BoundaryMesh& m = solid.boundary;
  double n = static_cast<double>(m.nodes.size());
  for (const auto& t : m.triangles) {
    const Vec3 &A = m.nodes[t[0]], &B = m.nodes[t[1]], &C = m.nodes[t[2]];
    const double len = std::max({dist(A, B), dist(B, C), dist(C, A)});
    const double g = grid_divisions(0.5 * norm(cross(B - A, C - A)), len, step);
    n += std::max(0.0, (g - 1) * (g - 2) / 2);
    for (double l : {dist(A, B), dist(B, C), dist(C, A)}) n += 0.5 * std::max(0, edge_divisions(l, step) - 1);
  }
  return n;
}

MedialObject compute_medial_surface(SolidPtr solid_ptr, const MedialSurfaceOptions& options, MedialSurfaceStats* stats) {
  if (!solid_ptr) throw InvalidArgument("compute_medial_surface: null solid");
  if (!solid_ptr->geometry) throw InvalidArgument("compute_medial_surface: solid without surface geometry");
  if (options.sample_step < 0) throw InvalidArgument("compute_medial_surface: negative sample_step");
  if (options.threads < 0) throw InvalidArgument("compute_medial_surface: negative threads");
  const Solid& solid = *solid_ptr;
  const BoundaryMesh& mesh = solid.boundary;
  if (mesh.triangles.empty() || mesh.triangle_face.size() != mesh.triangles.size())
    throw InvalidArgument("compute_medial_surface: solid without a tagged boundary mesh");
  const auto t_start = Clock::now();
  MedialSurfaceStats st;
  auto t_lap = t_start;
  auto lap = [&](const char* name) {  // one step of st.detail: the time since the last lap
    const auto now = Clock::now();
    st.detail.emplace_back(name, std::chrono::duration<double>(now - t_lap).count());
    t_lap = now;
  };
  const double diag = solid.diagonal();
  const double step = options.sample_step > 0 ? options.sample_step : default_sample_step(solid);
  const double tol = 1e-9 * diag;
  // Every parallel loop writes only its own items: the result does not depend on the count.
  const int threads = options.threads > 0 ? options.threads : std::max(1, omp_get_max_threads());
  auto progress = [&](const char* stage, double f) {
    if (options.progress) options.progress(stage, f);
  };

  // 1. Sampling: a coarse pass at twice the step estimates the local medial radius (the pole of
  // each sample: its farthest inner Voronoi vertex); the final pass samples each boundary triangle
  // at half that radius, bounded by the step and by a quarter of it, where the coarse pass has no
  // sample yet.
  auto t0 = Clock::now();
  progress("sampling", 0);
  const std::size_t nt = mesh.triangles.size();
  std::vector<double> spacing(nt, 2 * step);
  // The coarse samples stay in the final set, and the final triangulation is the coarse one with
  // the other samples added: the coarse pass costs no triangulation of its own. They are placed
  // (pushed off feature edges, jittered) as the final pass places its samples where its spacing is
  // the step, as on most of the boundary.
  std::vector<int> node_sample;
  SamplingRule coarse_rule;
  coarse_rule.place_as = step;
  std::vector<Sample> samples = sample_boundary(solid, spacing, &node_sample, coarse_rule);
  lap("coarse: sample points");
  snap_samples(solid, samples, spacing, threads, 0, coarse_rule.place_as);
  lap("coarse: snap");
  const std::size_t ncoarse = samples.size();
  st.counts.emplace_back("coarse samples", static_cast<long>(ncoarse));
  Triangulation T;
  {
    Triangulation& coarse = T;
    build_triangulation(samples, coarse);
    lap("coarse: triangulation");
    classify_cells(samples, coarse, solid, threads);
    std::vector<double> pole(samples.size(), 0);
    for (std::size_t i = 0; i < coarse.cells.size(); ++i) {
      if (!coarse.cell[i].inner) continue;
      for (int k = 0; k < 4; ++k) {
        int s = coarse.cv[i][k];
        pole[s] = std::max(pole[s], coarse.cell[i].R);
      }
    }
    // Radius at each triangle: the smallest pole among the samples nearest its corners and centroid
    // and their neighbours.
    // Each corner is shared by about six triangles: the nearest sample of each mesh node and the
    // poles around each sample are looked up once.
    lap("coarse: triangulation, cells, poles");
    Adjacency coarse_adj;
    delaunay_graph(coarse, samples.size(), threads, coarse_adj, nullptr);
    lap("coarse: adjacency");
    // In parallel, each walk from the node's own sample (a step or two away: greedy routing ends
    // at the nearest sample from any start), a centroid's from its first corner's.
    std::vector<int> node_nearest(mesh.nodes.size(), -1);
    {
      const long nn = static_cast<long>(mesh.nodes.size());
      parallel_for(threads, nn, [&](long a) {
        if (node_sample[a] >= 0) node_nearest[a] = nearest_sample(samples, coarse_adj, mesh.nodes[a], node_sample[a]);
      }, 1024);
    }
    const long ntri = static_cast<long>(nt), block = 1024;
    parallel_for(threads, (ntri + block - 1) / block, [&](long q) {
      std::vector<double> near;
      for (long t = q * block; t < std::min(ntri, (q + 1) * block); ++t) {
        near.clear();
        const auto& tr = mesh.triangles[t];
        const int found[4] = {node_nearest[tr[0]], node_nearest[tr[1]], node_nearest[tr[2]],
                              nearest_sample(samples, coarse_adj, (mesh.nodes[tr[0]] + mesh.nodes[tr[1]] + mesh.nodes[tr[2]]) / 3.0, node_nearest[tr[0]])};
        for (int smp : found) {
          if (smp < 0) continue;
          if (pole[smp] > 0) near.push_back(pole[smp]);
          for (int v : coarse_adj(smp))
            if (pole[v] > 0) near.push_back(pole[v]);
        }
        // The lower quartile: robust to the odd shallow pole next to an edge.
        double rho = INFINITY;
        if (!near.empty()) {
          std::nth_element(near.begin(), near.begin() + near.size() / 4, near.end());
          rho = near[near.size() / 4];
        }
        spacing[t] = std::isfinite(rho) ? std::clamp(0.5 * rho, 0.25 * step, step) : step;
      }
    }, 1);
    lap("coarse: spacing");
  }
  if (std::getenv("MEDMESH_DEBUG3D")) {
    std::map<int, int> hist;
    for (double x : spacing) hist[static_cast<int>(std::round(4 * x / step))]++;
    for (auto [k, n] : hist) std::fprintf(stderr, "spacing %.2f step: %d triangles\n", k / 4.0, n);
  }
  {
    SamplingRule rest;
    rest.nodes = false;
    rest.nested_in = 2 * step;
    std::vector<Sample> more = sample_boundary(solid, spacing, nullptr, rest);
    samples.insert(samples.end(), more.begin(), more.end());
    snap_samples(solid, samples, spacing, threads, static_cast<long>(ncoarse));
  }
  st.boundary_samples = static_cast<long>(samples.size());
  if (options.samples_out) {
    options.samples_out->clear();
    for (const Sample& s : samples) options.samples_out->push_back(s.p);
  }
  st.seconds_sampling = seconds_since(t0);
  lap("final sampling");

  // 2. Delaunay triangulation.
  t0 = Clock::now();
  progress("delaunay", 0);
  build_triangulation(samples, T, ncoarse);
  st.seconds_delaunay = seconds_since(t0);
  lap("delaunay");

  // 3. Inner Voronoi vertices and their defining faces.
  t0 = Clock::now();
  progress("grouping", 0);
  classify_cells(samples, T, solid, threads, true);
  const long ncell = static_cast<long>(T.cells.size());
  lap("cells");
  // One-face cells whose samples face each other (normals more than 120 degrees apart): the ball
  // touches that face around a curve or at a circle (a cylinder's axis, a sphere's centre).
  std::vector<char> degenerate(ncell, 0);
  for (long i = 0; i < ncell; ++i) {
    Cell& C = T.cell[i];
    if (!C.inner || C.nlabels != 1) continue;
    double lo = 1;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        lo = std::min(lo, dot(samples[T.cv[i][a]].n, samples[T.cv[i][b]].n));
    degenerate[i] = lo < -0.5;
  }
  // Degenerate cells crowd along an axis or at a centre, and 5c below keeps about one point per
  // half step of them: only the first cell of each cube of a quarter step (by circumcentre, per
  // face) is refined; the others are its followers (their neighbours still count in 5c).
  std::vector<int> leader(ncell, -1);
  {
    std::map<std::array<long long, 4>, int> first;
    const double h = 0.25 * step;
    for (long i = 0; i < ncell; ++i) {
      if (!degenerate[i]) continue;
      const Vec3& c = T.cell[i].c;
      std::array<long long, 4> key{static_cast<long long>(std::floor(c.x / h)), static_cast<long long>(std::floor(c.y / h)),
                                   static_cast<long long>(std::floor(c.z / h)), T.cell[i].labels[0]};
      leader[i] = first.try_emplace(key, static_cast<int>(i)).first->second;
    }
  }
  st.seconds_grouping = seconds_since(t0);
  lap("degenerate cells");

  // 4. Refinement (parallel).
  t0 = Clock::now();
  progress("refinement", 0);
  Refiner ref{solid, tol, 4 * step};
  // Sample adjacency, for the empty-ball checks below (CGAL's own traversals mark cells: not
  // thread-safe).
  std::vector<EdgeRef> dedges;
  Adjacency adjacent_of;
  delaunay_graph(T, samples.size(), threads, adjacent_of, &dedges);
  lap("delaunay edges, adjacency");
  // The samples' faces and points side by side: the scans below mostly meet samples of the cell's
  // own faces, and skip them without loading the whole sample; the walks read only points.
  std::vector<int> face_of(samples.size());
  std::vector<Vec3> point_of(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) face_of[k] = samples[k].face, point_of[k] = samples[k].p;
  // Each sample's neighbours on other faces than its own, in the order of adjacent_of: the scans
  // of a cell's corners below skip the cell's own faces, and most samples, inside a face, have
  // none (same answers, a fraction of the reads).
  Adjacency foreign_of;
  {
    const long ns = static_cast<long>(samples.size());
    foreign_of.start.assign(static_cast<std::size_t>(ns) + 1, 0);
    parallel_for(threads, ns, [&](long v) {
      int n = 0;
      for (int nb : adjacent_of(static_cast<int>(v))) n += face_of[nb] != face_of[v];
      foreign_of.start[v + 1] = n;
    }, 1024);
    for (long v = 0; v < ns; ++v) foreign_of.start[v + 1] += foreign_of.start[v];
    foreign_of.list.resize(static_cast<std::size_t>(foreign_of.start[ns]));
    parallel_for(threads, ns, [&](long v) {
      int* out = foreign_of.list.data() + foreign_of.start[v];
      for (int nb : adjacent_of(static_cast<int>(v)))
        if (face_of[nb] != face_of[v]) *out++ = nb;
    }, 1024);
  }
  auto nearest_sample = [&](const Vec3& x, int start) {
    return nearest_sample_by([&](int i) -> const Vec3& { return point_of[i]; }, adjacent_of, x, start);
  };
  // Whether the ball (x, r) is empty of the boundary: exact distances to the faces of the samples
  // around the one nearest x (a face nearer than r passes within a spacing of one of them).
  // The `nknown` faces at `known` are those x was refined to be at distance r from: not asked.
  auto ball_is_empty = [&](const Vec3& x, double r, int start, const int* known, int nknown) {
    int s = nearest_sample(x, start);
    int checked[24], n = nknown;
    std::copy(known, known + nknown, checked);
    auto check = [&](int face) {
      if (std::find(checked, checked + n, face) != checked + n) return true;
      if (n < 24) checked[n++] = face;
      return solid.geometry->closest_point(face, x).distance >= r - 1e-6 * diag;
    };
    if (!check(face_of[s])) return false;
    for (int nb : adjacent_of(s))
      if (!check(face_of[nb])) return false;
    return true;
  };
  // The refined ball must be empty of samples: a sample of another face inside it (among the
  // neighbours of the cell's samples) means that face is one of its defining faces too (refine
  // again with it), or that the point is not medial (drop it).
  // Faces with a sample within half a step outside the ball are checked exactly too: between its
  // samples a face can come closer than they do.
  // -1: none. -2: the refined point is outside the solid: a face as near as the ball's radius
  // has it on its outer side, along its normal (a nearest boundary point sees the inside along
  // its inward normal). The rims of trimmed faces can be equidistant from a point outside: the
  // centre of a sphere cut from a cube's corner is as far from the three planes' rims as from the
  // sphere, and its ball is empty (all outside).
  auto intruder = [&](long i) {
    const Cell& C = T.cell[i];
    const int* lb = C.labels.data();
    int checked[16], nchecked = 0;
    bool outside = false;
    auto intrudes = [&](int nb) {
      const int face = face_of[nb];
      if (std::find(lb, lb + C.nlabels, face) != lb + C.nlabels) return false;
      if (dist(point_of[nb], C.x) >= C.r + 0.5 * step) return false;
      if (std::find(checked, checked + nchecked, face) != checked + nchecked) return false;
      if (nchecked < 16) checked[nchecked++] = face;
      const SurfacePoint q = solid.geometry->closest_point(face, C.x);
      if (q.distance <= C.r * (1 + 1e-3) + tol && dot(C.x - q.point, q.normal) > 0.99 * q.distance) outside = true;
      return outside || q.distance < C.r * (1 - 1e-4) - tol;
    };
    for (int k = 0; k < 4; ++k)
      for (int nb : foreign_of(T.cv[i][k]))  // the corner's own face is one of the cell's
        if (intrudes(nb)) return outside ? -2 : face_of[nb];
    // The refined point may have moved away from the cell's samples: the samples around the one
    // nearest it too.
    const int near = nearest_sample(C.x, T.cv[i][0]);
    // A corner of the cell: it and its neighbours were all asked above.
    if (std::find(T.cv[i].begin(), T.cv[i].end(), near) != T.cv[i].end()) return -1;
    if (intrudes(near)) return outside ? -2 : face_of[near];
    for (int nb : adjacent_of(near))
      if (intrudes(nb)) return outside ? -2 : face_of[nb];
    return -1;
  };
  // Each cell's `ok`, mirrored in a byte per cell: the facet and chain scans read it in the
  // triangulation's order, and a byte array stays in cache where the 100-byte cells do not.
  std::vector<char> cell_ok(ncell, 0);
  // One cell onto the locus of its faces (with the faces whose samples intrude into its ball).
  // A two-face point whose two touches coincide lies in the wedge of a concave edge (one touch,
  // not medial): dropped.
  auto refine_cell = [&](long i) {
    Cell& C = T.cell[i];
    Refiner local = ref;
    local.max_move = std::max(4 * step, 2 * C.R);
    if (C.nlabels >= 2) {
      C.ok = local.equidistant(C.labels.data(), C.nlabels, C.c, C.x, C.r, &C.touch);
      for (int round = 0; round < 2 && C.ok; ++round) {
        int f = intruder(i);
        if (f == -2) C.ok = false;
        if (f < 0) break;
        if (C.nlabels >= 4) {
          C.ok = false;
          break;
        }
        C.labels[C.nlabels++] = f;
        std::sort(C.labels.begin(), C.labels.begin() + C.nlabels);
        C.ok = local.equidistant(C.labels.data(), C.nlabels, C.c, C.x, C.r, &C.touch);
      }
      if (C.ok && C.nlabels == 2 && dist(C.touch[0].point, C.touch[1].point) < 0.2 * C.r) C.ok = false;
    } else if (degenerate[i] && leader[i] == i) {
      std::vector<Vec3> hints;
      for (int k = 0; k < 4; ++k) hints.push_back(samples[T.cv[i][k]].p);
      C.ok = local.degenerate(C.labels[0], hints, C.c, C.x, C.r, &C.touch);
    }
    cell_ok[i] = C.ok;
  };
  // Most inner Voronoi vertices are inside sheets, several times closer than the step, and
  // coarsening (5a) drops most of them: those are refined only if they survive it. A two-face
  // cell waits ("provisional": ok, at its circumcentre) unless a third face may come into its
  // ball: the refinement tests the faces of samples within r + step / 2 of the refined point, so
  // the faces of samples within R + 3/4 step of the circumcentre are measured exactly, and the
  // cell waits if each is farther than R + step / 4 from it (the refinement moves a point by
  // much less: its samples lie on the faces). 5a refines the whole sheet of any provisional node
  // that then fails.
  std::vector<char> provisional(ncell, 0);
  parallel_for(threads, ncell, [&](long i) {
    const Cell& C = T.cell[i];
    if (!C.inner || C.nlabels != 2) return;
    const double reach = C.R + 0.75 * step;
    int near_faces[3], nnear = 0;
    for (int k = 0; k < 4; ++k)
      for (int nb : foreign_of(T.cv[i][k])) {  // the corner's own face is one of the two
        const int face = face_of[nb];
        if (face == C.labels[0] || face == C.labels[1]) continue;
        const double d = dist(point_of[nb], C.c);
        if (!(d < reach) || std::find(near_faces, near_faces + nnear, face) != near_faces + nnear) continue;
        if (d < C.R + 0.25 * step || nnear == 3) return;  // that face is near enough already; a crowded corner
        near_faces[nnear++] = face;
      }
    for (int k = 0; k < nnear; ++k)
      if (solid.geometry->closest_point(near_faces[k], C.c).distance < C.R + 0.25 * step) return;
    provisional[i] = 1;
  }, 512);
  lap("waiting test");
  parallel_for(threads, ncell, [&](long i) {
    Cell& C = T.cell[i];
    if (!C.inner) return;
    if (provisional[i]) {
      C.ok = true;
      cell_ok[i] = 1;
      C.x = C.c;
      C.r = C.R;
      return;
    }
    refine_cell(i);
  });
  st.seconds_refinement = seconds_since(t0);
  lap("refinement before coarsening");
  {
    long inner = 0, two = 0, waiting = 0;
    for (long i = 0; i < ncell; ++i) {
      inner += T.cell[i].inner;
      two += T.cell[i].inner && T.cell[i].nlabels == 2;
      waiting += provisional[i];
    }
    st.counts.emplace_back("cells", ncell);
    st.counts.emplace_back("inner cells", inner);
    st.counts.emplace_back("two-face inner cells", two);
    st.counts.emplace_back("waiting cells", waiting);
  }

  // 5. Assembly.
  t0 = Clock::now();
  progress("assembly", 0);
  MedialObject mo;
  mo.dimension = 3;
  mo.solid = solid_ptr;
  mo.tolerance = 1e-6 * diag;

  // 5a. Sheets: Voronoi facets dual to Delaunay edges between two faces, every vertex ok.
  struct Facet {
    int a, b;                // face ids, a < b
    int dedge;               // its Delaunay edge (index in dedges)
    std::size_t first = 0;   // its polygon: facet_cells[first .. first + count)
    int count = 0;
  };
  // Candidates: every vertex ok now. A provisional cell can only turn not ok later, so each
  // round below keeps the candidates whose vertices are all still ok. Built in blocks of edges
  // (in parallel), then joined in edge order.
  std::vector<Facet> candidates;
  std::vector<int> facet_cells;
  {
    const long block = 8192;
    const long nblocks = (static_cast<long>(dedges.size()) + block - 1) / block;
    std::vector<std::vector<Facet>> part(nblocks);
    std::vector<std::vector<int>> part_cells(nblocks);
    parallel_for(threads, nblocks, [&](long q) {
      std::vector<Facet>& out = part[q];
      std::vector<int>& cells = part_cells[q];
      const std::size_t end = std::min(dedges.size(), static_cast<std::size_t>((q + 1) * block));
      for (std::size_t e = static_cast<std::size_t>(q * block); e < end; ++e) {
        const EdgeRef& er = dedges[e];
        const int sa = T.cv[er.cell][er.i], sb = T.cv[er.cell][er.j];
        int fa = face_of[sa], fb = face_of[sb];
        if (fa == fb) continue;
        Facet F{std::min(fa, fb), std::max(fa, fb), static_cast<int>(e), cells.size(), 0};
        bool good = true;
        // Around the edge as CGAL's cell circulator goes (same start, same direction), on the arrays.
        int id = er.cell;
        do {
          if (id < 0 || !cell_ok[id]) {
            good = false;
            break;
          }
          cells.push_back(id);
          const auto& v = T.cv[id];
          const int i = static_cast<int>(std::find(v.begin(), v.end(), sa) - v.begin());
          const int j = static_cast<int>(std::find(v.begin(), v.end(), sb) - v.begin());
          id = T.neighbour(id, CGAL::Triangulation_utils_3::next_around_edge(i, j));
        } while (id != er.cell);
        F.count = static_cast<int>(cells.size() - F.first);
        if (!good || F.count < 3) {
          cells.resize(F.first);
          continue;
        }
        out.push_back(F);
      }
    }, 1);
    std::size_t nfacet = 0, ncells = 0;
    for (long q = 0; q < nblocks; ++q) nfacet += part[q].size(), ncells += part_cells[q].size();
    candidates.reserve(nfacet);
    facet_cells.reserve(ncells);
    for (long q = 0; q < nblocks; ++q) {
      const std::size_t offset = facet_cells.size();
      for (Facet F : part[q]) {
        F.first += offset;
        candidates.push_back(F);
      }
      facet_cells.insert(facet_cells.end(), part_cells[q].begin(), part_cells[q].end());
    }
  }
  // The cells of candidate f, as a range.
  auto cells_of = [&](int f) {
    const Facet& F = candidates[f];
    return Adjacency::Range{facet_cells.data() + F.first, facet_cells.data() + F.first + F.count};
  };
  lap("voronoi facets");
  std::vector<int> facets;                 // candidates in this round
  std::vector<int> sheet_of_facet;         // per candidate (-1: none)
  std::vector<std::vector<NodeTag>> point_tag;  // per sheet point: a sample near it, its cell
  std::vector<char> refined_late(ncell, 0);
  // Sheets that a round kept, by their first facet: the next round finds them unchanged (only
  // the cells of the sheets it redoes change).
  std::unordered_map<int, std::pair<MedialFace, std::vector<NodeTag>>> settled;
  std::vector<int> sheet_first;  // per sheet, its first facet (candidate index)
  std::unordered_set<int> split_late;  // sheets (first facets) whose long edges wait for refinement
  double late_seconds = 0;  // refinement of provisional cells, counted as refinement
  std::vector<std::vector<int>> node_scratch(threads, std::vector<int>(ncell, -1));  // cell -> node, per thread
  std::vector<char> redone;  // per sheet of the last round: built again in this one
  for (int round = 0;; ++round) {
    facets.clear();
    {
      std::vector<char> good(candidates.size(), 0);
      parallel_for(threads, static_cast<long>(candidates.size()), [&](long f) {
        bool g = true;
        for (int c : cells_of(static_cast<int>(f))) g = g && cell_ok[c];
        good[f] = g;
      }, 4096);
      for (std::size_t f = 0; f < candidates.size(); ++f)
        if (good[f]) facets.push_back(static_cast<int>(f));
    }
    const std::size_t nf = facets.size();
    // The facets to group: all in the first round; later only those of the sheets the last round
    // redid. (A provisional cell turning not ok only removes facets, and only the cells of the
    // redone sheets change: every other sheet comes out as it was, settled, and no facet of a
    // redone sheet can join it or a sheet the area test dropped.)
    const std::vector<int> sheet_before = std::move(sheet_of_facet);  // last round's, per candidate
    const std::vector<int> first_before = std::move(sheet_first);
    std::vector<int> regroup;  // positions in `facets`
    if (round == 0) {
      regroup.resize(nf);
      std::iota(regroup.begin(), regroup.end(), 0);
    } else {
      for (std::size_t k = 0; k < nf; ++k) {
        const int old = sheet_before[facets[k]];
        if (old >= 0 && redone[old]) regroup.push_back(static_cast<int>(k));
      }
    }
    const std::size_t nr = regroup.size();
    // Group by face pair and shared Voronoi vertices.
    UnionFind uf(nr);
    {
      // (cell, facet) pairs sorted by cell: facets of the same face pair at one cell are united.
      // A counting sort by cell (facets in increasing order within each cell, as a full sort).
      std::vector<std::size_t> start(ncell + 1, 0);
      for (int q : regroup)
        for (int c : cells_of(facets[q])) ++start[c + 1];
      for (long c = 0; c < ncell; ++c) start[c + 1] += start[c];
      std::vector<int> cf(start[ncell]);  // facet (position in `regroup`) per entry
      std::vector<std::size_t> fill(start.begin(), start.end() - 1);
      for (std::size_t q = 0; q < nr; ++q)
        for (int c : cells_of(facets[regroup[q]])) cf[fill[c]++] = static_cast<int>(q);
      for (long c = 0; c < ncell; ++c)
        for (std::size_t a = start[c]; a < start[c + 1]; ++a)
          for (std::size_t b = start[c]; b < a; ++b) {
            const Facet &A = candidates[facets[regroup[cf[a]]]], &B = candidates[facets[regroup[cf[b]]]];
            if (A.a == B.a && A.b == B.b) {
              uf.unite(cf[a], cf[b]);
              break;
            }
          }
    }
    // The new sheets ("pieces") numbered by their first facet; each piece's facets in order (a
    // counting sort), so that one array of node ids per cell serves every piece in turn.
    std::vector<int> piece_of(nr, -1), piece_first;
    {
      std::vector<int> piece_of_root(nr, -1);
      for (std::size_t q = 0; q < nr; ++q) {
        int& p = piece_of_root[uf.find(static_cast<int>(q))];
        if (p < 0) {
          p = static_cast<int>(piece_first.size());
          piece_first.push_back(facets[regroup[q]]);
        }
        piece_of[q] = p;
      }
    }
    const std::size_t np = piece_first.size();
    std::vector<std::size_t> first(np + 1, 0);
    for (std::size_t q = 0; q < nr; ++q) ++first[piece_of[q] + 1];
    for (std::size_t p = 0; p < np; ++p) first[p + 1] += first[p];
    std::vector<int> by_piece(nr);
    {
      std::vector<std::size_t> fill(first.begin(), first.end() - 1);
      for (std::size_t q = 0; q < nr; ++q) by_piece[fill[piece_of[q]]++] = regroup[q];
    }
    // Each piece's nodes and triangles (in parallel: a node id array per thread).
    std::vector<MedialFace> piece(np);
    std::vector<std::vector<NodeTag>> piece_tag(np);
    std::vector<double> piece_area(np, 0);
    const std::vector<long> big_first = largest_first(static_cast<long>(np), [&](long p) { return first[p + 1] - first[p]; });
    parallel_for(threads, static_cast<long>(np), [&](long q) {
      const long p = big_first[q];
      MedialFace& mf = piece[p];
      const Facet& F0 = candidates[piece_first[p]];
      mf.defining = {{EntityKind::Face, F0.a}, {EntityKind::Face, F0.b}};
      std::vector<int>& node_of_cell = node_scratch[omp_get_thread_num()];
      std::vector<int> used;
      auto at = [&](int c) {
        const Cell& C = T.cell[c];
        return provisional[c] ? MedialSample{C.c, C.R} : MedialSample{C.x, C.r};
      };
      auto node = [&](int c) {
        if (node_of_cell[c] < 0) {
          node_of_cell[c] = static_cast<int>(mf.points.size());
          used.push_back(c);
          mf.points.push_back(at(c));
          piece_tag[p].push_back({T.cv[c][0], c});
        }
        return node_of_cell[c];
      };
      for (std::size_t q = first[p]; q < first[p + 1]; ++q) {
        const auto cs = cells_of(facets[by_piece[q]]);
        int n0 = node(cs[0]);
        for (std::size_t k = 1; k + 1 < cs.size(); ++k) {
          int n1 = node(cs[k]), n2 = node(cs[k + 1]);
          if (n0 != n1 && n1 != n2 && n0 != n2) mf.triangles.push_back({n0, n1, n2});
        }
      }
      for (int c : used) node_of_cell[c] = -1;
      double area = 0;
      for (const auto& t : mf.triangles)
        area += 0.5 * norm(cross(mf.points[t[1]].p - mf.points[t[0]].p, mf.points[t[2]].p - mf.points[t[0]].p));
      piece_area[p] = area;
    }, 1);
    // The sheets: the settled ones (placeholders here, filled in from `settled` below) and the
    // pieces, in order of their first facets. Pieces of a few sample spacings are sampling noise
    // at corners (a real sheet spans at least the step): dropped.
    mo.faces.clear();
    point_tag.clear();
    sheet_first.clear();
    std::vector<int> sheet_of_old(first_before.size(), -1), sheet_of_piece(np, -1);
    {
      std::size_t i = 0, p = 0;
      auto next_old = [&] {
        while (i < first_before.size() && redone[i]) ++i;
      };
      next_old();
      while (i < first_before.size() || p < np) {
        if (p < np && piece_area[p] < 0.5 * step * step) {
          ++p;
          continue;
        }
        const bool take_old = p == np || (i < first_before.size() && first_before[i] < piece_first[p]);
        if (take_old) {
          sheet_of_old[i] = static_cast<int>(mo.faces.size());
          mo.faces.emplace_back();
          point_tag.emplace_back();
          sheet_first.push_back(first_before[i]);
          ++i;
          next_old();
        } else {
          sheet_of_piece[p] = static_cast<int>(mo.faces.size());
          mo.faces.push_back(std::move(piece[p]));
          point_tag.push_back(std::move(piece_tag[p]));
          sheet_first.push_back(piece_first[p]);
          ++p;
        }
      }
    }
    sheet_of_facet.assign(candidates.size(), -1);
    for (std::size_t k = 0; k < nf; ++k) {
      const int old = round == 0 ? -1 : sheet_before[facets[k]];
      if (old >= 0 && !redone[old]) sheet_of_facet[facets[k]] = sheet_of_old[old];
    }
    for (std::size_t q = 0; q < nr; ++q) sheet_of_facet[facets[regroup[q]]] = sheet_of_piece[piece_of[q]];
    lap("sheets");
    {
      long nodes = 0;
      for (const auto& f : mo.faces) nodes += static_cast<long>(f.points.size());
      st.counts.emplace_back("sheet nodes before coarsening", nodes);
    }
    // Coarsened on the provisional points, then the provisional nodes left are refined.
    const std::vector<long> big_sheets = largest_first(static_cast<long>(mo.faces.size()), [&](long f) { return mo.faces[f].points.size(); });
    parallel_for(threads, static_cast<long>(mo.faces.size()), [&](long q) {
      const long fi = big_sheets[q];
      auto it = settled.find(sheet_first[fi]);
      if (it == settled.end()) {
        MedialFace& mf = mo.faces[fi];
        std::vector<NodeTag>& tags = point_tag[fi];
        // Long edges (Voronoi facets are long where the sheet's faces meet at an angle) split
        // first, at midpoints refined later only if they survive coarsening (from the third
        // round on, after refinement, below: then every round ends the rebuilding).
        if (round < 2 && !split_late.count(sheet_first[fi]))
          split_long_edges(mf, tags, step, [&](int a, int b, MedialSample& out, NodeTag& tag) {
            out = {(mf.points[a].p + mf.points[b].p) * 0.5, 0.5 * (mf.points[a].r + mf.points[b].r)};
            tag = {tags[a].sample, -2};
            return true;
          });
        coarsen_sheet(mf, tags, step);
        return;
      }
      mo.faces[fi] = std::move(it->second.first);
      point_tag[fi] = std::move(it->second.second);
    }, 1);
    settled.clear();
    lap("split and coarsen");
    const auto t_late = Clock::now();
    std::vector<int> todo;
    std::vector<std::pair<int, int>> midpoints;  // (sheet, node) not yet refined
    for (std::size_t f = 0; f < point_tag.size(); ++f)
      for (std::size_t v = 0; v < point_tag[f].size(); ++v) {
        const NodeTag& t = point_tag[f][v];
        if (t.cell == -2) midpoints.push_back({static_cast<int>(f), static_cast<int>(v)});
        else if (t.cell >= 0 && provisional[t.cell] && !refined_late[t.cell]) todo.push_back(t.cell);
      }
    parallel_for(threads, static_cast<long>(todo.size()), [&](long k) { refine_cell(todo[k]); }, 16);
    for (int c : todo) refined_late[c] = 1;
    st.counts.emplace_back("refined after coarsening", static_cast<long>(todo.size()));
    st.counts.emplace_back("midpoints refined", static_cast<long>(midpoints.size()));
    std::vector<char> midpoint_ok(midpoints.size(), 0);
    parallel_for(threads, static_cast<long>(midpoints.size()), [&](long k) {
      MedialFace& mf = mo.faces[midpoints[k].first];
      NodeTag& tag = point_tag[midpoints[k].first][midpoints[k].second];
      MedialSample& ms = mf.points[midpoints[k].second];
      const int def[2] = {mf.defining[0].id, mf.defining[1].id};
      Refiner local = ref;
      local.max_move = step;
      MedialSample out;
      if (local.equidistant(def, 2, ms.p, out.p, out.r, nullptr) && ball_is_empty(out.p, out.r, tag.sample, def, 2)) {
        ms = out;
        tag.cell = -1;
        midpoint_ok[k] = 1;
      }
    }, 16);
    // A sheet with a provisional node that is not a two-face point after all is refined in full
    // and built again (its cells are then final); one with a midpoint off the sheet is built
    // again and split after refinement, where such an edge stays long. The others are settled.
    std::vector<char> refine_all(mo.faces.size(), 0), rebuild(mo.faces.size(), 0);
    for (std::size_t f = 0; f < mo.faces.size(); ++f)
      for (const NodeTag& t : point_tag[f])
        if (t.cell >= 0 && provisional[t.cell] && !(T.cell[t.cell].ok && T.cell[t.cell].nlabels == 2)) {
          refine_all[f] = rebuild[f] = 1;
          break;
        }
    // A midpoint off the sheet is collapsed onto a neighbour (as if that edge had not been
    // split); only if one cannot go is its sheet built again (a big sheet often has a few such
    // midpoints, at its border, and building it again costs more than the rest of its round).
    std::vector<std::vector<int>> off_sheet(mo.faces.size());
    for (std::size_t k = 0; k < midpoints.size(); ++k)
      if (!midpoint_ok[k]) off_sheet[midpoints[k].first].push_back(midpoints[k].second);
    parallel_for(threads, static_cast<long>(mo.faces.size()), [&](long f) {
      if (off_sheet[f].empty() || refine_all[f]) return;
      if (!remove_sheet_nodes(mo.faces[f], point_tag[f], off_sheet[f], step, 2 * step)) rebuild[f] = 1;
    }, 1);
    for (std::size_t f = 0; f < mo.faces.size(); ++f)
      if (!off_sheet[f].empty() && rebuild[f]) split_late.insert(sheet_first[f]);
    if (std::find(rebuild.begin(), rebuild.end(), 1) == rebuild.end()) {
      late_seconds += seconds_since(t_late);
      lap("refinement after coarsening");
      break;
    }
    for (std::size_t f = 0; f < mo.faces.size(); ++f)
      if (!rebuild[f]) settled[sheet_first[f]] = {std::move(mo.faces[f]), std::move(point_tag[f])};
    redone = rebuild;
    todo.clear();
    for (std::size_t k = 0; k < nf; ++k) {
      const int s = sheet_of_facet[facets[k]];
      if (s < 0 || !refine_all[s]) continue;
      for (int c : cells_of(facets[k]))
        if (provisional[c]) {
          provisional[c] = 0;
          if (!refined_late[c]) todo.push_back(c);
        }
    }
    std::sort(todo.begin(), todo.end());
    todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
    parallel_for(threads, static_cast<long>(todo.size()), [&](long k) { refine_cell(todo[k]); }, 16);
    for (int c : todo) refined_late[c] = 1;
    late_seconds += seconds_since(t_late);
    lap("refinement after coarsening");
    // Unreachable: from the third round on no edge is split before refinement, so a sheet is
    // built again only to be refined in full, and then has no provisional cells left.
    if (round > 3) throw InternalError("compute_medial_surface: sheets do not settle");
  }
  // The nodes at their refined points.
  for (std::size_t f = 0; f < mo.faces.size(); ++f)
    for (std::size_t v = 0; v < point_tag[f].size(); ++v) {
      const int c = point_tag[f][v].cell;
      if (c >= 0) mo.faces[f].points[v] = {T.cell[c].x, T.cell[c].r};
    }
  // The candidate facet of each Delaunay edge (-1: none). An edge is found from its samples
  // through the neighbour lists: the edges are in key order, those of lower sample v after the
  // edges_before[v] edges of lower samples, in the order of v's neighbours above v.
  std::vector<int> facet_of_dedge(dedges.size(), -1);
  for (int f : facets) facet_of_dedge[candidates[f].dedge] = f;
  std::vector<std::size_t> edges_before(samples.size() + 1, 0);
  auto upper_neighbours = [&](int v) {
    const auto r = adjacent_of(v);
    return std::pair<const int*, const int*>{std::upper_bound(r.begin(), r.end(), v), r.end()};
  };
  for (std::size_t v = 0; v < samples.size(); ++v) {
    const auto [b, e] = upper_neighbours(static_cast<int>(v));
    edges_before[v + 1] = edges_before[v] + static_cast<std::size_t>(e - b);
  }
  auto facet_of_samples = [&](int a, int b) {  // \pre a and b are Delaunay neighbours
    const int lo = std::min(a, b), hi = std::max(a, b);
    const auto [first, last] = upper_neighbours(lo);
    return facet_of_dedge[edges_before[lo] + static_cast<std::size_t>(std::lower_bound(first, last, hi) - first)];
  };

  // Edge lengths at most the step: split long edges at their midpoint, refined onto the sheet;
  // then collapse the short ones.
  const std::vector<long> big_sheets = largest_first(static_cast<long>(mo.faces.size()), [&](long f) { return mo.faces[f].points.size(); });
  parallel_for(threads, static_cast<long>(mo.faces.size()), [&](long q) {
    const long fi = big_sheets[q];
    MedialFace& mf = mo.faces[fi];
    std::vector<NodeTag>& anchor = point_tag[fi];
    int def[2] = {mf.defining[0].id, mf.defining[1].id};
    Refiner local = ref;
    local.max_move = step;
    const std::size_t points_before = mf.points.size();
    // A midpoint off the sheet (refinement fails, or its ball holds a third face: the edge cuts
    // across the sheet's border) is not added.
    split_long_edges(mf, anchor, step, [&](int a, int b, MedialSample& out, NodeTag& tag) {
      const Vec3 m = (mf.points[a].p + mf.points[b].p) * 0.5;
      if (!local.equidistant(def, 2, m, out.p, out.r, nullptr) || !ball_is_empty(out.p, out.r, anchor[a].sample, def, 2))
        return false;
      tag = {anchor[a].sample, -1};
      return true;
    });
    // Then no finer than the step either (the splits above add short edges).
    if (mf.points.size() > points_before) coarsen_sheet(mf, anchor, step);
  }, 1);

  lap("final split and coarsen");
  // 5b. Medial edges: chains of Voronoi edges dual to Delaunay triangles with three faces.
  // Chain graph per face triple; four-face cells are vertices.
  struct Link {
    int c0, c1;
    std::array<int, 3> triple;
    std::array<int, 3> sheets;  // sheet of each Delaunay edge of the triangle (or -1)
  };
  // Facets by cell index, each once (from its lower-index cell): CGAL's facet iterator orders
  // them by handle address, which differs between runs and made the chains run-dependent.
  // In blocks of cells (in parallel), joined in cell order.
  std::vector<Link> links;
  {
    const long block = 16384;
    const long nblocks = (ncell + block - 1) / block;
    std::vector<std::vector<Link>> part(nblocks);
    parallel_for(threads, nblocks, [&](long q) {
      for (long c = q * block; c < std::min(ncell, (q + 1) * block); ++c) {
        const int c0 = static_cast<int>(c);
        if (!cell_ok[c0]) continue;
        for (int i = 0; i < 4; ++i) {
          int s[3], k = 0;
          for (int j = 0; j < 4; ++j)
            if (j != i) s[k++] = T.cv[c0][j];
          std::array<int, 3> l{samples[s[0]].face, samples[s[1]].face, samples[s[2]].face};
          if (l[0] == l[1] || l[1] == l[2] || l[0] == l[2]) continue;
          const int c1 = T.neighbour(c0, i);
          if (c1 <= c0 || !cell_ok[c1]) continue;
          std::array<int, 3> sorted = l;
          std::sort(sorted.begin(), sorted.end());
          Link L{c0, c1, sorted, {-1, -1, -1}};
          for (int j = 0; j < 3; ++j) {
            const int f = facet_of_samples(s[j], s[(j + 1) % 3]);
            if (f >= 0) L.sheets[j] = sheet_of_facet[f];
          }
          part[q].push_back(L);
        }
      }
    }, 1);
    std::size_t n = 0;
    for (const auto& p : part) n += p.size();
    links.reserve(n);
    for (const auto& p : part) links.insert(links.end(), p.begin(), p.end());
  }
  // Cell -> its links, per triple.
  // (One array: a list per cell would be hundreds of thousands of empty vectors.)
  Adjacency links_of_cell;
  {
    links_of_cell.start.assign(static_cast<std::size_t>(ncell) + 1, 0);
    for (const Link& L : links) ++links_of_cell.start[L.c0 + 1], ++links_of_cell.start[L.c1 + 1];
    for (long c = 0; c < ncell; ++c) links_of_cell.start[c + 1] += links_of_cell.start[c];
    links_of_cell.list.resize(2 * links.size());
    std::vector<int> fill(links_of_cell.start.begin(), links_of_cell.start.end() - 1);
    for (std::size_t k = 0; k < links.size(); ++k) {
      links_of_cell.list[fill[links[k].c0]++] = static_cast<int>(k);
      links_of_cell.list[fill[links[k].c1]++] = static_cast<int>(k);
    }
  }
  std::vector<char> link_used(links.size(), 0);
  std::unordered_map<int, int> vertex_of_cell;
  auto vertex_at_cell = [&](int c) {
    auto [it, fresh] = vertex_of_cell.try_emplace(c, static_cast<int>(mo.vertices.size()));
    if (fresh) {
      MedialVertex v;
      v.point = T.cell[c].x;
      v.radius = T.cell[c].r;
      v.touching = T.cell[c].touch;
      for (const auto& t : v.touching) v.defining.push_back(t.entity);
      mo.vertices.push_back(std::move(v));
    }
    return it->second;
  };
  // A chain node: a cell with exactly two links of this triple (three-face cell in the middle).
  auto links_of = [&](int c, const std::array<int, 3>& triple) {
    std::vector<int> out;
    for (int k : links_of_cell(c))
      if (links[k].triple == triple) out.push_back(k);
    return out;
  };
  auto is_end = [&](int c, const std::array<int, 3>& triple) {
    return T.cell[c].nlabels != 3 || links_of(c, triple).size() != 2;
  };
  std::vector<std::vector<int>> edge_cells;  // cells along each medial edge
  std::vector<std::vector<int>> edge_sheets;
  auto trace = [&](int start, int first_link) {
    std::array<int, 3> triple = links[first_link].triple;
    std::vector<int> cells{start};
    std::vector<int> sheets;
    int c = start, k = first_link;
    for (;;) {
      link_used[k] = 1;
      for (int s : links[k].sheets)
        if (s >= 0) sheets.push_back(s);
      int next = links[k].c0 == c ? links[k].c1 : links[k].c0;
      cells.push_back(next);
      if (next == start || is_end(next, triple)) break;
      int nk = -1;
      for (int kk : links_of(next, triple))
        if (!link_used[kk]) nk = kk;
      if (nk < 0) break;
      c = next;
      k = nk;
    }
    std::sort(sheets.begin(), sheets.end());
    sheets.erase(std::unique(sheets.begin(), sheets.end()), sheets.end());
    edge_cells.push_back(std::move(cells));
    edge_sheets.push_back(std::move(sheets));
  };
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (link_used[k]) continue;
    const auto& L = links[k];
    if (is_end(L.c0, L.triple)) trace(L.c0, static_cast<int>(k));
    else if (is_end(L.c1, L.triple)) trace(L.c1, static_cast<int>(k));
  }
  for (std::size_t k = 0; k < links.size(); ++k)  // closed loops left
    if (!link_used[k]) trace(links[k].c0, static_cast<int>(k));

  // Medial edges from the chains; their ends become vertices (merged below by position).
  const double merge_tol = 1e-5 * diag;
  for (std::size_t e = 0; e < edge_cells.size(); ++e) {
    const auto& cells = edge_cells[e];
    MedialEdge me;
    me.kind = BisectorKind::Sampled;
    int triple_faces[3];
    // The defining faces: those the middle cells share (the triple).
    std::vector<int> common;
    const Cell& mid = T.cell[cells[cells.size() / 2]];
    for (int j = 0; j < mid.nlabels; ++j) common.push_back(mid.labels[j]);
    for (int c : cells) {
      if (T.cell[c].nlabels != 3) continue;
      std::vector<int> keep;
      for (int f : common)
        if (std::find(T.cell[c].labels.begin(), T.cell[c].labels.begin() + T.cell[c].nlabels, f) !=
            T.cell[c].labels.begin() + T.cell[c].nlabels)
          keep.push_back(f);
      common = keep;
    }
    if (common.size() != 3) continue;
    std::copy(common.begin(), common.end(), triple_faces);
    // A sample near the chain, to start the nearest-sample walks from.
    const int anchor = T.cv[cells[cells.size() / 2]][0];
    // The chain's points; inner ones whose ball holds another face are off the medial edge (the
    // refinement slid along the locus past a face it did not know): dropped.
    std::vector<int> kept_cells;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const int c = cells[i];
      const bool end = i == 0 || i + 1 == cells.size();
      if (!end && !ball_is_empty(T.cell[c].x, T.cell[c].r, T.cv[c][0], T.cell[c].labels.data(),
                                 T.cell[c].nlabels)) {
        continue;
      }
      const MedialSample s{T.cell[c].x, T.cell[c].r};
      if (!me.geometry.empty() && dist(me.geometry.back().p, s.p) < merge_tol && !end) continue;
      if (!me.geometry.empty() && dist(me.geometry.back().p, s.p) < merge_tol) me.geometry.pop_back();
      me.geometry.push_back(s);
    }
    // Drop back-steps (a sampling zig-zag after refinement onto the curve).
    for (bool changed = true; changed && me.geometry.size() > 2;) {
      changed = false;
      for (std::size_t i = 1; i + 1 < me.geometry.size(); ++i) {
        Vec3 a = me.geometry[i].p - me.geometry[i - 1].p, b = me.geometry[i + 1].p - me.geometry[i].p;
        if (dot(a, b) < 0) {
          me.geometry.erase(me.geometry.begin() + static_cast<long>(i));
          changed = true;
          break;
        }
      }
    }
    Refiner local = ref;
    local.max_move = step;
    // A point between two samples, refined onto the curve and checked; false if either fails
    // (it is left out: the polyline keeps only points of the medial edge).
    auto refined_point = [&](const Vec3& guess, MedialSample& out) {
      Vec3 x;
      double r;
      if (!local.equidistant(triple_faces, 3, guess, x, r, nullptr)) return false;
      if (!ball_is_empty(x, r, anchor, triple_faces, 3)) return false;
      out = {x, r};
      return true;
    };
    // Samples at most a step apart, refined onto the curve.
    std::vector<MedialSample> dense;
    for (std::size_t i = 0; i < me.geometry.size(); ++i) {
      if (i > 0) {
        const auto &a = me.geometry[i - 1], &b = me.geometry[i];
        int n = static_cast<int>(std::ceil(dist(a.p, b.p) / step - 1e-9));
        for (int j = 1; j < n; ++j) {
          double t = static_cast<double>(j) / n;
          MedialSample s;
          if (refined_point(a.p * (1 - t) + b.p * t, s)) dense.push_back(s);
        }
      }
      dense.push_back(me.geometry[i]);
    }
    me.geometry = std::move(dense);
    if (me.geometry.size() < 2) continue;
    me.v0 = vertex_at_cell(cells.front());
    me.v1 = vertex_at_cell(cells.back());
    // A chain that fades out (radius near zero) runs into a convex corner of the solid: end it
    // there, at radius 0, when an object vertex of all its three faces is that near (one end
    // only: the locus of three faces ends once at a corner they share).
    int corner_used = -1;
    for (int end = 0; end < 2; ++end) {
      const MedialSample& last = end == 0 ? me.geometry.front() : me.geometry.back();
      if (T.cell[end == 0 ? cells.front() : cells.back()].nlabels != 3 || last.r > 2 * step) continue;
      const SolidVertex* best = nullptr;
      for (const SolidVertex& sv : solid.vertices) {
        if (sv.id == corner_used || !(dist(sv.point, last.p) < 3 * last.r + step)) continue;
        bool shared = true;
        for (int f : triple_faces) {
          int fi = solid.face_index(f);
          shared = shared && fi >= 0 &&
                   std::find(solid.faces[fi].vertices.begin(), solid.faces[fi].vertices.end(), sv.id) !=
                       solid.faces[fi].vertices.end();
        }
        if (shared && (!best || dist(sv.point, last.p) < dist(best->point, last.p))) best = &sv;
      }
      if (!best) continue;
      corner_used = best->id;
      MedialVertex v;
      v.point = best->point;
      v.radius = 0;
      v.defining = {{EntityKind::Vertex, best->id}};
      v.touching = {{{EntityKind::Vertex, best->id}, best->point, 0, 0}};
      mo.vertices.push_back(std::move(v));
      int id = static_cast<int>(mo.vertices.size()) - 1;
      MedialSample corner{best->point, 0};
      const MedialSample from = last;
      int n = static_cast<int>(std::ceil(dist(from.p, corner.p) / step - 1e-9));
      std::vector<MedialSample> ext;
      for (int j = 1; j < n; ++j) {
        double t = static_cast<double>(j) / n;
        MedialSample s;
        if (refined_point(from.p * (1 - t) + corner.p * t, s)) ext.push_back(s);
      }
      ext.push_back(corner);
      if (end == 0) {
        std::reverse(ext.begin(), ext.end());
        me.geometry.insert(me.geometry.begin(), ext.begin(), ext.end());
        me.v0 = id;
      } else {
        me.geometry.insert(me.geometry.end(), ext.begin(), ext.end());
        me.v1 = id;
      }
    }
    for (int f : common) me.defining.push_back({EntityKind::Face, f});
    me.faces = edge_sheets[e];
    int id = static_cast<int>(mo.edges.size());
    mo.vertices[me.v0].edges.push_back(id);
    mo.vertices[me.v1].edges.push_back(id);
    for (int s : me.faces) mo.faces[s].edges.push_back(id);
    mo.edges.push_back(std::move(me));
  }
  // Lone four-face cells (not on a chain) are vertices too only if some sheet uses them; skip.

  lap("medial edges");
  // 5c. Degenerate touches of one face: components of adjacent degenerate cells collapse onto a
  // point (a vertex) or a curve (an edge).
  {
    std::vector<int> dcells;
    for (long i = 0; i < ncell; ++i)
      if (degenerate[i] && cell_ok[i]) dcells.push_back(static_cast<int>(i));
    std::unordered_map<int, std::vector<int>> followers;  // leader -> the cells it stands for
    for (long i = 0; i < ncell; ++i)
      if (leader[i] >= 0) followers[leader[i]].push_back(static_cast<int>(i));
    std::unordered_map<int, int> pos;
    for (std::size_t k = 0; k < dcells.size(); ++k) pos[dcells[k]] = static_cast<int>(k);
    // Components by proximity of the refined points (the cells along an axis are interleaved
    // with others, not adjacent to each other).
    UnionFind duf(dcells.size());
    {
      // A hash grid of cell size `link`; points that coincide (a sphere's centre) are united with
      // the first point of their grid cell only, so that this stays linear.
      const double link = 3 * step;
      PointGrid grid(link);
      for (std::size_t a = 0; a < dcells.size(); ++a) {
        const Cell& A = T.cell[dcells[a]];
        bool merged_close = false;
        grid.near(A.x, [&](int b) {
          const Cell& B = T.cell[dcells[b]];
          const double d = dist(A.x, B.x);
          if (A.labels[0] == B.labels[0] && d < link) {
            duf.unite(static_cast<int>(a), b);
            if (d < 0.25 * step) merged_close = true;
          }
        });
        if (!merged_close) grid.add(A.x, static_cast<int>(a));
      }
    }
    std::map<int, std::vector<int>> comps;
    for (std::size_t k = 0; k < dcells.size(); ++k) comps[duf.find(static_cast<int>(k))].push_back(dcells[k]);
    for (auto& [root, cs] : comps) {
      const int face = T.cell[cs[0]].labels[0];
      Vec3 mean{};
      for (int c : cs) mean = mean + T.cell[c].x;
      mean = mean / static_cast<double>(cs.size());
      double extent = 0;
      for (int c : cs) extent = std::max(extent, dist(T.cell[c].x, mean));
      if (extent < 0.5 * step) {
        // A point: the centre of a sphere-like touch. The cell nearest the mean carries it.
        int best = cs[0];
        for (int c : cs)
          if (dist(T.cell[c].x, mean) < dist(T.cell[best].x, mean)) best = c;
        MedialVertex v;
        v.point = T.cell[best].x;
        v.radius = T.cell[best].r;
        v.touching = T.cell[best].touch;
        v.defining = {{EntityKind::Face, face}};
        mo.vertices.push_back(std::move(v));
        continue;
      }
      if (cs.size() < 3) continue;
      // A curve: its points along their principal axis, or round their mean (geometry/curve_order.hpp).
      std::vector<Vec3> xs;
      for (int c : cs) xs.push_back(T.cell[c].x);
      const CurveOrder co = order_along_curve(xs, diag);
      const Vec3 ax = co.axis;
      std::vector<int> order;
      for (int i : co.order) order.push_back(cs[i]);
      bool closed = !co.straight;  // ordered by angle around the mean: a circle, or an arc once opened
      bool arc = false;
      // An arc, not a full circle (the core of a torus segment): its two ends lie far apart
      // (neighbours along it are within the components' link): it is opened there.
      if (closed && co.widest_gap > 3 * step) {
        std::rotate(order.begin(), order.begin() + static_cast<long>((co.gap_after + 1) % order.size()), order.end());
        closed = false;
        arc = true;
      }
      // Resample at about the step along the ordering: average the points in each bin.
      MedialEdge me;
      me.kind = BisectorKind::Sampled;
      me.defining = {{EntityKind::Face, face}};
      std::vector<MedialSample> pts;
      for (int c : order) pts.push_back({T.cell[c].x, T.cell[c].r});
      std::vector<MedialSample> geo{pts.front()};
      for (std::size_t i = 1; i < pts.size(); ++i)
        if (dist(pts[i].p, geo.back().p) >= 0.5 * step || i + 1 == pts.size()) geo.push_back(pts[i]);
      if (!closed) {
        // Extend each end to where another face is as near as this one (a cone's apex).
        std::vector<int> others;
        for (int lead : cs)
          for (int c : followers[lead])
            for (int j = 0; j < 4; ++j) {
              int nb = T.neighbour(c, j);
              if (nb < 0) continue;
              for (int l = 0; l < T.cell[nb].nlabels; ++l)
                if (T.cell[nb].labels[l] != face) others.push_back(T.cell[nb].labels[l]);
            }
        std::sort(others.begin(), others.end());
        others.erase(std::unique(others.begin(), others.end()), others.end());
        auto gap = [&](const Vec3& x, int* who) {
          double dl = solid.geometry->closest_point(face, x).distance, best = INFINITY;
          for (int f : others) {
            double d = solid.geometry->closest_point(f, x).distance;
            if (d < best) {
              best = d;
              if (who) *who = f;
            }
          }
          return best - dl;
        };
        for (int end = 0; end < 2; ++end) {
          Vec3 p = end == 0 ? geo.front().p : geo.back().p;
          Vec3 dir = end == 0 ? ax * -1.0 : ax;
          if (arc && geo.size() >= 2) {
            // An arc runs on along its end's tangent, not along the principal axis of the whole
            // arc (the chord of a quarter circle: the end went off the core by up to an eighth of
            // the tube's radius). The chord over the last samples (a step or two).
            const std::size_t k = std::min<std::size_t>(2, geo.size() - 1);
            const Vec3 t = end == 0 ? geo.front().p - geo[k].p : geo.back().p - geo[geo.size() - 1 - k].p;
            if (norm(t) > 0) dir = normalized(t);
          }
          if (others.empty()) continue;
          double a = -2 * step, b = 4 * step;
          double ga = gap(p + dir * a, nullptr), gb = gap(p + dir * b, nullptr);
          if (!(ga > 0 && gb < 0)) continue;
          for (int it = 0; it < 48; ++it) {
            double m = 0.5 * (a + b);
            (gap(p + dir * m, nullptr) > 0 ? a : b) = m;
          }
          int who = -1;
          Vec3 x = p + dir * (0.5 * (a + b));
          gap(x, &who);
          SurfacePoint sl = solid.geometry->closest_point(face, x), so = solid.geometry->closest_point(who, x);
          MedialSample s{x, sl.distance};
          // Replace samples beyond the new end.
          if (end == 0) {
            while (!geo.empty() && dot(geo.front().p - x, dir) > 0) geo.erase(geo.begin());
            geo.insert(geo.begin(), s);
          } else {
            while (!geo.empty() && dot(geo.back().p - x, dir) > 0) geo.pop_back();
            geo.push_back(s);
          }
          MedialVertex v;
          v.point = x;
          v.radius = sl.distance;
          v.defining = {{EntityKind::Face, face}, {EntityKind::Face, who}};
          v.touching = {{{EntityKind::Face, face}, sl.point, sl.u, sl.v}, {{EntityKind::Face, who}, so.point, so.u, so.v}};
          mo.vertices.push_back(std::move(v));
        }
      }
      // Points at most a step apart.
      std::vector<MedialSample> dense;
      for (std::size_t i = 0; i < geo.size(); ++i) {
        if (i > 0) {
          int n = static_cast<int>(std::ceil(dist(geo[i - 1].p, geo[i].p) / step - 1e-9));
          for (int j = 1; j < n; ++j) {
            double t = static_cast<double>(j) / n;
            dense.push_back({geo[i - 1].p * (1 - t) + geo[i].p * t, geo[i - 1].r * (1 - t) + geo[i].r * t});
          }
        }
        dense.push_back(geo[i]);
      }
      if (closed) {
        int n = static_cast<int>(std::ceil(dist(geo.back().p, geo.front().p) / step - 1e-9));
        for (int j = 1; j < n; ++j) {
          double t = static_cast<double>(j) / n;
          dense.push_back({geo.back().p * (1 - t) + geo.front().p * t, geo.back().r * (1 - t) + geo.front().r * t});
        }
        dense.push_back(geo.front());
      }
      me.geometry = std::move(dense);
      // End vertices: the apex vertices just added, or new ones at the ends.
      auto end_vertex = [&](const MedialSample& s) {
        for (std::size_t v = 0; v < mo.vertices.size(); ++v)
          if (dist(mo.vertices[v].point, s.p) < merge_tol) return static_cast<int>(v);
        MedialVertex v;
        v.point = s.p;
        v.radius = s.r;
        v.defining = {{EntityKind::Face, face}};
        SurfacePoint sp = solid.geometry->closest_point(face, s.p);
        v.touching = {{{EntityKind::Face, face}, sp.point, sp.u, sp.v}};
        mo.vertices.push_back(std::move(v));
        return static_cast<int>(mo.vertices.size() - 1);
      };
      me.v0 = end_vertex(me.geometry.front());
      me.v1 = closed ? me.v0 : end_vertex(me.geometry.back());
      int id = static_cast<int>(mo.edges.size());
      mo.vertices[me.v0].edges.push_back(id);
      mo.vertices[me.v1].edges.push_back(id);
      mo.edges.push_back(std::move(me));
    }
  }

  lap("degenerate touches");
  // 5d. Merge vertices at the same point (a point equidistant from five or more faces is found by
  // several four-face cells).
  {
    const std::size_t nv = mo.vertices.size();
    std::vector<int> order(nv);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return mo.vertices[a].point.x < mo.vertices[b].point.x; });
    UnionFind vuf(nv);
    for (std::size_t i = 0; i < nv; ++i)
      for (std::size_t j = i + 1; j < nv && mo.vertices[order[j]].point.x - mo.vertices[order[i]].point.x < merge_tol; ++j)
        if (dist(mo.vertices[order[i]].point, mo.vertices[order[j]].point) < merge_tol) vuf.unite(order[i], order[j]);
    std::vector<int> new_id(nv, -1);
    std::vector<MedialVertex> merged;
    for (std::size_t v = 0; v < nv; ++v) {
      int root = vuf.find(static_cast<int>(v));
      if (new_id[root] < 0) {
        new_id[root] = static_cast<int>(merged.size());
        merged.push_back(mo.vertices[root]);
        merged.back().edges.clear();
      }
      new_id[v] = new_id[root];
      if (static_cast<int>(v) != root) {
        MedialVertex& m = merged[new_id[root]];
        for (const auto& t : mo.vertices[v].touching)
          if (std::find(m.defining.begin(), m.defining.end(), t.entity) == m.defining.end()) {
            m.defining.push_back(t.entity);
            m.touching.push_back(t);
          }
      }
    }
    for (auto& v : merged) std::sort(v.defining.begin(), v.defining.end());
    mo.vertices = std::move(merged);
    // Drop edges that collapsed to a point between merged vertices.
    std::vector<MedialEdge> kept;
    std::vector<int> edge_id(mo.edges.size(), -1);
    for (std::size_t e = 0; e < mo.edges.size(); ++e) {
      MedialEdge& me = mo.edges[e];
      me.v0 = new_id[me.v0];
      me.v1 = new_id[me.v1];
      double len = 0;
      for (std::size_t i = 1; i < me.geometry.size(); ++i) len += dist(me.geometry[i - 1].p, me.geometry[i].p);
      if (me.v0 == me.v1 && len < 10 * merge_tol) continue;
      // Ends exactly at the vertices.
      me.geometry.front().p = mo.vertices[me.v0].point;
      me.geometry.back().p = mo.vertices[me.v1].point;
      edge_id[e] = static_cast<int>(kept.size());
      kept.push_back(std::move(me));
    }
    mo.edges = std::move(kept);
    for (std::size_t e = 0; e < mo.edges.size(); ++e) {
      mo.vertices[mo.edges[e].v0].edges.push_back(static_cast<int>(e));
      mo.vertices[mo.edges[e].v1].edges.push_back(static_cast<int>(e));
    }
    for (auto& f : mo.faces) {
      std::vector<int> es;
      for (int e : f.edges)
        if (edge_id[e] >= 0) es.push_back(edge_id[e]);
      std::sort(es.begin(), es.end());
      es.erase(std::unique(es.begin(), es.end()), es.end());
      f.edges = std::move(es);
    }
  }

  // 5d'. A curve equidistant from four or more faces (a square bar's axis) comes out of the cells
  // in many short edges: one edge each (degenerate_edges_3d.hpp).
  {
    DegenerateEdgeOptions dopt;
    dopt.step = step;
    dopt.tolerance = merge_tol;
    merge_degenerate_edges(mo, dopt);
  }
  // Vertices left without an edge that are neither a four-face point nor a degenerate touch (a
  // chain's end near a corner, replaced by the corner's vertex: a box had 8 besides its 12).
  {
    std::vector<int> vertex_id(mo.vertices.size(), -1);
    std::vector<MedialVertex> kept;
    for (std::size_t v = 0; v < mo.vertices.size(); ++v) {
      const MedialVertex& mv = mo.vertices[v];
      if (mv.edges.empty() && mv.defining.size() >= 2 && mv.defining.size() <= 3) continue;
      vertex_id[v] = static_cast<int>(kept.size());
      kept.push_back(std::move(mo.vertices[v]));
    }
    for (auto& me : mo.edges) me.v0 = vertex_id[me.v0], me.v1 = vertex_id[me.v1];
    mo.vertices = std::move(kept);
  }
  lap("degenerate curves");

  // 5e. Flaps: a sheet between two faces that meet at a convex edge and that reaches down to it.
  {
    std::map<std::pair<int, int>, bool> convex_pair;
    for (const auto& e : solid.edges)
      if (e.faces.size() == 2 && e.faces[0] != e.faces[1] && e.convex())
        convex_pair[{std::min(e.faces[0], e.faces[1]), std::max(e.faces[0], e.faces[1])}] = true;
    for (auto& f : mo.faces) {
      double rmin = INFINITY;
      for (const auto& p : f.points) rmin = std::min(rmin, p.r);
      int a = f.defining[0].id, b = f.defining[1].id;
      f.primary = !(convex_pair.count({std::min(a, b), std::max(a, b)}) && rmin < 2 * step);
    }
    for (auto& e : mo.edges) {
      if (e.faces.empty()) continue;
      bool any = false;
      for (int f : e.faces) any = any || mo.faces[f].primary;
      e.primary = any;
    }
  }

  lap("vertices, flaps");
  mo.build_index();
  mo.validate();
  lap("index, validation");
  st.seconds_refinement += late_seconds;
  st.seconds_assembly = seconds_since(t0) - late_seconds;
  st.seconds_total = seconds_since(t_start);
  if (stats) *stats = st;
  progress("done", 1);
  return mo;
}

}  // namespace medmesh
