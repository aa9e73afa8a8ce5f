#include "meshing/kernel_mesher.hpp"

#include "core/module_loader.hpp"


#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "meshing/cell_topology.hpp"
#include "meshing/detail/gmsh_surface_call.hpp"
#include "meshing/kernel_intervals.hpp"
#include "meshing/mapped_hex_mesher.hpp"
#include "subdivide/mapped_recognition.hpp"
#include "meshing/mesh_assembly_check.hpp"
#include "meshing/quality.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/sweep_recognition.hpp"

#ifndef MEDMESH_GMSH_SURFACE_MODULE
#define MEDMESH_GMSH_SURFACE_MODULE "libmedmesh_gmsh_surface.so"
#endif

namespace medmesh::meshing {
namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

// The surface module (detail/gmsh_surface_call.hpp), opened once: next to the executable, then
// where the build put it.
detail::GmshSurfaceEntry surface_entry() {
  static const ModuleSymbol m = load_module_symbol(MEDMESH_GMSH_SURFACE_MODULE, detail::kGmshSurfaceEntrySymbol);
  if (!m.symbol) throw InternalError("kernel mesher: cannot load the Gmsh surface module: " + m.error);
  return reinterpret_cast<detail::GmshSurfaceEntry>(m.symbol);
}

// Merges points closer than a tolerance (grid hashing, 27 neighbouring cells).
class PointIndex {
 public:
  explicit PointIndex(double tol) : tol_(tol) {}
  int find(const std::vector<Vec3>& pts, const Vec3& p) const {
    const auto k = key(p);
    int best = -1;
    double bd = tol_;
    for (long long a = -1; a <= 1; ++a)
      for (long long b = -1; b <= 1; ++b)
        for (long long c = -1; c <= 1; ++c) {
          auto it = grid_.find({k[0] + a, k[1] + b, k[2] + c});
          if (it == grid_.end()) continue;
          for (int i : it->second) {
            const double d = dist(pts[static_cast<std::size_t>(i)], p);
            if (d < bd) bd = d, best = i;
          }
        }
    return best;
  }
  void insert(int id, const Vec3& p) { grid_[key(p)].push_back(id); }

 private:
  struct Hash {
    std::size_t operator()(const std::array<long long, 3>& k) const {
      return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    }
  };
  std::array<long long, 3> key(const Vec3& p) const {
    return {static_cast<long long>(std::floor(p.x / tol_)), static_cast<long long>(std::floor(p.y / tol_)),
            static_cast<long long>(std::floor(p.z / tol_))};
  }
  double tol_;
  std::unordered_map<std::array<long long, 3>, std::vector<int>, Hash> grid_;
};

// The nodes of a hex kernel on one of its curves, in order along it.
struct CurveNodes {
  std::vector<int> nodes;  // global ids
  bool closed = false;
};

// Curves of a hex kernel from its boundary facets: edges between facets of two different faces,
// each given to the solid's curve between those faces nearest to its middle (two faces may share
// several curves, e.g. a split source side), then chained per curve into a path or a cycle.
std::map<int, CurveNodes> hex_curves(const Mesh& m, const std::vector<int>& global, const std::vector<Vec3>& nodes,
                                     const Solid& s) {
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;  // local edge -> entities of its facets
  for (std::size_t f = 0; f < m.num_facets(); ++f) {
    const auto v = m.facet(f);
    for (std::size_t i = 0; i < v.size(); ++i) {
      int a = v[i], b = v[(i + 1) % v.size()];
      if (a > b) std::swap(a, b);
      edge_faces[{a, b}].push_back(m.facet_entity[f]);
    }
  }
  std::map<std::pair<int, int>, std::vector<const SolidEdge*>> pair_edges;  // face pair -> solid curves
  for (const SolidEdge& e : s.edges)
    if (e.faces.size() == 2 && e.faces[0] != e.faces[1]) pair_edges[std::minmax(e.faces[0], e.faces[1])].push_back(&e);
  auto pos = [&](int local) { return nodes[static_cast<std::size_t>(global[static_cast<std::size_t>(local)])]; };
  std::map<int, std::map<int, std::vector<int>>> groups;  // curve -> adjacency
  for (const auto& [e, fs] : edge_faces) {
    if (fs.size() != 2 || fs[0] == fs[1]) continue;
    const auto it = pair_edges.find(std::minmax(fs[0], fs[1]));
    if (it == pair_edges.end()) continue;
    const SolidEdge* best = it->second.front();
    if (it->second.size() > 1) {
      const Vec3 mid = (pos(e.first) + pos(e.second)) * 0.5;
      double bd = 1e300;
      for (const SolidEdge* c : it->second)
        if (const double d = distance_to_polyline(mid, c->polyline); d < bd) bd = d, best = c;
    }
    groups[best->id][e.first].push_back(e.second);
    groups[best->id][e.second].push_back(e.first);
  }
  std::map<int, CurveNodes> out;
  for (auto& [curve, adj] : groups) {
    // One component per curve: walked from an end if it has one.
    int start = adj.begin()->first;
    bool closed = true;
    for (const auto& [n, nb] : adj)
      if (nb.size() != 2) {
        closed = false;
        if (nb.size() == 1) start = n;
      }
    std::vector<int> path{start};
    std::set<int> seen{start};
    int prev = -1, cur = start;
    while (path.size() < adj.size()) {
      int next = -1;
      for (int nb : adj[cur])
        if (nb != prev && !seen.count(nb)) {
          next = nb;
          break;
        }
      if (next < 0) break;
      path.push_back(next);
      seen.insert(next);
      prev = cur, cur = next;
    }
    if (path.size() != adj.size()) continue;  // branching or in pieces: not one curve
    CurveNodes cn;
    cn.closed = closed;
    for (int n : path) cn.nodes.push_back(global[static_cast<std::size_t>(n)]);
    out[curve] = std::move(cn);
  }
  return out;
}

// Hex meshes of the kernels merged into one node numbering.
struct HexAssembly {
  std::vector<Vec3> nodes;
  std::map<int, std::vector<int>> global;                 // kernel -> local node -> global
  std::map<int, std::map<int, std::set<FacetKey>>> faces; // kernel -> face -> facet keys
  std::map<int, std::map<int, CurveNodes>> curves;        // kernel -> curve -> nodes
};

HexAssembly assemble_hex(const std::map<int, Mesh>& hex, const std::vector<const Solid*>& solid, double tol) {
  HexAssembly a;
  PointIndex index(tol);
  for (const auto& [k, m] : hex) {
    auto& g = a.global[k];
    for (const Vec3& p : m.nodes) {
      int id = index.find(a.nodes, p);
      if (id < 0) {
        id = static_cast<int>(a.nodes.size());
        a.nodes.push_back(p);
        index.insert(id, p);
      }
      g.push_back(id);
    }
    std::vector<int> ids;
    for (std::size_t f = 0; f < m.num_facets(); ++f) {
      ids.clear();
      for (int v : m.facet(f)) ids.push_back(g[static_cast<std::size_t>(v)]);
      a.faces[k][m.facet_entity[f]].insert(facet_key(ids));
    }
    a.curves[k] = hex_curves(m, g, a.nodes, *solid[static_cast<std::size_t>(k)]);
  }
  return a;
}

// A pair of hex kernels whose meshes differ on a face or a curve they share.
struct Mismatch {
  int a = -1, b = -1;
  std::string what;
};

std::optional<Mismatch> find_mismatch(const HexAssembly& a) {
  std::map<int, std::pair<int, const std::set<FacetKey>*>> face_owner;
  for (const auto& [k, fs] : a.faces)
    for (const auto& [f, keys] : fs) {
      auto [it, fresh] = face_owner.emplace(f, std::make_pair(k, &keys));
      if (!fresh && *it->second.second != keys) return Mismatch{it->second.first, k, "face " + std::to_string(f)};
    }
  std::map<int, std::pair<int, std::set<int>>> curve_owner;
  for (const auto& [k, cs] : a.curves)
    for (const auto& [c, cn] : cs) {
      std::set<int> ns(cn.nodes.begin(), cn.nodes.end());
      auto [it, fresh] = curve_owner.emplace(c, std::make_pair(k, ns));
      if (!fresh && it->second.second != ns) return Mismatch{it->second.first, k, "curve " + std::to_string(c)};
    }
  return std::nullopt;
}

// Hex node ids in the order of Gmsh's chain (by direction, and rotation for a closed curve), or
// nothing if the counts differ.
std::optional<std::vector<int>> match_chain(const std::vector<Vec3>& gpos, const CurveNodes& h, bool gclosed,
                                            const std::vector<Vec3>& nodes) {
  const std::size_t n = gpos.size();
  if (h.nodes.size() != n || h.closed != gclosed || n == 0) return std::nullopt;
  auto hp = [&](std::size_t i) { return nodes[static_cast<std::size_t>(h.nodes[i])]; };
  // Hex node matched with Gmsh's i-th for a direction and (closed curves) a rotation.
  auto index = [&](int dir, std::size_t r, std::size_t i) -> std::size_t {
    if (!gclosed) return dir > 0 ? i : n - 1 - i;
    return dir > 0 ? (r + i) % n : (r + n - i) % n;
  };
  double best = 1e300;
  std::vector<int> out;
  const std::size_t rotations = gclosed ? n : 1;
  for (int dir : {1, -1})
    for (std::size_t r = 0; r < rotations; ++r) {
      double cost = 0;
      for (std::size_t i = 0; i < n && cost < best; ++i) {
        cost += dist(gpos[i], hp(index(dir, r, i)));
      }
      if (cost < best) {
        best = cost;
        out.clear();
        for (std::size_t i = 0; i < n; ++i) {
          out.push_back(h.nodes[index(dir, r, i)]);
        }
      }
    }
  return out;
}

// +1 if Gmsh's triangles of face f point out of solid s (compared with s's own outward
// triangulation of f at up to 24 sample triangles), -1 if into it.
int face_orientation(const std::vector<std::array<Vec3, 3>>& tris, const Solid& s, int f) {
  std::vector<std::size_t> mine;
  for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t)
    if (s.boundary.triangle_face[t] == f) mine.push_back(t);
  if (mine.empty() || tris.empty()) return 0;
  double vote = 0;
  const std::size_t step = std::max<std::size_t>(1, tris.size() / 24);
  for (std::size_t i = 0; i < tris.size(); i += step) {
    const auto& t = tris[i];
    const Vec3 c = (t[0] + t[1] + t[2]) / 3.0;
    const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
    double bd = 1e300;
    Vec3 bn;
    for (std::size_t m : mine) {
      const auto& tri = s.boundary.triangles[m];
      const Vec3 a = s.boundary.nodes[static_cast<std::size_t>(tri[0])], b = s.boundary.nodes[static_cast<std::size_t>(tri[1])],
                 d = s.boundary.nodes[static_cast<std::size_t>(tri[2])];
      const double dd = dist(c, (a + b + d) / 3.0);
      if (dd < bd) bd = dd, bn = cross(b - a, d - a);
    }
    vote += dot(n, bn) > 0 ? 1 : -1;
  }
  return vote >= 0 ? 1 : -1;
}

// Why the tet kernels could not be meshed with the current hex kernels, and which hex kernels to
// give up for the next attempt.
struct TetFailure {
  std::string why;
  std::set<int> hex_to_drop;
};

// Last resort when Gmsh's surface mesher fails on the model: every kernel with tets on the solid
// reader's triangulation (one Gmsh mesh of the whole model, so a shared face has the same triangles
// in both kernels), nodes merged by position.
Mesh tets_on_reader_surfaces(const subdivide::KernelModel& model, const std::vector<const Solid*>& solid,
                             const std::map<int, std::vector<int>>& face_kernels, const KernelMeshOptions& options,
                             double tol) {
  Mesh out;
  out.dimension = 3;
  PointIndex index(tol);
  auto global_of = [&](const Vec3& p) {
    int id = index.find(out.nodes, p);
    if (id < 0) {
      id = out.add_node(p);
      index.insert(id, p);
    }
    return id;
  };
  for (std::size_t k = 0; k < solid.size(); ++k) {
    const BoundaryMesh& bm = solid[k]->boundary;
    Mesh b;
    b.dimension = 3;
    b.nodes = bm.nodes;
    for (std::size_t t = 0; t < bm.triangles.size(); ++t) b.add_facet(CellType::Tri3, bm.triangles[t], bm.triangle_face[t]);
    TetMeshOptions to = options.tet;
    to.size = options.size;
    to.kernel = static_cast<int>(k);
    Mesh m;
    try {
      m = mesh_volume_tets(b, to);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      throw InternalError("mesh_kernels: " + model.brep_path + ": volume " + std::to_string(solid[k]->id) + ": " + e.what());
    }
    std::vector<int> g;
    for (std::size_t i = 0; i < m.nodes.size(); ++i)  // boundary nodes first: merged; TetGen's: new
      g.push_back(i < bm.nodes.size() ? global_of(m.nodes[i]) : out.add_node(m.nodes[i]));
    std::vector<int> ids;
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      ids.clear();
      for (int v : m.cell(c)) ids.push_back(g[static_cast<std::size_t>(v)]);
      out.add_cell(m.cell_types[c], ids, static_cast<int>(k));
    }
    for (std::size_t t = 0; t < bm.triangles.size(); ++t) {
      const int f = bm.triangle_face[t];
      if (face_kernels.at(f).size() != 1) continue;
      ids.clear();
      for (int v : bm.triangles[t]) ids.push_back(g[static_cast<std::size_t>(v)]);
      out.add_facet(CellType::Tri3, ids, model.original_face.at(f));
    }
  }
  return out;
}

}  // namespace

Mesh mesh_kernels(const subdivide::KernelModel& model, const KernelMeshOptions& options, KernelMeshReport* report) {
  if (!(options.size > 0) || !std::isfinite(options.size)) throw InvalidArgument("mesh_kernels: the size must be positive");
  if (options.layers < 0) throw InvalidArgument("mesh_kernels: layers must be >= 0");
  if (!(options.min_elements_per_circle >= 3) || !(options.elements_per_circle >= options.min_elements_per_circle) ||
      !std::isfinite(options.elements_per_circle))
    throw InvalidArgument("mesh_kernels: need 3 <= min_elements_per_circle <= elements_per_circle");
  if (!(options.volume_tolerance >= 0) || !std::isfinite(options.volume_tolerance))
    throw InvalidArgument("mesh_kernels: volume_tolerance must not be negative");
  if (model.kernels.empty()) throw InputError("mesh_kernels: " + model.brep_path + " has no kernel");
  auto say = [&](const std::string& s) {
    if (options.progress) options.progress(s);
  };
  KernelMeshReport rep;
  const std::vector<Solid> solids = read_solids(model.brep_path);
  const std::size_t nk = model.kernels.size();
  std::vector<const Solid*> solid(nk, nullptr);
  Vec3 lo = solids.front().box_lo, hi = solids.front().box_hi;
  for (const Solid& s : solids) {
    lo = {std::min(lo.x, s.box_lo.x), std::min(lo.y, s.box_lo.y), std::min(lo.z, s.box_lo.z)};
    hi = {std::max(hi.x, s.box_hi.x), std::max(hi.y, s.box_hi.y), std::max(hi.z, s.box_hi.z)};
  }
  const double tol = 1e-6 * dist(lo, hi);
  rep.kernels.resize(nk);
  for (std::size_t k = 0; k < nk; ++k) {
    const auto& sk = model.kernels[k];
    for (const Solid& s : solids)
      if (s.id == sk.volume) solid[k] = &s;
    if (!solid[k])
      throw InputError(model.brep_path + ": kernel " + std::to_string(k) + " names volume " + std::to_string(sk.volume) +
                       ", which the file does not have");
    auto& o = rep.kernels[k];
    o.volume = sk.volume;
    o.name = sk.name.empty() ? "kernel " + std::to_string(k) : sk.name;
    o.requested = sk.scheme;
    o.cad_volume = solid[k]->volume;
  }
  // Which kernels hold each face (2: an interior cut face; 1: on the solid's boundary).
  std::map<int, std::vector<int>> face_kernels;
  for (std::size_t k = 0; k < nk; ++k)
    for (const SolidFace& f : solid[k]->faces) face_kernels[f.id].push_back(static_cast<int>(k));
  for (const auto& [f, ks] : face_kernels) {
    if (ks.size() > 2)
      throw InputError(model.brep_path + ": face " + std::to_string(f) + " lies on " + std::to_string(ks.size()) + " kernels");
    if (ks.size() == 1 && !model.original_face.count(f))
      throw InputError(model.brep_path + ": face " + std::to_string(f) + " bounds only " + rep.kernels[static_cast<std::size_t>(ks[0])].name +
                       " but has no original face");
  }
  auto demote = [&](int k, const std::string& why) {
    auto& o = rep.kernels[static_cast<std::size_t>(k)];
    o.fallback = why;
    const std::string w = o.name + ": " + why + "; meshing it with tets";
    rep.warnings.push_back(w);
    say("warning: " + w);
  };

  // 1. Hex kernels.
  auto t = clock_type::now();
  std::map<int, Mesh> hex;
  std::set<int> mapped;  // hex kernels meshed by transfinite interpolation (the others swept)
  // Sweeps first, where a kernel is one.
  std::map<int, std::string> not_swept;  // hex candidates that are no sweep, and why
  std::map<int, subdivide::SweepSpec> sweeps;
  std::map<int, subdivide::MappedSpec> cubes;
  for (std::size_t k = 0; k < nk && options.hex; ++k) {
    if (model.kernels[k].scheme == subdivide::KernelScheme::Tet) continue;
    const int ki = static_cast<int>(k);
    const subdivide::SweepRecognition rec = subdivide::recognise_sweep(*solid[k]);
    if (rec.sweepable) {
      sweeps[ki] = rec.sweep;
      // A target shared with another kernel and a source on the boundary: swept the other way, so
      // that the shared face is meshed in 2D (as its neighbour meshes it) rather than reached by
      // translating the other end's mesh.
      const auto shared = [&](int f) { return face_kernels.count(f) && face_kernels.at(f).size() > 1; };
      // Only a one-to-one sweep (no source vertex without an image: the other way would lack one).
      if (rec.sweep.source_faces.size() <= 1 && rec.sweep.unmatched_vertices == 0 && rec.sweep.unmatched_target_vertices == 0 &&
          shared(rec.sweep.target_face) &&
          !shared(rec.sweep.source_face))
        sweeps[ki] = subdivide::reversed_sweep(*solid[k], rec.sweep);
      continue;
    }
    not_swept[ki] = "not sweepable (" + rec.reason + ")";
    if (const subdivide::MappedRecognition cube = subdivide::recognise_mapped(*solid[k]); cube.mappable)
      cubes[ki] = cube.spec;
    else
      not_swept[ki] += "; not mappable (" + cube.reason + ")";
  }
  // Interval assignment over all of them, so that shared curves get one count (kernel_intervals.hpp).
  KernelIntervals iv;
  if (options.assign_intervals && sweeps.size() + cubes.size() > 1) {
    std::vector<HexKernelIntervals> in;
    for (const auto& [ki, sw] : sweeps) {
      HexKernelIntervals h;
      h.kernel = ki;
      h.solid = solid[static_cast<std::size_t>(ki)];
      h.sweep_spec = sw;
      in.push_back(h);
    }
    for (const auto& [ki, cube] : cubes) {
      HexKernelIntervals h;
      h.kernel = ki;
      h.solid = solid[static_cast<std::size_t>(ki)];
      h.sweep = false;
      h.cube = cube;
      in.push_back(h);
    }
    KernelIntervalOptions io;
    io.size = options.size;
    io.layers = options.layers;
    io.bend_volume_budget = options.bend_volume_budget;
    io.quad = options.quad;
    try {
      iv = assign_kernel_intervals(in, io);
      rep.intervals_assigned = true;
      rep.interval_notes = iv.notes;
      say("interval assignment over " + std::to_string(in.size()) + " hex kernels: " + std::to_string(iv.edge_intervals.size()) +
          " curves" + (iv.with_source_faces ? "" : " (without the source faces' rows)") + ", " + std::to_string(iv.seconds).substr(0, 5) + " s");
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      const std::string w = std::string("interval assignment over the hex kernels failed (") + e.what() +
                            "); meshing each hex kernel on its own";
      rep.warnings.push_back(w);
      say("warning: " + w);
    }
    rep.seconds_intervals = iv.seconds;
  }
  // Sweeps stacked on one face (one's target is the next one's source: a pipe run) share its
  // quads: a sweep waits while its source face is the target of another pending sweep, and takes
  // the quads of a face another sweep has meshed instead of meshing it again.
  std::vector<int> order;
  {
    std::set<int> pending;
    for (const auto& [ki, sw] : sweeps) pending.insert(ki);
    while (!pending.empty()) {
      int next = *pending.begin();  // in a cycle: the first
      for (int k : pending) {
        bool waits = false;
        for (int j : pending)
          if (j != k && sweeps.at(j).target_face == sweeps.at(k).source_face && sweeps.at(k).source_faces.size() <= 1) waits = true;
        if (!waits) {
          next = k;
          break;
        }
      }
      order.push_back(next);
      pending.erase(next);
    }
  }
  for (const int ki : order) {
    const subdivide::SweepSpec& sw = sweeps.at(ki);
    SweepMeshOptions so;
    so.size = options.size;
    so.layers = options.layers;
    so.max_hexes = options.max_hexes_per_sweep;
    so.bend_volume_budget = options.bend_volume_budget;
    so.quad = options.quad;
    so.kernel = ki;
    use_kernel_intervals(iv, ki, so);
    // (Only with the joint interval assignment: without it each kernel keeps its own counts, and a
    // pair that disagrees loses the smaller one to tets, as KernelMeshOptions::assign_intervals says.)
    if (options.assign_intervals && sw.source_faces.size() <= 1)
      for (const auto& [hk, hm] : hex) {
        std::vector<std::array<Vec3, 4>> quads;
        for (std::size_t f = 0; f < hm.num_facets(); ++f) {
          if (hm.facet_entity[f] != sw.source_face || hm.facet_types[f] != CellType::Quad4) continue;
          const auto q = hm.facet(f);
          quads.push_back({hm.nodes[q[0]], hm.nodes[q[1]], hm.nodes[q[2]], hm.nodes[q[3]]});
        }
        if (quads.empty()) continue;
        so.source_quads[sw.source_face] = std::move(quads);
        break;
      }
    try {
      say(rep.kernels[static_cast<std::size_t>(ki)].name + ": sweeping from face " + std::to_string(sw.source_face) +
          " to face " + std::to_string(sw.target_face) +
          (so.layers > 0 ? " in " + std::to_string(so.layers) + " layers" : std::string()));
      hex.emplace(ki, sweep_mesh(*solid[static_cast<std::size_t>(ki)], sw, so));
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      not_swept[ki] = std::string("the sweep failed (") + e.what() + ")";
      if (const subdivide::MappedRecognition cube = subdivide::recognise_mapped(*solid[static_cast<std::size_t>(ki)]); cube.mappable)
        cubes[ki] = cube.spec;
    }
  }
  // Then transfinite interpolation where a kernel is a logical cube, taking the nodes the hex
  // kernels meshed so far have on its edges (so that shared faces can agree).
  for (const auto& [ki, swept_why] : not_swept) {
    const Solid& s = *solid[static_cast<std::size_t>(ki)];
    std::string why = swept_why;
    if (auto cube = cubes.find(ki); cube != cubes.end()) {
      MappedHexOptions mo;
      mo.size = options.size;
      mo.kernel = ki;
      if (auto it = iv.mapped.find(ki); it != iv.mapped.end()) mo.intervals = it->second;
      std::set<int> edges;
      for (const SolidEdge& e : s.edges) edges.insert(e.id);
      for (const auto& [hk, hm] : hex) {
        std::vector<int> identity(hm.nodes.size());
        for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
        for (const auto& [c, cn] : hex_curves(hm, identity, hm.nodes, *solid[static_cast<std::size_t>(hk)])) {
          const int ei = s.edge_index(c);
          if (!edges.count(c) || cn.closed || ei < 0) continue;
          const SolidEdge& e = s.edges[static_cast<std::size_t>(ei)];
          const int v0 = s.vertex_index(e.v0);
          if (v0 < 0) continue;
          std::vector<Vec3> pts;
          for (int v : cn.nodes) pts.push_back(hm.nodes[static_cast<std::size_t>(v)]);
          const Vec3 p0 = s.vertices[static_cast<std::size_t>(v0)].point;
          if (dist(pts.back(), p0) < dist(pts.front(), p0)) std::reverse(pts.begin(), pts.end());
          mo.edge_nodes.emplace(c, std::move(pts));
        }
      }
      try {
        say(rep.kernels[static_cast<std::size_t>(ki)].name + ": " + why + "; a logical cube: mapped hexes");
        hex.emplace(ki, mapped_hex_mesh(s, cube->second, mo));
        mapped.insert(ki);
        continue;
      } catch (const UsageError&) {
        throw;
      } catch (const Error& e) {
        why += std::string("; mapped meshing failed (") + e.what() + ")";
      }
    }
    demote(ki, why);
  }
  rep.seconds_hex = seconds_since(t);

  const detail::GmshSurfaceOutput* surface = nullptr;
  detail::GmshSurfaceOutput surface_store;
  std::map<int, int> surface_face;  // face tag -> index in surface->faces
  std::map<int, int> surface_curve;
  Mesh out;
  // Elements per circle on the tet kernels' curved faces: raised (twice at most) when the model's
  // volume comes out more than 0.45% off and the tets carry a part of that (see below).
  double per_circle = options.elements_per_circle;
  int volume_retries = 0;
  while (true) {
    ++rep.attempts;
    // 2. Hex kernels agree on every face and curve they share; the smaller of a pair that does not goes to tets.
    HexAssembly ha = assemble_hex(hex, solid, tol);
    while (auto mm = find_mismatch(ha)) {
      const int drop = solid[static_cast<std::size_t>(mm->a)]->volume < solid[static_cast<std::size_t>(mm->b)]->volume ? mm->a : mm->b;
      const int keep = drop == mm->a ? mm->b : mm->a;
      demote(drop, "its hex mesh on " + mm->what + " differs from that of " + rep.kernels[static_cast<std::size_t>(keep)].name);
      hex.erase(drop);
      ha = assemble_hex(hex, solid, tol);
    }
    std::vector<int> tets;
    for (std::size_t k = 0; k < nk; ++k)
      if (!hex.count(static_cast<int>(k))) tets.push_back(static_cast<int>(k));
    // The hex nodes of each curve (any hex kernel's: they agree now) and the faces with hex quads.
    std::map<int, const CurveNodes*> curve_hex;
    std::map<int, std::set<int>> curve_hex_kernels;
    for (const auto& [k, cs] : ha.curves)
      for (const auto& [c, cn] : cs) curve_hex[c] = &cn, curve_hex_kernels[c].insert(k);
    std::map<int, int> face_hex;  // face -> a hex kernel with quads on it
    for (const auto& [k, fs] : ha.faces)
      for (const auto& [f, keys] : fs) face_hex[f] = k;

    std::vector<Vec3> nodes = ha.nodes;
    std::optional<TetFailure> failure;
    std::map<int, Mesh> tet_mesh;                      // kernel -> tet mesh (local ids)
    std::map<int, std::vector<int>> tet_global;        // kernel -> local node -> global
    std::map<int, std::map<int, std::vector<std::vector<int>>>> tet_face_facets;  // kernel -> face -> facets (global)

    if (!tets.empty()) {
      // 3. Gmsh's surface mesh of the model with the hex curves' node counts (once, unless the hex set changed).
      t = clock_type::now();
      detail::GmshSurfaceInput in;
      in.brep_path = model.brep_path;
      in.size = options.size;
      in.timeout_seconds = options.surface_timeout_seconds;
      for (const auto& [c, cn] : curve_hex) {
        in.curves.push_back(c);
        in.curve_nodes.push_back(static_cast<int>(cn->nodes.size()));
      }
      say("meshing the faces of " + std::to_string(tets.size()) + " tet kernel" + (tets.size() == 1 ? "" : "s") +
          " (Gmsh, " + std::to_string(in.curves.size()) + " curves fixed by the hex kernels)");
      // Our curvature sizes at the points first (options.elements_per_circle and volume budget:
      // the chords on holes and fillets keep the volume within 0.5%, as for whole tet solids);
      // Gmsh 4.8's own curvature sizing crashes on some faces: then uniform sizes, then other
      // algorithms (as the solid reader does).
      std::string first_failure;
      struct Attempt {
        int algorithm;
        double curvature, per_circle;
      };
      in.volume_tolerance = options.volume_tolerance;
      in.min_points_per_circle = options.min_elements_per_circle;
      for (const Attempt& a : {Attempt{6, 0, per_circle}, Attempt{6, 20, 0}, Attempt{6, 0, 0}, Attempt{5, 0, 0},
                               Attempt{1, 0, 0}}) {
        in.algorithm = a.algorithm;
        in.curvature = a.curvature;
        in.points_per_circle = a.per_circle;
        surface_store = detail::GmshSurfaceOutput{};
        surface_entry()(in, surface_store);
        for (std::size_t i = 0; i < surface_store.faces.size() && surface_store.code == 0; ++i)
          if (surface_store.face_triangles[i].empty()) {
            surface_store.code = 1;
            surface_store.message = "Gmsh's surface mesher left face " + std::to_string(surface_store.faces[i]) + " empty";
          }
        if (surface_store.code == 0) break;
        if (first_failure.empty()) first_failure = surface_store.message;
        if (surface_store.message.find("did not finish") != std::string::npos) break;  // a loop: do not wait again
      }
      rep.seconds_surface += seconds_since(t);
      if (surface_store.code != 0) {
        const std::string why = "Gmsh's surface mesher failed on the model (" + first_failure + ")";
        for (const auto& [k, m] : hex) demote(k, why);
        rep.warnings.push_back(why + ": every kernel meshed with tets on the solid reader's triangulation");
        say("warning: " + rep.warnings.back());
        hex.clear();
        t = clock_type::now();
        out = tets_on_reader_surfaces(model, solid, face_kernels, options, tol);
        rep.seconds_tet += seconds_since(t);
        break;
      }
      surface = &surface_store;
      surface_face.clear();
      surface_curve.clear();
      for (std::size_t i = 0; i < surface->faces.size(); ++i) surface_face[surface->faces[i]] = static_cast<int>(i);
      for (std::size_t i = 0; i < surface->curve_tags.size(); ++i) surface_curve[surface->curve_tags[i]] = static_cast<int>(i);
      std::unordered_map<long, std::size_t> gidx;
      for (std::size_t i = 0; i < surface->node_tags.size(); ++i) gidx[surface->node_tags[i]] = i;
      auto gpos = [&](long tag) {
        const auto it = gidx.find(tag);
        if (it == gidx.end()) throw InternalError("mesh_kernels: Gmsh's mesh names a missing node");
        return Vec3{surface->xyz[3 * it->second], surface->xyz[3 * it->second + 1], surface->xyz[3 * it->second + 2]};
      };
      // Gmsh's nodes on hex curves become the hex nodes, by order along the curve.
      std::unordered_map<long, int> to_global;
      for (const auto& [c, cn] : curve_hex) {
        const auto it = surface_curve.find(c);
        if (it == surface_curve.end()) continue;
        const auto& chain = surface->curve_chain[static_cast<std::size_t>(it->second)];
        std::vector<Vec3> gp;
        for (long tag : chain) gp.push_back(gpos(tag));
        const auto m = match_chain(gp, *cn, surface->curve_closed[static_cast<std::size_t>(it->second)] != 0, nodes);
        if (!m) {
          failure = TetFailure{"Gmsh's mesh of curve " + std::to_string(c) + " has " + std::to_string(chain.size()) +
                                   " nodes, the hex mesh " + std::to_string(cn->nodes.size()),
                               curve_hex_kernels[c]};
          break;
        }
        for (std::size_t i = 0; i < chain.size(); ++i) to_global.emplace(chain[i], (*m)[i]);
      }
      // Other Gmsh nodes: a hex node at the same place (a vertex touching a hex kernel), else new.
      PointIndex hex_index(tol);
      for (std::size_t i = 0; i < ha.nodes.size(); ++i) hex_index.insert(static_cast<int>(i), ha.nodes[i]);
      auto global_of = [&](long tag) {
        auto it = to_global.find(tag);
        if (it != to_global.end()) return it->second;
        const Vec3 p = gpos(tag);
        int id = hex_index.find(ha.nodes, p);
        if (id < 0) {
          id = static_cast<int>(nodes.size());
          nodes.push_back(p);
        }
        to_global.emplace(tag, id);
        return id;
      };

      // 4. Tets of each remaining kernel, from its faces: the hex quads where it meets a hex kernel
      // (reversed: outward from this kernel), Gmsh's triangles (oriented outward) elsewhere.
      t = clock_type::now();
      for (std::size_t ti = 0; ti < tets.size() && !failure; ++ti) {
        const int k = tets[ti];
        const Solid& s = *solid[static_cast<std::size_t>(k)];
        Mesh b;
        b.dimension = 3;
        std::map<int, int> local;  // global -> local
        std::vector<int>& g = tet_global[k];
        auto loc = [&](int gid) {
          auto [it, fresh] = local.emplace(gid, static_cast<int>(b.nodes.size()));
          if (fresh) {
            b.add_node(nodes[static_cast<std::size_t>(gid)]);
            g.push_back(gid);
          }
          return it->second;
        };
        std::set<int> hex_neighbours;
        for (const SolidEdge& e : s.edges)
          if (curve_hex_kernels.count(e.id)) hex_neighbours.insert(curve_hex_kernels[e.id].begin(), curve_hex_kernels[e.id].end());
        for (const SolidFace& f : s.faces) {
          auto& facets = tet_face_facets[k][f.id];
          std::vector<int> ids;
          if (auto hf = face_hex.find(f.id); hf != face_hex.end()) {
            hex_neighbours.insert(hf->second);
            const Mesh& hm = hex.at(hf->second);
            const auto& hg = ha.global.at(hf->second);
            for (std::size_t q = 0; q < hm.num_facets(); ++q) {
              if (hm.facet_entity[q] != f.id) continue;
              const auto v = hm.facet(q);
              std::vector<int> gids;
              for (auto it = v.rbegin(); it != v.rend(); ++it) gids.push_back(hg[static_cast<std::size_t>(*it)]);
              ids.clear();
              for (int x : gids) ids.push_back(loc(x));
              b.add_facet(hm.facet_types[q], ids, f.id);
              facets.push_back(gids);
            }
            continue;
          }
          const auto sf = surface_face.find(f.id);
          if (sf == surface_face.end() || surface->face_triangles[static_cast<std::size_t>(sf->second)].empty()) {
            failure = TetFailure{"Gmsh left face " + std::to_string(f.id) + " of " + rep.kernels[static_cast<std::size_t>(k)].name + " unmeshed",
                                 hex_neighbours};
            break;
          }
          const auto& tri = surface->face_triangles[static_cast<std::size_t>(sf->second)];
          std::vector<std::array<Vec3, 3>> pos;
          for (std::size_t i = 0; i + 2 < tri.size(); i += 3) pos.push_back({gpos(tri[i]), gpos(tri[i + 1]), gpos(tri[i + 2])});
          const bool flip = face_orientation(pos, s, f.id) < 0;
          for (std::size_t i = 0; i + 2 < tri.size(); i += 3) {
            std::vector<int> gids{global_of(tri[i]), global_of(tri[i + 1]), global_of(tri[i + 2])};
            if (flip) std::swap(gids[1], gids[2]);
            ids.clear();
            for (int x : gids) ids.push_back(loc(x));
            b.add_facet(CellType::Tri3, ids, f.id);
            facets.push_back(gids);
          }
        }
        if (failure) break;
        TetMeshOptions to = options.tet;
        to.size = options.size;
        to.kernel = k;
        say(rep.kernels[static_cast<std::size_t>(k)].name + ": tets from " + std::to_string(b.num_facets()) + " boundary facets");
        try {
          tet_mesh.emplace(k, mesh_volume_tets(b, to));
        } catch (const UsageError&) {
          throw;
        } catch (const Error& e) {
          failure = TetFailure{rep.kernels[static_cast<std::size_t>(k)].name + ": " + e.what(), hex_neighbours};
        }
      }
      rep.seconds_tet += seconds_since(t);
    }
    // The volume: the chords of curved faces at elements_per_circle keep solid parts within 0.45%
    // (and the budget thins them out where they cost little), but a thin curved wall loses about
    // the same share of its volume as a solid of its outer radius would (a revolved cup of wall 1
    // at 26 per circle: its tet kernel 0.82% short, the part 0.72%). Measured on the tets made:
    // if the part is more than 0.45% off and the tets account for a fifth of that, their faces are
    // meshed again with twice the elements per circle (at most twice).
    if (!failure && !tet_mesh.empty() && volume_retries < 2 && model.solid_volume > 0) {
      // Mesh volume minus CAD volume, summed over the kernels of `meshes`.
      auto error_of = [&](const std::map<int, Mesh>& meshes) {
        double e = 0;
        for (const auto& [k, m] : meshes) {
          for (std::size_t c = 0; c < m.num_cells(); ++c) e += signed_cell_volume(m, c);
          e -= solid[static_cast<std::size_t>(k)]->volume;
        }
        return e;
      };
      const double tet_err = error_of(tet_mesh);
      const double total = (error_of(hex) + tet_err) / model.solid_volume, tets_share = tet_err / model.solid_volume;
      if (std::fabs(total) > 0.0045 && std::fabs(tets_share) > 0.2 * std::fabs(total) && (total > 0) == (tets_share > 0)) {
        ++volume_retries;
        per_circle *= 2;
        std::ostringstream m;
        m << "the volume is " << 100 * total << "% off (" << 100 * tets_share << "% in the tets): meshing the tet kernels' faces again with "
          << per_circle << " elements per circle";
        say(m.str());
        continue;
      }
    }
    if (failure) {
      if (failure->hex_to_drop.empty()) throw InternalError("mesh_kernels: " + failure->why);
      for (int k : failure->hex_to_drop) {
        demote(k, "its neighbour's tets could not be made on its mesh (" + failure->why + ")");
        hex.erase(k);
      }
      continue;
    }

    // 5. Assembly.
    out = Mesh{};
    out.dimension = 3;
    out.nodes = nodes;
    for (const auto& [k, m] : hex) {
      const auto& g = ha.global.at(k);
      std::vector<int> ids;
      for (std::size_t c = 0; c < m.num_cells(); ++c) {
        ids.clear();
        for (int v : m.cell(c)) ids.push_back(g[static_cast<std::size_t>(v)]);
        out.add_cell(m.cell_types[c], ids, k);
      }
    }
    for (auto& [k, m] : tet_mesh) {
      auto& g = tet_global[k];
      for (std::size_t i = g.size(); i < m.nodes.size(); ++i) {  // TetGen's and the pyramids' new nodes
        g.push_back(static_cast<int>(out.nodes.size()));
        out.nodes.push_back(m.nodes[i]);
      }
      std::vector<int> ids;
      for (std::size_t c = 0; c < m.num_cells(); ++c) {
        ids.clear();
        for (int v : m.cell(c)) ids.push_back(g[static_cast<std::size_t>(v)]);
        out.add_cell(m.cell_types[c], ids, k);
      }
    }
    for (const auto& [f, ks] : face_kernels) {
      if (ks.size() != 1) continue;  // an interior cut face
      const int k = ks[0];
      const int entity = model.original_face.at(f);
      if (auto it = hex.find(k); it != hex.end()) {
        const auto& g = ha.global.at(k);
        std::vector<int> ids;
        for (std::size_t q = 0; q < it->second.num_facets(); ++q) {
          if (it->second.facet_entity[q] != f) continue;
          ids.clear();
          for (int v : it->second.facet(q)) ids.push_back(g[static_cast<std::size_t>(v)]);
          out.add_facet(it->second.facet_types[q], ids, entity);
        }
      } else {
        for (const auto& ids : tet_face_facets[k][f])
          out.add_facet(ids.size() == 3 ? CellType::Tri3 : CellType::Quad4, ids, entity);
      }
    }
    break;
  }

  // Nodes no cell uses (Gmsh's on faces of hex kernels are never created; hex nodes are all used),
  // dropped all the same so that the numbering is dense.
  {
    std::vector<int> renum(out.nodes.size(), -1);
    for (int v : out.cell_nodes) renum[static_cast<std::size_t>(v)] = 0;
    std::vector<Vec3> kept;
    for (std::size_t i = 0; i < out.nodes.size(); ++i)
      if (renum[i] == 0) renum[i] = static_cast<int>(kept.size()), kept.push_back(out.nodes[i]);
    out.nodes = std::move(kept);
    for (int& v : out.cell_nodes) v = renum[static_cast<std::size_t>(v)];
    for (int& v : out.facet_nodes) v = renum[static_cast<std::size_t>(v)];
  }
  out.kernel_names.resize(nk);
  out.kernel_schemes.resize(nk);
  for (std::size_t k = 0; k < nk; ++k) {
    auto& o = rep.kernels[k];
    o.scheme = !hex.count(static_cast<int>(k)) ? MeshScheme::Tet
               : mapped.count(static_cast<int>(k)) ? MeshScheme::Mapped
                                                   : MeshScheme::Sweep;
    out.kernel_names[k] = o.name;
    out.kernel_schemes[k] = o.scheme;
  }
  for (std::size_t c = 0; c < out.num_cells(); ++c) {
    const double v = signed_cell_volume(out, c);
    auto& o = rep.kernels[static_cast<std::size_t>(out.cell_kernel[c])];
    ++o.cells;
    o.mesh_volume += v;
    rep.mesh_volume += v;
    if (out.cell_types[c] == CellType::Hex8) rep.hex_volume += v;
  }
  rep.hex_share = rep.mesh_volume > 0 ? rep.hex_volume / rep.mesh_volume : 0;
  const AssemblyCheck check = check_assembly(out, tol);
  if (!check.valid())
    throw InternalError("mesh_kernels: the assembled mesh of " + model.brep_path + " is not valid (" +
                        std::to_string(check.duplicate_nodes) + " duplicate nodes, " + std::to_string(check.non_manifold_faces) +
                        " faces of more than two cells, " + std::to_string(check.open_faces) + " open faces, " +
                        std::to_string(check.stray_facets) + " stray facets)");
  if (report) *report = std::move(rep);
  return out;
}

}  // namespace medmesh::meshing
