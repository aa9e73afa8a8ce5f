// One-to-one translational sweep of a medial quad mesh (see sweep_mesher.hpp).
#include "meshing/sweep_mesher.hpp"

#include <chrono>
#include <cmath>
#include <map>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/quality.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::meshing {
namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

}  // namespace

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

Mesh sweep_mesh(const FacePtr& source, const std::array<Vec3, 3>& frame, const subdivide::SweepSpec& sweep,
                const SweepMeshOptions& options, SweepMeshStats* stats) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("sweep_mesh: the size must be positive");
  if (options.layers < 0) throw InvalidArgument("sweep_mesh: layers must be >= 0");
  if (!(sweep.height > 0)) throw InvalidArgument("sweep_mesh: the sweep height must be positive");
  SweepMeshStats st;
  auto t = clock_type::now();
  QuadMeshOptions qopt = options.quad;
  qopt.size = options.size;
  const Mesh quads = mesh_face_quads(source, qopt, &st.source_kernels);
  st.source_quads = quads.num_cells();
  st.seconds_source = seconds_since(t);

  t = clock_type::now();
  const int layers =
      options.layers > 0 ? options.layers : std::max(1, static_cast<int>(std::lround(sweep.height / options.size)));
  st.layers = layers;
  const Vec3 o = frame[0], u = frame[1], v = frame[2];
  const Vec3 d = normalized(sweep.direction);
  // Quads are counter-clockwise about u x v; a hex's bottom quad must be counter-clockwise about d.
  const bool flip = dot(cross(u, v), d) < 0;
  const std::size_t n2 = quads.nodes.size();

  Mesh m;
  m.dimension = 3;
  m.nodes.reserve(n2 * static_cast<std::size_t>(layers + 1));
  for (int k = 0; k <= layers; ++k) {
    // Layer 0 and the last layer are exactly on the source and target planes.
    const Vec3 shift = d * (sweep.height * k / layers);
    for (const Vec3& p : quads.nodes) m.add_node(o + p.x * u + p.y * v + shift);
  }
  auto at = [&](int node, int layer) { return static_cast<int>(static_cast<std::size_t>(layer) * n2) + node; };

  // Oriented source quads and the orientation of each boundary edge as the quad uses it.
  std::vector<std::array<int, 4>> q2(quads.num_cells());
  std::map<std::pair<int, int>, bool> directed;  // directed edge (a, b) of an oriented quad
  for (std::size_t c = 0; c < quads.num_cells(); ++c) {
    const auto ids = quads.cell(c);
    if (quads.cell_types[c] != CellType::Quad4) throw InternalError("sweep_mesh: the source mesh is not all quads");
    q2[c] = flip ? std::array<int, 4>{ids[0], ids[3], ids[2], ids[1]} : std::array<int, 4>{ids[0], ids[1], ids[2], ids[3]};
    for (int i = 0; i < 4; ++i) directed[{q2[c][i], q2[c][(i + 1) % 4]}] = true;
  }

  for (int k = 0; k < layers; ++k)
    for (const auto& q : q2) {
      const std::array<int, 8> h{at(q[0], k),     at(q[1], k),     at(q[2], k),     at(q[3], k),
                                 at(q[0], k + 1), at(q[1], k + 1), at(q[2], k + 1), at(q[3], k + 1)};
      m.add_cell(CellType::Hex8, h, options.kernel);
    }
  // Boundary facets, outward: source (normal -d), target (+d), sides ((b - a) x d for the quad's
  // directed edge a -> b, which has the quad on its left seen along d).
  for (const auto& q : q2) {
    const std::array<int, 4> s{at(q[0], 0), at(q[3], 0), at(q[2], 0), at(q[1], 0)};
    m.add_facet(CellType::Quad4, s, sweep.source_face);
  }
  for (const auto& q : q2) {
    const std::array<int, 4> s{at(q[0], layers), at(q[1], layers), at(q[2], layers), at(q[3], layers)};
    m.add_facet(CellType::Quad4, s, sweep.target_face);
  }
  for (std::size_t f = 0; f < quads.num_facets(); ++f) {
    const auto e = quads.facet(f);
    int a = e[0], b = e[1];
    if (!directed.count({a, b})) std::swap(a, b);
    if (!directed.count({a, b})) throw InternalError("sweep_mesh: a boundary edge of the source mesh is not a quad edge");
    const auto it = sweep.linking_face_of_edge.find(quads.facet_entity[f]);
    if (it == sweep.linking_face_of_edge.end())
      throw InternalError("sweep_mesh: source edge " + std::to_string(quads.facet_entity[f]) + " has no linking face");
    for (int k = 0; k < layers; ++k) {
      const std::array<int, 4> s{at(a, k), at(b, k), at(b, k + 1), at(a, k + 1)};
      m.add_facet(CellType::Quad4, s, it->second);
    }
  }
  for (std::size_t c = 0; c < m.num_cells(); ++c)
    if (!(cell_scaled_jacobian(m, c) > 0))
      throw InternalError("sweep_mesh: hex " + std::to_string(c) + " of the sweep from face " +
                          std::to_string(sweep.source_face) + " is inverted or degenerate");
  st.seconds_extrude = seconds_since(t);
  if (stats) {
    const double r = stats->seconds_read;
    *stats = st;
    stats->seconds_read = r;
  }
  return m;
}

Mesh sweep_mesh(const Solid& solid, const subdivide::SweepSpec& sweep, const SweepMeshOptions& options,
                SweepMeshStats* stats) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("sweep_mesh: the size must be positive");
  const auto t = clock_type::now();
  std::vector<double> fr;
  auto face = std::make_shared<Face>(read_cad_face(solid.source, sweep.source_face, {}, &fr));
  if (fr.size() != 9) throw InternalError("sweep_mesh: read_cad_face gave no frame");
  const std::array<Vec3, 3> frame{Vec3{fr[0], fr[1], fr[2]}, Vec3{fr[3], fr[4], fr[5]}, Vec3{fr[6], fr[7], fr[8]}};
  SweepMeshStats st;
  st.seconds_read = seconds_since(t);
  Mesh m = sweep_mesh(FacePtr(face), frame, sweep, options, &st);
  if (stats) *stats = st;
  return m;
}

}  // namespace medmesh::meshing
