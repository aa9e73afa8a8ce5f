#include "toolkit/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>

#include "core/errors.hpp"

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

  // Minimum thickness over the primary edges (flaps run to radius 0 at convex corners). With no
  // primary edge (a square, a disc's centre: every edge a flap), each flap counts at its
  // thickest, where it meets the others: a square's side. Maximum thickness over all edges.
  const bool use_primary = r.primary_edges > 0;
  double rmin = INFINITY, rmax = -INFINITY;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const int id = static_cast<int>(i);
    const MedialRef ref{EntityKind::Edge, id};
    if (!use_primary || mo.edges[i].primary) {
      toolkit::RadiusExtreme lo = use_primary ? toolkit::min_radius(mo, ref) : toolkit::max_radius(mo, ref);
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

// ------------------------------------------------------------------ solids

SolidInspectReport inspect_solid(const MedialObject& mo, const SolidInspectOptions& options) {
  if (mo.dimension != 3) throw InvalidArgument("inspect_solid: the medial object is not of dimension 3");
  SolidInspectReport r;
  if (mo.solid) {
    r.solid_id = mo.solid->id;
    r.source = mo.solid->source;
    r.volume = mo.solid->volume;
    r.object_vertices = mo.solid->vertices.size();
    r.object_edges = mo.solid->edges.size();
    r.object_faces = mo.solid->faces.size();
  }
  r.medial_vertices = mo.vertices.size();
  r.medial_edges = mo.edges.size();
  r.medial_faces = mo.faces.size();
  for (const MedialFace& f : mo.faces) (f.primary ? r.primary_faces : r.flaps) += 1;
  const double diag = mo.solid ? mo.solid->diagonal() : 1.0;

  // Minimum wall thickness: over the primary faces (flaps run to radius 0 at convex edges) and
  // the axes, medial edges of one face touching round (a cylinder's or a boss's axis, a torus
  // segment's core: a section's diameter; not the stubs of three faces at a convex corner, which
  // bound no sheet either but run to radius 0). With neither (a block: every sheet a flap), each flap
  // at its thickest, where it meets the rest of the medial surface (a cube: its side). With no
  // faces, the edges (primary first), else the vertices.
  double rmin = INFINITY, rmax = -INFINITY;
  auto take = [&](MedialRef m, const toolkit::RadiusExtreme& lo) {
    if (lo.radius < rmin) {
      rmin = lo.radius;
      r.min_wall_at = lo.point;
      r.min_wall_on = m;
      r.min_wall_between = toolkit::defining_entities(mo, m);
    }
  };
  auto consider = [&](MedialRef m, bool thickest) { take(m, thickest ? toolkit::max_radius(mo, m) : toolkit::min_radius(mo, m)); };
  auto free_primary = [&](const MedialEdge& e) {
    return e.primary && e.faces.empty() && e.defining.size() == 1 && !e.geometry.empty();
  };
  // A primary sheet counts where it is a wall: where its two touches lie at least 120 degrees
  // apart seen from the ball's centre (opposite faces: 180). Between two faces joined by a fillet
  // or a chamfer the sheet runs from the blend like a flap (its touches 90 degrees apart on a
  // box's rounded edge) and starts at the fillet's radius, which is no wall. The sheet's least
  // radius over such nodes (they are exact medial points); without the solid's geometry, its
  // least radius.
  auto wall_min = [&](int fi, toolkit::RadiusExtreme& out) {
    const MedialFace& f = mo.faces[fi];
    if (!mo.solid || !mo.solid->geometry) {
      out = toolkit::min_radius(mo, {EntityKind::Face, fi});
      return true;
    }
    std::vector<int> order(f.points.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return f.points[a].r < f.points[b].r || (f.points[a].r == f.points[b].r && a < b); });
    for (int k : order) {
      const MedialSample& q = f.points[k];
      if (!(q.r > 0)) continue;
      const std::vector<TouchingPoint> t = toolkit::touching_points(mo, {EntityKind::Face, fi}, q.p);
      if (t.size() < 2) continue;
      const Vec3 a = t[0].point - q.p, b = t[1].point - q.p;
      if (dot(a, b) <= -0.5 * norm(a) * norm(b)) {
        out = {q.r, q.p};
        return true;
      }
    }
    return false;
  };
  bool any_face = false, any_free = false, any_wall = false;
  for (const MedialEdge& e : mo.edges) any_free = any_free || free_primary(e);
  for (std::size_t i = 0; i < mo.faces.size(); ++i) {
    if (mo.faces[i].points.empty()) continue;
    any_face = true;
    const MedialRef m{EntityKind::Face, static_cast<int>(i)};
    toolkit::RadiusExtreme lo;
    if (mo.faces[i].primary && wall_min(static_cast<int>(i), lo)) {
      any_wall = true;
      take(m, lo);
    }
    rmax = std::max(rmax, toolkit::max_radius(mo, m).radius);
  }
  // No wall and no axis: every sheet at its thickest.
  if (!any_wall && !any_free)
    for (std::size_t i = 0; i < mo.faces.size(); ++i)
      if (!mo.faces[i].points.empty()) consider({EntityKind::Face, static_cast<int>(i)}, true);
  std::size_t primary_edges = 0;
  for (const MedialEdge& e : mo.edges) primary_edges += e.primary && !e.geometry.empty();
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    if (mo.edges[i].geometry.empty()) continue;
    const MedialRef m{EntityKind::Edge, static_cast<int>(i)};
    if (any_face ? free_primary(mo.edges[i]) : (primary_edges == 0 || mo.edges[i].primary)) consider(m, false);
    rmax = std::max(rmax, toolkit::max_radius(mo, m).radius);
  }
  if (!std::isfinite(rmin))
    for (std::size_t i = 0; i < mo.vertices.size(); ++i) consider({EntityKind::Vertex, static_cast<int>(i)}, false);
  for (const MedialVertex& v : mo.vertices) rmax = std::max(rmax, v.radius);
  r.min_wall_thickness = std::isfinite(rmin) ? 2 * rmin : 0;
  r.max_thickness = std::isfinite(rmax) ? 2 * rmax : 0;

  // Thin regions.
  std::vector<SolidInspectReport::Thin> thin;
  for (std::size_t i = 0; i < mo.faces.size(); ++i) {
    const MedialFace& f = mo.faces[i];
    if (f.points.empty()) continue;
    const int id = static_cast<int>(i);
    r.medial_area += toolkit::face_area(mo, id);
    const double extent = toolkit::face_extent(mo, id);
    const double rm = toolkit::max_radius(mo, {EntityKind::Face, id}).radius;
    if (!(extent > 0)) continue;
    const double ratio = rm / extent;
    if (ratio < options.thin_ratio) thin.push_back({id, ratio, rm, extent, toolkit::face_area(mo, id), f.primary, f.defining});
  }
  std::stable_sort(thin.begin(), thin.end(), [](const auto& a, const auto& b) { return a.ratio < b.ratio; });
  r.thin_count = thin.size();
  const std::size_t top = static_cast<std::size_t>(std::max(0, options.top));
  if (thin.size() > top) thin.resize(top);
  r.thin = std::move(thin);

  // Constrictions.
  std::vector<SolidInspectReport::Constriction> cs;
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    if (!mo.edges[i].primary || mo.edges[i].geometry.empty()) continue;
    for (const toolkit::RadiusExtreme& c : toolkit::constrictions(mo, static_cast<int>(i)))
      cs.push_back({{EntityKind::Edge, static_cast<int>(i)}, c.radius, c.point, mo.edges[i].defining});
  }
  for (std::size_t i = 0; i < mo.faces.size(); ++i) {
    const MedialFace& f = mo.faces[i];
    if (!f.primary || f.triangles.empty()) continue;
    const std::size_t n = f.points.size();
    // Boundary nodes: on a triangle side used once. Neighbours: along triangle sides.
    std::vector<std::pair<int, int>> sides;
    for (const auto& t : f.triangles)
      for (int k = 0; k < 3; ++k) sides.push_back(std::minmax(t[k], t[(k + 1) % 3]));
    std::sort(sides.begin(), sides.end());
    std::vector<char> boundary(n, 0);
    std::vector<double> nb_min(n, INFINITY);
    for (std::size_t k = 0; k < sides.size();) {
      std::size_t j = k;
      while (j < sides.size() && sides[j] == sides[k]) ++j;
      auto [a, b] = sides[k];
      if (j - k == 1) boundary[a] = boundary[b] = 1;
      nb_min[a] = std::min(nb_min[a], f.points[b].r);
      nb_min[b] = std::min(nb_min[b], f.points[a].r);
      k = j;
    }
    double r_boundary = INFINITY;
    for (std::size_t k = 0; k < n; ++k)
      if (boundary[k]) r_boundary = std::min(r_boundary, f.points[k].r);
    int best = -1;
    for (std::size_t k = 0; k < n; ++k) {
      if (boundary[k] || !std::isfinite(nb_min[k])) continue;
      const double rk = f.points[k].r;
      if (rk < nb_min[k] - 1e-9 * diag && rk < r_boundary - 1e-6 * diag && (best < 0 || rk < f.points[best].r))
        best = static_cast<int>(k);
    }
    if (best >= 0) cs.push_back({{EntityKind::Face, static_cast<int>(i)}, f.points[best].r, f.points[best].p, f.defining});
  }
  std::stable_sort(cs.begin(), cs.end(), [](const auto& a, const auto& b) { return a.radius < b.radius; });
  r.constriction_count = cs.size();
  if (cs.size() > top) cs.resize(top);
  r.constrictions = std::move(cs);
  return r;
}

std::string format_solid_inspect_report(const SolidInspectReport& r) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s.precision(6);
  auto at = [](Vec3 p) {
    std::ostringstream o;
    o.imbue(std::locale::classic());
    o.precision(6);
    o << "(" << p.x << ", " << p.y << ", " << p.z << ")";
    return o.str();
  };
  auto medial_name = [](MedialRef m) { return "medial " + std::string(to_string(m.kind)) + " " + std::to_string(m.id); };
  s << "medmesh inspect: solid " << r.solid_id;
  if (!r.source.empty()) s << " of " << r.source;
  s << "\n";
  s << "object: " << count(r.object_faces, "face", "faces") << ", " << count(r.object_edges, "edge", "edges") << ", "
    << count(r.object_vertices, "vertex", "vertices") << ", volume " << r.volume << "\n";
  s << "medial surface: " << count(r.medial_faces, "face", "faces") << " (" << r.primary_faces << " primary, "
    << count(r.flaps, "flap", "flaps") << "), " << count(r.medial_edges, "edge", "edges") << ", "
    << count(r.medial_vertices, "vertex", "vertices") << ", area " << r.medial_area << "\n";
  if (r.medial_faces == 0 && r.medial_edges == 0 && r.medial_vertices == 0) {
    s << "minimum wall thickness: n/a (empty medial object)\n";
    return s.str();
  }
  s << "minimum wall thickness: " << r.min_wall_thickness << " (radius " << r.min_wall_thickness / 2 << ") at "
    << at(r.min_wall_at) << " on " << medial_name(r.min_wall_on) << ", between " << between(r.min_wall_between) << "\n";
  s << "maximum thickness: " << r.max_thickness << " (radius " << r.max_thickness / 2 << ")\n";
  s << "thin regions (max radius / extent below the threshold): " << r.thin_count << "\n";
  for (const auto& t : r.thin)
    s << "  medial face " << t.face << (t.primary ? "" : " (flap)") << ": thickness " << 2 * t.max_radius << ", extent "
      << t.extent << ", ratio " << t.ratio << ", area " << t.area << ", between " << between(t.between) << "\n";
  s << "constrictions: " << r.constriction_count << "\n";
  for (const auto& c : r.constrictions)
    s << "  " << medial_name(c.on) << ": thickness " << 2 * c.radius << " at " << at(c.point) << ", between "
      << between(c.between) << "\n";
  return s.str();
}

}  // namespace medmesh
