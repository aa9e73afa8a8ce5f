// Interval assignment over the hex kernels of a solid (see kernel_intervals.hpp).
#include "meshing/kernel_intervals.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <set>

#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/interval_assignment.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::meshing {
namespace {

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

// Heights along a sweep (from its source plane) that cut its linking sides: 0, the heights of
// the vertices of linking curves that lie on neither the source nor the target side, and the
// sweep's height; consecutive heights closer than `tol` are one.
struct Bands {
  std::vector<double> cuts;
  double tol = 0;
  const subdivide::SweepSpec* sweep = nullptr;
  double at(const Vec3& p) const { return sweep->progress(p); }
  double height(const Solid& s, int vertex) const {
    const int vi = s.vertex_index(vertex);
    return vi < 0 ? 0.0 : at(s.vertices[static_cast<std::size_t>(vi)].point);
  }
  // The heights of an edge's ends, lower first (from its polyline if it has no vertices).
  std::pair<double, double> span(const Solid& s, const SolidEdge& e) const {
    double a = e.v0 >= 0 ? height(s, e.v0) : e.polyline.empty() ? 0.0 : at(e.polyline.front());
    double c = e.v1 >= 0 ? height(s, e.v1) : e.polyline.empty() ? 0.0 : at(e.polyline.back());
    return {std::min(a, c), std::max(a, c)};
  }
};

Bands linking_bands(const Solid& s, const subdivide::SweepSpec& sw, const std::vector<int>& sources) {
  Bands b;
  b.sweep = &sw;
  b.tol = 1e-6 * std::max(sw.height, 1e-300);
  std::set<int> ends;  // vertices on the source or target side
  for (const SolidFace& f : s.faces)
    if (f.id == sw.target_face || std::find(sources.begin(), sources.end(), f.id) != sources.end())
      ends.insert(f.vertices.begin(), f.vertices.end());
  b.cuts = {0.0, sw.height};
  for (const SolidEdge& e : s.edges) {
    bool side = false;
    for (int f : e.faces)
      side |= f == sw.target_face || std::find(sources.begin(), sources.end(), f) != sources.end();
    if (side) continue;
    for (int v : {e.v0, e.v1}) {
      if (v < 0 || ends.count(v)) continue;
      const double h = b.height(s, v);
      if (h > b.tol && h < sw.height - b.tol) b.cuts.push_back(h);
    }
  }
  std::sort(b.cuts.begin(), b.cuts.end());
  std::vector<double> kept;
  for (double h : b.cuts)
    if (kept.empty() || h - kept.back() > b.tol) kept.push_back(h);
  kept.back() = sw.height;
  b.cuts = std::move(kept);
  return b;
}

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

// A sweep's source side: its faces (one, or several for a split side).
std::vector<int> source_faces_of(const subdivide::SweepSpec& sw) {
  return sw.source_faces.empty() ? std::vector<int>{sw.source_face} : sw.source_faces;
}

// The curve among `targets` that sweep `sw` carries source curve `e` onto: the one nearest to e's
// moved middle (null if none).
const SolidEdge* swept_image(const subdivide::SweepSpec& sw, const SolidEdge& e, const std::vector<const SolidEdge*>& targets) {
  if (e.polyline.empty()) return nullptr;
  const Vec3 mid = sw.moved(e.polyline[e.polyline.size() / 2], 1);
  const SolidEdge* best = nullptr;
  double bd = 1e300;
  for (const SolidEdge* t : targets)
    if (!t->polyline.empty())
      if (const double d = distance_to_polyline(mid, t->polyline); d < bd) bd = d, best = t;
  return best;
}

// The edges of `s` on face `face`.
std::vector<const SolidEdge*> edges_on_face(const Solid& s, int face) {
  std::vector<const SolidEdge*> out;
  for (const SolidEdge& e : s.edges)
    if (std::find(e.faces.begin(), e.faces.end(), face) != e.faces.end()) out.push_back(&e);
  return out;
}

// An edge inside a split source side (`inner_edges`) that one face's subdivision cuts into pieces
// and the other has whole (a thin ring's corner squares against the wider ring round it): both
// faces put its nodes where that face's pieces put them (each piece uniform, with the counts the
// assignment gave them: `intervals`, the subdivisions' curves from `face_offset`), into
// out.edge_gradings. Spread evenly over the edge instead, the pieces' ends move (a corner square 1
// wide got its cut end 2.8 along) and the thin face's corner quads fold.
void grade_split_source_edges(const std::vector<HexKernelIntervals>& kernels,
                              const std::map<std::pair<int, int>, std::shared_ptr<const subdivide::Subdivision2D>>& source_sd,
                              const std::map<std::pair<int, int>, int>& face_offset, const std::set<int>& inner_edges,
                              const std::vector<int>& intervals, KernelIntervals& out) {
  struct Use {
    const subdivide::Subdivision2D* sd;
    std::vector<int> curves;
    int offset;
  };
  std::map<int, std::vector<Use>> uses;  // edge -> its uses by distinct subdivisions
  for (const auto& [kf, offset] : face_offset) {
    const auto it = source_sd.find(kf);
    if (it == source_sd.end() || !it->second) continue;
    const subdivide::Subdivision2D* sd = it->second.get();
    std::map<int, std::vector<int>> by_edge;
    for (std::size_t c = 0; c < sd->curves.size(); ++c)
      if (sd->curves[c].role == subdivide::CurveRole::Boundary && inner_edges.count(sd->curves[c].object_edge))
        by_edge[sd->curves[c].object_edge].push_back(static_cast<int>(c));
    for (auto& [e, cs] : by_edge) {
      auto& list = uses[e];
      if (std::none_of(list.begin(), list.end(), [&](const Use& u) { return u.sd == sd; })) list.push_back({sd, cs, offset});
    }
  }
  // Every hex kernel with the edge must mesh it from one of its source faces (where the quad
  // mesher takes the grading): on a sweep's target face alone it would be the image of another
  // curve's nodes, and a mapped kernel spaces it evenly. Where a sweep carries the edge onto
  // its target (a linking edge), that target curve takes the grading's image: no other hex
  // kernel may have it (it would mesh it evenly or from its own source).
  auto on_sources_only = [&](int e) {
    for (const HexKernelIntervals& k : kernels) {
      const int ei = k.solid->edge_index(e);
      if (ei < 0) continue;
      if (!k.sweep) return false;
      const subdivide::SweepSpec& sw = k.sweep_spec;
      const std::vector<int> src = source_faces_of(sw);
      const SolidEdge& se = k.solid->edges[static_cast<std::size_t>(ei)];
      if (std::none_of(se.faces.begin(), se.faces.end(), [&](int f) { return std::find(src.begin(), src.end(), f) != src.end(); }))
        return false;
      const bool inside = src.size() > 1 && !sw.linking_face_of_edge.count(e);
      if (inside || se.polyline.empty()) continue;
      const SolidEdge* image = swept_image(sw, se, edges_on_face(*k.solid, sw.target_face));
      if (!image) return false;
      for (const HexKernelIntervals& other : kernels)
        if (&other != &k && other.solid->edge_index(image->id) >= 0) return false;
    }
    return true;
  };
  for (auto& [e, list] : uses) {
    if (list.size() < 2 || out.edge_gradings.count(e) || !out.edge_intervals.count(e) || !on_sources_only(e)) continue;
    const Use* split = nullptr;
    bool one_split = true;
    for (const Use& u : list)
      if (u.curves.size() > 1) {
        one_split = split == nullptr;
        split = &u;
      }
    if (!split || !one_split) continue;
    const subdivide::Subdivision2D& sd = *split->sd;
    std::vector<int> cs = split->curves;
    std::sort(cs.begin(), cs.end(), [&](int x, int y) { return sd.curves[x].t0 < sd.curves[y].t0; });
    const ObjectEdge& oe = sd.face->edges[static_cast<std::size_t>(sd.curves[cs.front()].edge_index)];
    if (oe.kind != CurveKind::Line && oe.kind != CurveKind::Arc) continue;  // t proportional to length
    bool chain = std::abs(sd.curves[cs.front()].t0) < 1e-9 && std::abs(sd.curves[cs.back()].t1 - 1) < 1e-9;
    int total = 0;
    for (std::size_t i = 0; i < cs.size(); ++i) {
      chain = chain && sd.curves[cs[i]].t1 > sd.curves[cs[i]].t0 && (i == 0 || std::abs(sd.curves[cs[i - 1]].t1 - sd.curves[cs[i]].t0) < 1e-9);
      total += intervals[static_cast<std::size_t>(split->offset + cs[i])];
    }
    if (!chain || total != out.edge_intervals.at(e)) continue;
    QuadMeshOptions::EdgeGrading gr;
    gr.start_vertex = sd.face->vertices[static_cast<std::size_t>(oe.v0)].id;
    for (int c : cs) {
      const int n = intervals[static_cast<std::size_t>(split->offset + c)];
      for (int i = 0; i < n; ++i) gr.fractions.push_back(sd.curves[c].t0 + (sd.curves[c].t1 - sd.curves[c].t0) * i / n);
    }
    gr.fractions.push_back(1.0);
    gr.fractions.front() = 0.0;
    out.edge_gradings[e] = std::move(gr);
  }
}

}  // namespace

int min_sweep_layers(const subdivide::SweepSpec& sweep, double bend_volume_budget) {
  if (!sweep.rotational || !(bend_volume_budget > 0)) return 1;
  const double max_turn = std::sqrt(6 * bend_volume_budget);
  return std::max(1, static_cast<int>(std::ceil(sweep.angle / max_turn - 1e-9)));
}

KernelIntervals assign_kernel_intervals(const std::vector<HexKernelIntervals>& kernels,
                                        const KernelIntervalOptions& options) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("assign_kernel_intervals: the size must be positive");
  if (options.layers < 0) throw InvalidArgument("assign_kernel_intervals: layers must be >= 0");
  if (!(options.bend_volume_budget > 0) || !std::isfinite(options.bend_volume_budget))
    throw InvalidArgument("assign_kernel_intervals: bend_volume_budget must be positive");
  for (const HexKernelIntervals& k : kernels)
    if (!k.solid) throw InvalidArgument("assign_kernel_intervals: kernel " + std::to_string(k.kernel) + " has no solid");
  const auto t0 = std::chrono::steady_clock::now();
  KernelIntervals out;
  QuadMeshOptions qopt = options.quad;
  qopt.size = options.size;

  // The source faces' subdivisions (made once; their rows are used in the first attempt only).
  std::map<std::pair<int, int>, std::shared_ptr<const subdivide::Subdivision2D>> source_sd;  // (kernel, face)
  for (const HexKernelIntervals& k : kernels) {
    if (!k.sweep) continue;
    for (int f : source_faces_of(k.sweep_spec)) {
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
    // Per source face with its own rows: where its subdivision's curves start among the variables.
    std::map<std::pair<int, int>, int> face_offset;
    // Edges between two source faces of one sweep (inside its section): they bound no linking face.
    std::set<int> inner_edges;
    Builder b;
    std::map<int, int> layer_var;
    std::map<int, std::pair<std::vector<double>, std::vector<int>>> bands_of;  // kernel -> heights, band variables
    struct Graded {
      int edge, start_vertex, kernel;
      double lo, hi, tol;  // heights of its ends along the sweep
    };
    std::vector<Graded> graded;  // linking curves spanning several bands
    struct SweptOnto {
      const SolidEdge* target;
      std::vector<const SolidEdge*> pieces;
      const subdivide::SweepSpec* sweep;
      bool backwards = false;  // `target` is a source curve, the pieces target curves (moved back onto it)
      Vec3 image(const Vec3& p) const { return sweep->moved(p, backwards ? -1 : 1); }
    };
    std::vector<SweptOnto> swept_onto;  // target curves of several source curves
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
      const int L = b.add(sw.height / options.size, min_sweep_layers(sw, options.bend_volume_budget),
                          options.layers > 0 ? options.layers : -1);
      layer_var[k.kernel] = L;
      const std::vector<const SolidEdge*> target_edges = edges_on_face(s, sw.target_face);
      const std::vector<int> sources = source_faces_of(sw);
      std::map<const SolidEdge*, std::vector<const SolidEdge*>> onto;  // target curve -> source curves
      const Bands bands = linking_bands(s, sw, sources);
      std::vector<int> band_var;
      if (bands.cuts.size() > 2) {
        // A vertex part way along a linking side (a neighbour's corner imprinted on it): the
        // layers run in bands between the heights of such vertices, each band its own count.
        for (std::size_t j = 0; j + 1 < bands.cuts.size(); ++j)
          band_var.push_back(b.add((bands.cuts[j + 1] - bands.cuts[j]) / options.size));
        b.equal({L}, band_var);
        bands_of[k.kernel] = {bands.cuts, band_var};
      }
      for (const SolidEdge& e : s.edges) {
        bool on_source = false;
        for (int f : e.faces) on_source |= std::find(sources.begin(), sources.end(), f) != sources.end();
        const bool on_target = std::find(e.faces.begin(), e.faces.end(), sw.target_face) != e.faces.end();
        const int v = b.edge(e, options.size);
        if (!on_source && !on_target) {
          if (band_var.empty()) {
            b.equal({v}, {L});
            continue;
          }
          // The bands this linking curve spans; none: it lies across the sweep (left free).
          auto [lo, hi] = bands.span(s, e);
          std::vector<int> spanned;
          for (std::size_t j = 0; j < band_var.size(); ++j)
            if (bands.cuts[j] >= lo - bands.tol && bands.cuts[j + 1] <= hi + bands.tol) spanned.push_back(band_var[j]);
          if (!spanned.empty()) b.equal({v}, spanned);
          if (spanned.size() > 1) {  // its nodes follow the bands' spacings
            const int start = bands.height(s, e.v0) <= bands.height(s, e.v1) ? e.v0 : e.v1;
            graded.push_back({e.id, start, k.kernel, lo, hi, bands.tol});
          }
          continue;
        }
        // Edges between two source faces are inside the swept section: no target curve.
        if (on_source && sources.size() > 1 && !sw.linking_face_of_edge.count(e.id)) inner_edges.insert(e.id);
        if (!on_source || e.polyline.empty() || (sources.size() > 1 && !sw.linking_face_of_edge.count(e.id))) continue;
        // The target curve this one is swept onto.
        if (const SolidEdge* best = swept_image(sw, e, target_edges)) onto[best].push_back(&e);
      }
      // A source curve whose image is split into several target curves (a target vertex with no
      // source vertex: a neighbour's seam vertex on the shared end): count = the pieces' sum, its
      // nodes graded by them so that one lands on the preimage of each such vertex.
      if (sw.unmatched_target_vertices > 0) {
        std::map<const SolidEdge*, std::vector<const SolidEdge*>> from;  // source curve -> target curves
        for (const SolidEdge* t : target_edges) {
          if (t->polyline.empty()) continue;
          const Vec3 mid = sw.moved(t->polyline[t->polyline.size() / 2], -1);
          const SolidEdge* best = nullptr;
          double bd = 1e300;
          for (const auto& [eid, g] : sw.linking_face_of_edge) {
            const int ei = s.edge_index(eid);
            if (ei < 0) continue;
            const double d = distance_to_polyline(mid, s.edges[static_cast<std::size_t>(ei)].polyline);
            if (d < bd) bd = d, best = &s.edges[static_cast<std::size_t>(ei)];
          }
          if (best) from[best].push_back(t);
        }
        for (const auto& [src, pieces] : from) {
          if (pieces.size() < 2) continue;
          for (auto& [t, list] : onto) list.erase(std::remove(list.begin(), list.end(), src), list.end());
          std::vector<int> vars;
          for (const SolidEdge* t : pieces) vars.push_back(b.edge(*t, options.size));
          b.equal({b.edge(*src, options.size)}, vars);
          swept_onto.push_back({src, pieces, &sw, true});
        }
      }
      // Each target curve = the source curves swept onto it (several where a neighbour's corner
      // splits the source side's edge; their nodes then grade the target curve).
      for (const auto& [t, pieces] : onto) {
        if (pieces.empty()) continue;
        std::vector<int> vars;
        for (const SolidEdge* e : pieces) vars.push_back(b.edge(*e, options.size));
        b.equal(vars, {b.edge(*t, options.size)});
        if (pieces.size() > 1) swept_onto.push_back({t, pieces, &sw, false});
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
          fp = quad_interval_problem(*sd, source_face_quad_options(qopt, sd->face->area(), sw.source_area, sw.rotational));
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
        face_offset[{k.kernel, f}] = offset;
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
    for (const auto& [k, hv] : bands_of) {
      const auto& [cuts, vars] = hv;
      std::vector<double>& f = out.layer_fractions[k];
      const double H = cuts.back() - cuts.front();
      for (std::size_t j = 0; j < vars.size(); ++j) {
        const int m = sol.intervals[static_cast<std::size_t>(vars[j])];
        for (int i = 0; i < m; ++i) f.push_back((cuts[j] - cuts.front() + (cuts[j + 1] - cuts[j]) * i / m) / H);
      }
      f.push_back(1.0);
    }
    for (const SweptOnto& so : swept_onto) {
      // The pieces' nodes (uniform on each) translated onto the target curve, as fractions of
      // its length from its first vertex (the pieces ordered by where they land on it).
      const std::vector<Vec3>& line = so.target->polyline;
      if (line.size() < 2 || so.target->v0 < 0) continue;
      auto param = [&](Vec3 p) { return closest_on_polyline(p, line).arc_length; };
      const double total = polyline_length(line);
      if (!(total > 0)) continue;
      std::vector<std::pair<double, double>> spans;  // per piece: fractions of its ends, lower first
      std::vector<int> counts;
      for (const SolidEdge* e : so.pieces) {
        const double a = param(so.image(e->polyline.front())) / total, c = param(so.image(e->polyline.back())) / total;
        spans.push_back({std::min(a, c), std::max(a, c)});
        counts.push_back(out.edge_intervals.at(e->id));
      }
      std::vector<std::size_t> order(spans.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return spans[x].first < spans[y].first; });
      QuadMeshOptions::EdgeGrading gr;
      gr.start_vertex = so.target->v0;
      for (std::size_t i : order) {
        const auto [a, c] = spans[i];
        for (int k = 0; k < counts[i]; ++k) gr.fractions.push_back(a + (c - a) * k / counts[i]);
      }
      gr.fractions.push_back(1.0);
      gr.fractions.front() = 0.0;
      bool increasing = true;
      for (std::size_t i = 1; i < gr.fractions.size(); ++i) increasing &= gr.fractions[i] > gr.fractions[i - 1];
      if (increasing) out.edge_gradings[so.target->id] = std::move(gr);
    }
    grade_split_source_edges(kernels, source_sd, face_offset, inner_edges, sol.intervals, out);
    for (const Graded& g : graded) {
      // The fractions of the layer planes between the curve's two ends, from its lower end.
      const std::vector<double>& f = out.layer_fractions.at(g.kernel);
      const double H = bands_of.at(g.kernel).first.back();
      QuadMeshOptions::EdgeGrading gr;
      gr.start_vertex = g.start_vertex;
      for (double x : f)
        if (x * H >= g.lo - g.tol && x * H <= g.hi + g.tol)
          gr.fractions.push_back(std::clamp((x * H - g.lo) / (g.hi - g.lo), 0.0, 1.0));
      if (gr.fractions.size() >= 2) {
        gr.fractions.front() = 0.0;
        gr.fractions.back() = 1.0;
        out.edge_gradings[g.edge] = std::move(gr);
      }
    }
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

bool use_kernel_intervals(const KernelIntervals& iv, int kernel, SweepMeshOptions& options) {
  const auto it = iv.layers.find(kernel);
  if (it == iv.layers.end()) return false;
  options.layers = it->second;
  if (auto f = iv.layer_fractions.find(kernel); f != iv.layer_fractions.end()) options.layer_fractions = f->second;
  options.quad.edge_intervals = iv.edge_intervals;
  options.quad.edge_gradings = iv.edge_gradings;
  options.source_subdivisions = iv.source_subdivisions;
  return true;
}

}  // namespace medmesh::meshing
