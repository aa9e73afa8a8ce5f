// One-to-one sweep (translational or rotational) of a medial quad mesh (see sweep_mesher.hpp).
#include "meshing/sweep_mesher.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <algorithm>
#include <map>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/kernel_intervals.hpp"
#include "meshing/quality.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::meshing {
namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

}  // namespace

QuadMeshOptions source_face_quad_options(QuadMeshOptions quad, double face_area, double side_area, bool rotational) {
  if (rotational) quad.net_opposite_arcs = false;
  face_area = std::abs(face_area);
  if (face_area > 0 && side_area > face_area) quad.arc_area_budget *= side_area / face_area;
  return quad;
}

Mesh mesh_face_quads(const FacePtr& face, const QuadMeshOptions& options, std::size_t* kernels) {
  MedialObject mo = compute_medial_axis_2d(face);
  subdivide::MedialSubdivision2DOptions sopt;
  for (int attempt = 0;; ++attempt) {
    subdivide::Subdivision2D sd = subdivide::subdivide_face(mo, sopt);
    try {
      Mesh m = mesh_quads(sd, options);
      if (kernels) *kernels = sd.kernels.size();
      return m;
    } catch (const IntervalInfeasible& e) {
      if (attempt > 0) throw InternalError(e.what());
      sopt.reflex_normal_cuts = false;  // one bisecting cut per reflex corner, as `medmesh quad` retries
    }
  }
}

namespace {

// The source side as one quad mesh in space: quads counter-clockwise about the sweep direction,
// each with the face it lies on; its boundary edges with their object edge.
struct SourceLayer {
  std::vector<Vec3> nodes;
  std::vector<std::array<int, 4>> quads;
  std::vector<int> quad_face;
  std::vector<std::array<int, 3>> boundary;  // a, b, object edge
  std::vector<int> face_boundary_nodes;      // nodes on the boundary of any face added (to join the next)
};

// Adds the quad mesh of one source face (2D, in `frame`) to the layer. Nodes on its boundary that
// coincide (within tol) with boundary nodes already there are shared; boundary edges of edges
// between two source faces (no linking face) are dropped.
void add_to_layer(SourceLayer& L, const Mesh& quads, const std::array<Vec3, 3>& frame, int face, const Vec3& d,
                  const subdivide::SweepSpec& sweep, double tol) {
  const Vec3 o = frame[0], u = frame[1], v = frame[2];
  // Quads are counter-clockwise about u x v; a hex's bottom quad must be counter-clockwise about d.
  const bool flip = dot(cross(u, v), d) < 0;
  std::vector<char> on_boundary(quads.nodes.size(), 0);
  for (std::size_t f = 0; f < quads.num_facets(); ++f)
    for (int n : quads.facet(f)) on_boundary[static_cast<std::size_t>(n)] = 1;
  const std::vector<int> old_boundary = L.face_boundary_nodes;  // of the faces added before
  std::vector<int> id(quads.nodes.size(), -1);
  for (std::size_t i = 0; i < quads.nodes.size(); ++i) {
    const Vec3 p = o + quads.nodes[i].x * u + quads.nodes[i].y * v;
    if (on_boundary[i])
      for (int j : old_boundary)
        if (dist(L.nodes[static_cast<std::size_t>(j)], p) <= tol) {
          id[i] = j;
          break;
        }
    if (id[i] < 0) {
      id[i] = static_cast<int>(L.nodes.size());
      L.nodes.push_back(p);
      if (on_boundary[i]) L.face_boundary_nodes.push_back(id[i]);
    }
  }
  for (std::size_t c = 0; c < quads.num_cells(); ++c) {
    if (quads.cell_types[c] != CellType::Quad4) throw InternalError("sweep_mesh: the source mesh is not all quads");
    const auto q = quads.cell(c);
    std::array<int, 4> g{id[q[0]], id[q[1]], id[q[2]], id[q[3]]};
    if (flip) std::swap(g[1], g[3]);
    L.quads.push_back(g);
    L.quad_face.push_back(face);
  }
  // Boundary edges: those of edges with a linking face; an edge between two source faces is inside.
  for (std::size_t f = 0; f < quads.num_facets(); ++f) {
    const int edge = quads.facet_entity[f];
    if (!sweep.linking_face_of_edge.count(edge) && sweep.source_faces.size() > 1) continue;
    const auto e = quads.facet(f);
    L.boundary.push_back({id[e[0]], id[e[1]], edge});
  }
}

// Extrudes the layer in `layers` layers along the sweep (see sweep_mesh).
Mesh extrude(const SourceLayer& L, const subdivide::SweepSpec& sweep, int layers, int kernel,
             const std::vector<double>& fractions) {
  const std::size_t n2 = L.nodes.size();
  Mesh m;
  m.dimension = 3;
  m.nodes.reserve(n2 * static_cast<std::size_t>(layers + 1));
  for (int k = 0; k <= layers; ++k) {
    // Layer 0 and the last layer are exactly on the source and target planes.
    const double f = fractions.empty() ? static_cast<double>(k) / layers : fractions[static_cast<std::size_t>(k)];
    // Translated or turned (SweepSpec::moved): the linking faces, which contain the motion, are met.
    for (const Vec3& p : L.nodes) m.add_node(sweep.moved(p, k == layers ? 1.0 : f));
  }
  auto at = [&](int node, int layer) { return static_cast<int>(static_cast<std::size_t>(layer) * n2) + node; };
  // Every directed edge of the oriented quads; an undirected edge used once must be a boundary edge.
  std::map<std::pair<int, int>, int> directed;
  std::map<std::pair<int, int>, int> uses;
  for (const auto& q : L.quads)
    for (int i = 0; i < 4; ++i) {
      const int a = q[i], b = q[(i + 1) % 4];
      ++directed[{a, b}];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t open = 0;
  for (const auto& [e, n] : uses) open += n == 1;
  if (open != L.boundary.size())
    throw InternalError("sweep_mesh: the meshes of the source faces of the sweep from face " + std::to_string(sweep.source_face) +
                        " do not match along their common edges");
  for (int k = 0; k < layers; ++k)
    for (const auto& q : L.quads) {
      const std::array<int, 8> h{at(q[0], k),     at(q[1], k),     at(q[2], k),     at(q[3], k),
                                 at(q[0], k + 1), at(q[1], k + 1), at(q[2], k + 1), at(q[3], k + 1)};
      m.add_cell(CellType::Hex8, h, kernel);
    }
  // Boundary facets, outward: source (normal -d), target (+d), sides ((b - a) x d for the quad's
  // directed edge a -> b, which has the quad on its left seen along d).
  for (std::size_t i = 0; i < L.quads.size(); ++i) {
    const auto& q = L.quads[i];
    const std::array<int, 4> s{at(q[0], 0), at(q[3], 0), at(q[2], 0), at(q[1], 0)};
    m.add_facet(CellType::Quad4, s, L.quad_face[i]);
  }
  for (const auto& q : L.quads) {
    const std::array<int, 4> s{at(q[0], layers), at(q[1], layers), at(q[2], layers), at(q[3], layers)};
    m.add_facet(CellType::Quad4, s, sweep.target_face);
  }
  for (const auto& e : L.boundary) {
    int a = e[0], b = e[1];
    if (!directed.count({a, b})) std::swap(a, b);
    if (!directed.count({a, b})) throw InternalError("sweep_mesh: a boundary edge of the source mesh is not a quad edge");
    const auto it = sweep.linking_face_of_edge.find(e[2]);
    if (it == sweep.linking_face_of_edge.end())
      throw InternalError("sweep_mesh: source edge " + std::to_string(e[2]) + " has no linking face");
    for (int k = 0; k < layers; ++k) {
      const std::array<int, 4> s{at(a, k), at(b, k), at(b, k + 1), at(a, k + 1)};
      m.add_facet(CellType::Quad4, s, it->second);
    }
  }
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    if (!(cell_scaled_jacobian(m, c) > 0)) {
      throw InternalError("sweep_mesh: hex " + std::to_string(c) + " of the sweep from face " +
                          std::to_string(sweep.source_face) + " is inverted or degenerate");
    }
  return m;
}

// A neighbour's quads of planar face `face` as a 2D quad mesh in `frame`: nodes shared by position,
// quads counter-clockwise, boundary edges (used by one quad) tagged with the nearest CAD edge of
// the face.
Mesh given_quads(const Solid& solid, int face, const std::array<Vec3, 3>& frame, const std::vector<std::array<Vec3, 4>>& given,
                 double tol) {
  Mesh m;
  m.dimension = 2;
  const Vec3 o = frame[0], u = frame[1], v = frame[2];
  std::map<std::array<long long, 2>, std::vector<int>> grid;  // nodes by cell of size 4 tol
  auto node = [&](const Vec3& p) {
    const Vec3 q{dot(p - o, u), dot(p - o, v), 0};
    const std::array<long long, 2> key{static_cast<long long>(std::floor(q.x / (4 * tol))),
                                       static_cast<long long>(std::floor(q.y / (4 * tol)))};
    for (long long i = -1; i <= 1; ++i)
      for (long long j = -1; j <= 1; ++j)
        if (auto it = grid.find({key[0] + i, key[1] + j}); it != grid.end())
          for (int n : it->second)
            if (dist(m.nodes[static_cast<std::size_t>(n)], q) <= tol) return n;
    const int n = m.add_node(q);
    grid[key].push_back(n);
    return n;
  };
  std::map<std::pair<int, int>, int> uses;
  for (const auto& q : given) {
    std::array<int, 4> ids{node(q[0]), node(q[1]), node(q[2]), node(q[3])};
    const Vec3 a = m.nodes[ids[0]], b = m.nodes[ids[1]], c = m.nodes[ids[2]], d = m.nodes[ids[3]];
    if (cross(c - a, d - b).z < 0) std::swap(ids[1], ids[3]);
    m.add_cell(CellType::Quad4, ids, 0);
    for (int k = 0; k < 4; ++k) ++uses[{std::min(ids[k], ids[(k + 1) % 4]), std::max(ids[k], ids[(k + 1) % 4])}];
  }
  const int fi = solid.face_index(face);
  if (fi < 0) throw InternalError("sweep_mesh: the solid has no face " + std::to_string(face));
  for (const auto& [e, n] : uses) {
    if (n != 1) continue;
    const Vec3 a = m.nodes[e.first], b = m.nodes[e.second];
    const Vec3 mid = o + u * (0.5 * (a.x + b.x)) + v * (0.5 * (a.y + b.y));
    int best = -1;
    double bd = 1e300;
    for (int eid : solid.faces[static_cast<std::size_t>(fi)].edges) {
      const int ei = solid.edge_index(eid);
      if (ei < 0) continue;
      const double dd = distance_to_polyline(mid, solid.edges[static_cast<std::size_t>(ei)].polyline);
      if (dd < bd) bd = dd, best = eid;
    }
    const std::array<int, 2> ids{e.first, e.second};
    m.add_facet(CellType::Line2, ids, best);
  }
  return m;
}

int layer_count(const subdivide::SweepSpec& sweep, const SweepMeshOptions& options) {
  if (options.layers > 0) return options.layers;
  return std::max(min_sweep_layers(sweep, options.bend_volume_budget), static_cast<int>(std::lround(sweep.height / options.size)));
}

// Refuses a sweep of more than options.max_hexes hexes before any is made.
void check_hex_count(std::size_t source_quads, int layers, const SweepMeshOptions& options) {
  const double hexes = static_cast<double>(source_quads) * layers;
  if (!(options.max_hexes > 0) || hexes <= options.max_hexes) return;
  std::ostringstream m;
  m << "a sweep of " << layers << " layers over " << source_quads << " source quads would make " << std::setprecision(3)
    << hexes << " hexes (more than " << std::fixed << std::setprecision(0) << options.max_hexes << "); use fewer layers";
  throw UsageError(m.str());
}

void check_options(const subdivide::SweepSpec& sweep, const SweepMeshOptions& options) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("sweep_mesh: the size must be positive");
  if (options.layers < 0) throw InvalidArgument("sweep_mesh: layers must be >= 0");
  if (!(options.bend_volume_budget > 0) || !std::isfinite(options.bend_volume_budget))
    throw InvalidArgument("sweep_mesh: bend_volume_budget must be positive");
  if (!(sweep.height > 0)) throw InvalidArgument("sweep_mesh: the sweep height must be positive");
  const std::vector<double>& f = options.layer_fractions;
  if (!f.empty()) {
    bool ok = options.layers > 0 && static_cast<int>(f.size()) == options.layers + 1 && f.front() == 0.0 && f.back() == 1.0;
    for (std::size_t i = 1; ok && i < f.size(); ++i) ok = f[i] > f[i - 1];
    if (!ok) throw InvalidArgument("sweep_mesh: layer_fractions must be layers + 1 increasing values from 0 to 1");
  }
}

}  // namespace

Mesh sweep_mesh(const FacePtr& source, const std::array<Vec3, 3>& frame, const subdivide::SweepSpec& sweep,
                const SweepMeshOptions& options, SweepMeshStats* stats) {
  check_options(sweep, options);
  SweepMeshStats st;
  auto t = clock_type::now();
  QuadMeshOptions qopt = options.quad;
  qopt.size = options.size;
  const double area = source->area();
  qopt = source_face_quad_options(qopt, area, area, sweep.rotational);  // the whole section: no rescaling
  const Mesh quads = mesh_face_quads(source, qopt, &st.source_kernels);
  st.source_quads = quads.num_cells();
  st.seconds_source = seconds_since(t);

  t = clock_type::now();
  st.layers = layer_count(sweep, options);
  check_hex_count(st.source_quads, st.layers, options);
  SourceLayer L;
  subdivide::SweepSpec one = sweep;
  one.source_faces = {sweep.source_face};
  add_to_layer(L, quads, frame, sweep.source_face, normalized(sweep.direction), one, 0);
  Mesh m = extrude(L, one, st.layers, options.kernel, options.layer_fractions);
  st.seconds_extrude = seconds_since(t);
  if (stats) {
    const double r = stats->seconds_read;
    *stats = st;
    stats->seconds_read = r;
  }
  return m;
}

Mesh sweep_mesh(const Solid& solid, const subdivide::SweepSpec& sweep, const SweepMeshOptions& given,
                SweepMeshStats* stats) {
  check_options(sweep, given);
  const std::vector<int> faces = sweep.source_faces.empty() ? std::vector<int>{sweep.source_face} : sweep.source_faces;
  SweepMeshOptions options = given;
  if (faces.size() > 1 && options.quad.edge_intervals.empty()) {
    // A split source side meshed on its own: one interval assignment over this kernel makes its
    // faces agree on their common curves (as mesh_kernels does over all kernels).
    HexKernelIntervals k;
    k.kernel = 0;
    k.solid = &solid;
    k.sweep_spec = sweep;
    KernelIntervalOptions io;
    io.size = options.size;
    io.layers = options.layers;
    io.quad = options.quad;
    try {
      use_kernel_intervals(assign_kernel_intervals({k}, io), 0, options);
    } catch (const InputError&) {
      // each face on its own below (their meshes may then not match: InternalError)
    }
  }
  SweepMeshStats st;
  QuadMeshOptions qopt = options.quad;
  qopt.size = options.size;
  SourceLayer L;
  const double tol = 1e-6 * solid.diagonal();
  for (int f : faces) {
    auto t = clock_type::now();
    std::vector<double> fr;
    auto face = std::make_shared<Face>(read_cad_face(solid.source, f, {}, &fr));
    if (fr.size() != 9) throw InternalError("sweep_mesh: read_cad_face gave no frame");
    const std::array<Vec3, 3> frame{Vec3{fr[0], fr[1], fr[2]}, Vec3{fr[3], fr[4], fr[5]}, Vec3{fr[6], fr[7], fr[8]}};
    st.seconds_read += seconds_since(t);
    t = clock_type::now();
    std::size_t kernels = 0;
    const QuadMeshOptions fopt = source_face_quad_options(qopt, face->area(), sweep.source_area, sweep.rotational);
    Mesh quads;
    bool done = false;
    if (auto it = options.source_quads.find(f); it != options.source_quads.end() && !it->second.empty()) {
      quads = given_quads(solid, f, frame, it->second, tol > 0 ? tol : 1e-9);
      done = true;
    }
    if (auto it = options.source_subdivisions.find(f); !done && it != options.source_subdivisions.end() && it->second) {
      try {  // the subdivision made for the interval assignment; infeasible: subdivided again below
        quads = mesh_quads(*it->second, fopt);
        kernels = it->second->kernels.size();
        done = true;
      } catch (const IntervalInfeasible&) {
      }
    }
    if (!done) quads = mesh_face_quads(FacePtr(face), fopt, &kernels);
    st.source_kernels += kernels;
    st.source_quads += quads.num_cells();
    st.seconds_source += seconds_since(t);
    subdivide::SweepSpec spec = sweep;
    spec.source_faces = faces;
    add_to_layer(L, quads, frame, f, normalized(sweep.direction), spec, tol);
  }
  const auto t = clock_type::now();
  st.layers = layer_count(sweep, options);
  check_hex_count(st.source_quads, st.layers, options);
  subdivide::SweepSpec spec = sweep;
  spec.source_faces = faces;
  Mesh m = extrude(L, spec, st.layers, options.kernel, options.layer_fractions);
  st.seconds_extrude = seconds_since(t);
  if (stats) *stats = st;
  return m;
}

}  // namespace medmesh::meshing
