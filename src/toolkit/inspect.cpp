#include "toolkit/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>

namespace medmesh {
namespace {

// "1 edge", "2 edges".
std::string count(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string ref_name(ObjectRef r) { return std::string(to_string(r.kind)) + " " + std::to_string(r.id); }

std::string between(const std::vector<ObjectRef>& rs) {
  if (rs.empty()) return "no object entities";
  std::string s;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    if (i > 0) s += i + 1 == rs.size() ? " and " : ", ";
    s += ref_name(rs[i]);
  }
  return s;
}

}  // namespace

InspectReport inspect(const MedialObject& mo, const InspectOptions& options) {
  InspectReport r;
  r.medial_vertices = mo.vertices.size();
  r.medial_edges = mo.edges.size();
  for (const MedialEdge& e : mo.edges) (e.primary ? r.primary_edges : r.flaps) += 1;
  if (mo.face) {
    r.object_vertices = mo.face->vertices.size();
    r.object_edges = mo.face->edges.size();
    r.holes = mo.face->loops.empty() ? 0 : mo.face->loops.size() - 1;
  }

  // Minimum thickness over the primary edges (flaps run to radius 0 at convex corners), or over
  // all edges if there is no primary edge. Maximum thickness over all edges.
  const bool use_primary = r.primary_edges > 0;
  double rmin = INFINITY, rmax = -INFINITY;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const int id = static_cast<int>(i);
    const MedialRef ref{EntityKind::Edge, id};
    if (!use_primary || mo.edges[i].primary) {
      toolkit::RadiusExtreme lo = toolkit::min_radius(mo, ref);
      if (lo.radius < rmin) {
        rmin = lo.radius;
        r.min_thickness_at = lo.point;
        r.min_thickness_between = toolkit::defining_entities(mo, ref);
      }
    }
    rmax = std::max(rmax, toolkit::max_radius(mo, ref).radius);
  }
  if (mo.edges.empty()) {  // a medial object of isolated vertices (degenerate, but report it)
    for (std::size_t i = 0; i < mo.vertices.size(); ++i) {
      const MedialVertex& v = mo.vertices[i];
      if (v.radius < rmin) {
        rmin = v.radius;
        r.min_thickness_at = v.point;
        r.min_thickness_between = v.defining;
      }
      rmax = std::max(rmax, v.radius);
    }
  }
  r.min_thickness = std::isfinite(rmin) ? 2 * rmin : 0;
  r.max_thickness = std::isfinite(rmax) ? 2 * rmax : 0;

  // Constrictions: interior local minima of the radius on primary edges.
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    if (!mo.edges[i].primary) continue;
    for (const toolkit::RadiusExtreme& c : toolkit::constrictions(mo, static_cast<int>(i)))
      r.constrictions.push_back({static_cast<int>(i), c});
  }
  std::stable_sort(r.constrictions.begin(), r.constrictions.end(),
                   [](const auto& a, const auto& b) { return a.at.radius < b.at.radius; });

  // Highest aspect ratio (mean radius / length). Zero-length edges (infinite ratio) are left out.
  std::vector<InspectReport::Aspect> all;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const int id = static_cast<int>(i);
    const double ratio = toolkit::aspect_ratio(mo, id, toolkit::AspectVariant::Average);
    if (!std::isfinite(ratio)) continue;
    const double length = toolkit::edge_length(mo, id);
    all.push_back({id, ratio, length, ratio * length});
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.ratio > b.ratio; });
  const std::size_t n = static_cast<std::size_t>(std::max(0, options.top_aspect));
  if (all.size() > n) all.resize(n);
  r.highest_aspect = std::move(all);
  return r;
}

std::string format_inspect_report(const InspectReport& r, const MedialObject& mo) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(6);
  // Round-off below 1e-12 of the face size is printed as 0 (not as 6.1e-17).
  const double size = mo.face ? std::max(1.0, mo.face->diagonal()) : 1.0;
  auto clean = [&](double v) { return std::fabs(v) < 1e-12 * size ? 0.0 : v; };
  auto at = [&](Vec3 p) {
    std::ostringstream o;
    o.imbue(std::locale::classic());
    o.precision(6);
    o << "(" << clean(p.x) << ", " << clean(p.y);
    if (mo.dimension == 3) o << ", " << clean(p.z);
    o << ")";
    return o.str();
  };

  s << "medmesh inspect";
  if (mo.face && !mo.face->source.empty()) s << ": " << mo.face->source;
  s << "\n";
  s << "object: " << count(r.object_vertices, "vertex", "vertices") << ", " << count(r.object_edges, "edge", "edges") << ", "
    << count(r.holes, "hole", "holes") << "\n";
  s << "medial axis: " << count(r.medial_vertices, "vertex", "vertices") << ", " << count(r.medial_edges, "edge", "edges") << " ("
    << r.primary_edges << " primary, " << count(r.flaps, "flap", "flaps") << ")\n";
  if (r.medial_edges == 0 && r.medial_vertices == 0) {
    s << "minimum thickness: n/a (empty medial object)\n";
    return s.str();
  }
  s << "minimum thickness: " << r.min_thickness << " (radius " << r.min_thickness / 2 << ") at "
    << at(r.min_thickness_at) << ", between " << between(r.min_thickness_between) << "\n";
  s << "maximum thickness: " << r.max_thickness << " (radius " << r.max_thickness / 2 << ")\n";

  s << "constrictions: " << r.constrictions.size() << "\n";
  for (const auto& c : r.constrictions) {
    std::vector<ObjectRef> def;
    if (c.edge >= 0 && c.edge < static_cast<int>(mo.edges.size())) def = mo.edges[c.edge].defining;
    s << "  medial edge " << c.edge << ": thickness " << 2 * c.at.radius << " at " << at(c.at.point)
      << " (s = " << c.at.s << "), between " << between(def) << "\n";
  }

  s << "highest aspect ratio (mean radius / length), top " << r.highest_aspect.size() << ":\n";
  for (const auto& a : r.highest_aspect) {
    std::vector<ObjectRef> def;
    bool primary = true;
    if (a.edge >= 0 && a.edge < static_cast<int>(mo.edges.size())) {
      def = mo.edges[a.edge].defining;
      primary = mo.edges[a.edge].primary;
    }
    s << "  medial edge " << a.edge << (primary ? "" : " (flap)") << ": aspect ratio " << a.ratio
      << ", length " << a.length << ", mean radius " << a.mean_radius << ", between " << between(def) << "\n";
  }
  return s.str();
}

}  // namespace medmesh
