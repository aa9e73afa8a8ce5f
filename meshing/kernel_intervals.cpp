// Interval assignment over the hex kernels of a solid (see kernel_intervals.hpp).
#include "meshing/kernel_intervals.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/interval_assignment.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::meshing {
namespace {

double polyline_length(const std::vector<Vec3>& p) {
  double l = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) l += dist(p[i], p[i + 1]);
  return l;
}

// The problem under construction: variables with targets, and rows.
struct Builder {
  IntervalProblem prob;
  int dummy = -1;
  std::map<int, int> edge_var;  // BREP edge id -> variable

  int add(double target, int min_n = 1, int fixed = -1) {
    prob.target.push_back(std::max(target, 1e-6));
    prob.min_intervals.push_back(min_n);
    prob.fixed.push_back(fixed);
    return static_cast<int>(prob.target.size()) - 1;
  }
  int edge(const SolidEdge& e, double size) {
    auto it = edge_var.find(e.id);
    if (it != edge_var.end()) return it->second;
    return edge_var[e.id] = add(polyline_length(e.polyline) / size);
  }
  // sum(a) = sum(b): a mapped row whose other two sides are the one free dummy.
  void equal(std::vector<int> a, std::vector<int> b) {
    if (dummy < 0) dummy = add(1.0);
    IntervalKernel k;
    k.scheme = KernelScheme::Mapped;
    k.sides = {std::move(a), {dummy}, std::move(b), {dummy}};
    prob.kernels.push_back(std::move(k));
  }
};

// The source face of a sweep as the sweep mesher subdivides it, or null if it cannot be read.
std::shared_ptr<subdivide::Subdivision2D> source_subdivision(const Solid& s, int face, std::string& why) {
  try {
    auto f = std::make_shared<Face>(read_cad_face(s.source, face));
    const MedialObject mo = compute_medial_axis_2d(FacePtr(f));
    return std::make_shared<subdivide::Subdivision2D>(subdivide::subdivide_face(mo, {}));
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    why = e.what();
    return nullptr;
  }
}

}  // namespace

KernelIntervals assign_kernel_intervals(const std::vector<HexKernelIntervals>& kernels,
                                        const KernelIntervalOptions& options) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("assign_kernel_intervals: the size must be positive");
  if (options.layers < 0) throw InvalidArgument("assign_kernel_intervals: layers must be >= 0");
  for (const HexKernelIntervals& k : kernels)
    if (!k.solid) throw InvalidArgument("assign_kernel_intervals: kernel " + std::to_string(k.kernel) + " has no solid");
  const auto t0 = std::chrono::steady_clock::now();
  KernelIntervals out;
  QuadMeshOptions qopt = options.quad;
  qopt.size = options.size;

  // The source faces' subdivisions (made once; their rows are used in the first attempt only).
  auto source_faces = [](const subdivide::SweepSpec& sw) {
    return sw.source_faces.empty() ? std::vector<int>{sw.source_face} : sw.source_faces;
  };
  std::map<std::pair<int, int>, std::shared_ptr<const subdivide::Subdivision2D>> source_sd;  // (kernel, face)
  for (const HexKernelIntervals& k : kernels) {
    if (!k.sweep) continue;
    for (int f : source_faces(k.sweep_spec)) {
      // A face two sweeps start from (a cap under a boss) is subdivided once.
      if (auto it = out.source_subdivisions.find(f); it != out.source_subdivisions.end()) {
        source_sd[{k.kernel, f}] = it->second;
        continue;
      }
      std::string why;
      std::shared_ptr<const subdivide::Subdivision2D> sd = source_subdivision(*k.solid, f, why);
      if (!sd) out.notes.push_back("source face " + std::to_string(f) + " of kernel " + std::to_string(k.kernel) + " left out: " + why);
      else out.source_subdivisions[f] = sd;
      source_sd[{k.kernel, f}] = std::move(sd);
    }
  }

  std::map<std::pair<int, int>, bool> face_feasible;  // (kernel, face) -> its own rows have a solution
  // Faces whose own rows take part in a conflict: relaxed to the even total, one per retry (as the
  // quad mesher relaxes a kernel by a corner), until the rest has a solution; then all of them.
  std::set<std::pair<int, int>> relaxed;
  const int max_attempts = static_cast<int>(source_sd.size()) + 2;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    const bool faces = attempt + 1 < max_attempts;
    std::vector<std::pair<int, int>> row_face;  // per row: the (kernel, face) whose own row it is
    Builder b;
    std::map<int, int> layer_var;
    for (const HexKernelIntervals& k : kernels) {
      const Solid& s = *k.solid;
      if (!k.sweep) {
        // The four edges of each logical direction are equal.
        for (int d = 0; d < 3; ++d) {
          const int e0 = s.edge_index(k.cube.edges[static_cast<std::size_t>(4 * d)]);
          if (e0 < 0) throw InvalidArgument("assign_kernel_intervals: a cube edge is not an edge of its solid");
          const int v0 = b.edge(s.edges[static_cast<std::size_t>(e0)], options.size);
          for (int j = 1; j < 4; ++j) {
            const int ej = s.edge_index(k.cube.edges[static_cast<std::size_t>(4 * d + j)]);
            if (ej < 0) throw InvalidArgument("assign_kernel_intervals: a cube edge is not an edge of its solid");
            b.equal({v0}, {b.edge(s.edges[static_cast<std::size_t>(ej)], options.size)});
          }
        }
        continue;
      }
      const subdivide::SweepSpec& sw = k.sweep_spec;
      const int L = b.add(sw.height / options.size, 1, options.layers > 0 ? options.layers : -1);
      layer_var[k.kernel] = L;
      const Vec3 shift = normalized(sw.direction) * sw.height;
      std::vector<const SolidEdge*> target_edges;
      for (const SolidEdge& e : s.edges)
        if (std::find(e.faces.begin(), e.faces.end(), sw.target_face) != e.faces.end()) target_edges.push_back(&e);
      const std::vector<int> sources = source_faces(sw);
      for (const SolidEdge& e : s.edges) {
        bool on_source = false;
        for (int f : e.faces) on_source |= std::find(sources.begin(), sources.end(), f) != sources.end();
        const bool on_target = std::find(e.faces.begin(), e.faces.end(), sw.target_face) != e.faces.end();
        const int v = b.edge(e, options.size);
        if (!on_source && !on_target) {
          b.equal({v}, {L});
          continue;
        }
        // Edges between two source faces are inside the swept section: no target curve.
        if (!on_source || e.polyline.empty() || (sources.size() > 1 && !sw.linking_face_of_edge.count(e.id))) continue;
        // The target curve this one is swept onto: the one nearest to its translated middle.
        const Vec3 mid = e.polyline[e.polyline.size() / 2] + shift;
        const SolidEdge* best = nullptr;
        double bd = 1e300;
        for (const SolidEdge* t : target_edges) {
          const double d = distance_to_polyline(mid, t->polyline);
          if (d < bd) bd = d, best = t;
        }
        if (best) b.equal({v}, {b.edge(*best, options.size)});
      }
      // The source faces' own 2D rows, tied to their curves by their pieces. A face whose rows
      // have no solution on their own (its quad mesher adds corners to them) and every face in the
      // second attempt get only the condition every quad mesh meets: an even number of boundary
      // intervals (sum = 2 m, a row with the free m twice on one side).
      for (int f : sources) {
        const auto& sd = source_sd[{k.kernel, f}];
        IntervalProblem fp;
        bool own = faces && sd && !relaxed.count({k.kernel, f});
        if (own) {
          fp = quad_interval_problem(*sd, source_face_quad_options(qopt, sd->face->area(), sw.source_area));
          auto [it, fresh] = face_feasible.emplace(std::make_pair(k.kernel, f), true);
          if (fresh) {
            try {
              assign_intervals(fp);
            } catch (const InputError&) {
              it->second = false;
            }
          }
          own = it->second;
        }
        if (!own) {
          std::vector<int> boundary;
          for (const SolidEdge& e : s.edges)
            if (std::find(e.faces.begin(), e.faces.end(), f) != e.faces.end()) boundary.push_back(b.edge(e, options.size));
          if (boundary.empty()) continue;
          const int m = b.add(0.5 * static_cast<double>(boundary.size()));
          b.equal(boundary, {m, m});
          continue;
        }
        const int offset = static_cast<int>(b.prob.target.size());
        for (std::size_t c = 0; c < fp.target.size(); ++c)
          b.add(fp.target[c], fp.min_intervals.empty() ? 1 : fp.min_intervals[c], fp.fixed.empty() ? -1 : fp.fixed[c]);
        for (IntervalKernel ik : fp.kernels) {
          for (auto& side : ik.sides)
            for (int& c : side) c += offset;
          b.prob.kernels.push_back(std::move(ik));
          row_face.resize(b.prob.kernels.size(), {-1, -1});
          row_face.back() = {k.kernel, f};
        }
        std::map<int, std::vector<int>> pieces;
        for (std::size_t c = 0; c < sd->curves.size(); ++c)
          if (sd->curves[c].role == subdivide::CurveRole::Boundary)
            pieces[sd->curves[c].object_edge].push_back(offset + static_cast<int>(c));
        for (auto& [edge, cs] : pieces) {
          const int ei = s.edge_index(edge);
          if (ei >= 0) b.equal(cs, {b.edge(s.edges[static_cast<std::size_t>(ei)], options.size)});
        }
      }
    }
    out.variables = static_cast<int>(b.prob.target.size());
    out.rows = static_cast<int>(b.prob.kernels.size());
    IntervalSolution sol;
    try {
      IntervalOptions io;
      io.objective = IntervalObjective::Stretch;
      io.max_branch_nodes = options.max_branch_nodes;
      sol = assign_intervals(b.prob, io);
    } catch (const IntervalInfeasible& e) {
      if (!faces) throw;
      // The first face with a row in the conflict is relaxed; none: all of them at once.
      std::pair<int, int> culprit{-1, -1};
      for (int r : e.kernels)
        if (r >= 0 && r < static_cast<int>(row_face.size()) && row_face[static_cast<std::size_t>(r)].first >= 0) {
          culprit = row_face[static_cast<std::size_t>(r)];
          break;
        }
      if (culprit.first < 0) attempt = max_attempts - 2;  // next: without any face's own rows
      else relaxed.insert(culprit);
      continue;
    } catch (const InputError& e) {
      if (!faces) throw;
      attempt = max_attempts - 2;
      continue;
    }
    if (!relaxed.empty() && faces)
      out.notes.push_back(std::to_string(relaxed.size()) + " source face" + (relaxed.size() == 1 ? "" : "s") +
                          " relaxed to an even total (their own rows conflict with the neighbours')");
    if (!faces) out.notes.push_back("solved without the source faces' own rows (only their even totals)");
    out.with_source_faces = faces;
    out.optimal = sol.optimal;
    out.cost = sol.cost;
    for (const auto& [id, v] : b.edge_var) out.edge_intervals[id] = sol.intervals[static_cast<std::size_t>(v)];
    for (const auto& [k, v] : layer_var) out.layers[k] = sol.intervals[static_cast<std::size_t>(v)];
    for (const HexKernelIntervals& k : kernels) {
      if (k.sweep) continue;
      std::array<int, 3> n{};
      for (int d = 0; d < 3; ++d) n[static_cast<std::size_t>(d)] = out.edge_intervals.at(k.cube.edges[static_cast<std::size_t>(4 * d)]);
      out.mapped[k.kernel] = n;
    }
    break;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace medmesh::meshing
