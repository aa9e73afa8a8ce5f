#include "medial/degenerate_edges_3d.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/errors.hpp"
#include "core/union_find.hpp"
#include "geometry/box.hpp"
#include "geometry/curve_order.hpp"
#include "geometry/point_grid.hpp"

namespace medmesh {
namespace {

std::vector<int> face_ids(const std::vector<ObjectRef>& refs) {
  std::vector<int> ids;
  for (const ObjectRef& r : refs)
    if (r.kind == EntityKind::Face) ids.push_back(r.id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace

DegenerateEdgeStats merge_degenerate_edges(MedialObject& mo, const DegenerateEdgeOptions& options) {
  if (mo.dimension != 3 || !mo.solid || !mo.solid->geometry)
    throw InvalidArgument("merge_degenerate_edges: a 3D medial object with its solid's geometry");
  if (!(options.step > 0) || !(options.tolerance > 0))
    throw InvalidArgument("merge_degenerate_edges: the step and the tolerance must be positive");
  DegenerateEdgeStats stats;
  const SurfaceGeometry& geom = *mo.solid->geometry;
  const double reach = 2 * options.step;
  // Fragments of one curve may lie further apart than the reach (the cells between them have
  // other, generic, defining sets): the same faces within a few steps are one curve.
  const double join = 5 * options.step;
  const std::size_t ne = mo.edges.size(), nv = mo.vertices.size();

  // Each face's box from its boundary triangles, grown by its longest triangle edge (the face
  // bulges out of its nodes' box by a chord's sagitta, far less): a face whose box lies further
  // from a sample than the sample's radius is not equidistant there, without asking the geometry.
  // Indexed by face id (Gmsh's tags, or STL patch numbers: small and positive).
  const BoundaryMesh& bm = mo.solid->boundary;
  int max_face = 0;
  for (int f : bm.triangle_face) max_face = std::max(max_face, f);
  std::vector<Box3> face_box(static_cast<std::size_t>(max_face) + 1);
  std::vector<double> face_grow(face_box.size(), 0);
  for (std::size_t t = 0; t < bm.triangles.size(); ++t) {
    const int f = bm.triangle_face[t];
    if (f < 0) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = bm.nodes[static_cast<std::size_t>(bm.triangles[t][k])];
      face_box[static_cast<std::size_t>(f)].add(p);
      face_grow[static_cast<std::size_t>(f)] =
          std::max(face_grow[static_cast<std::size_t>(f)], dist(p, bm.nodes[static_cast<std::size_t>(bm.triangles[t][(k + 1) % 3])]));
    }
  }
  auto box_distance = [&](int f, const Vec3& p) {
    if (f < 0 || f > max_face || face_box[static_cast<std::size_t>(f)].empty()) return 0.0;  // no triangles: no bound
    const Box3& b = face_box[static_cast<std::size_t>(f)];
    return std::max(0.0, std::sqrt(box_distance2(p, b.lo, b.hi)) - face_grow[static_cast<std::size_t>(f)]);
  };

  // Every edge's samples and every vertex in one grid (edges as e, vertices as ne + v).
  PointGrid grid(reach);
  for (std::size_t e = 0; e < ne; ++e)
    for (const MedialSample& s : mo.edges[e].geometry) grid.add(s.p, static_cast<int>(e));
  for (std::size_t v = 0; v < nv; ++v) grid.add(mo.vertices[v].point, static_cast<int>(ne + v));

  // Each edge of three or more faces: all the faces, from those of the entities around its middle
  // and of its end vertices, that every one of its samples is equidistant from (the middle sample
  // first: a generic edge is equidistant from a fourth face at most at its ends). Four or more: a
  // fragment of a degenerate curve.
  std::vector<std::vector<int>> key(ne);
  std::vector<int> candidates;
  std::vector<int> seen(ne + nv, -1);  // the edge whose candidates last took each entity
  for (std::size_t e = 0; e < ne; ++e) {
    const MedialEdge& me = mo.edges[e];
    const std::vector<int> own = face_ids(me.defining);
    if (own.size() < 3 || own.size() != me.defining.size() || me.geometry.empty()) continue;
    const std::size_t mid = me.geometry.size() / 2;
    candidates.clear();
    auto take = [&](const std::vector<ObjectRef>& d) {
      for (const ObjectRef& r : d)
        if (r.kind == EntityKind::Face && !std::binary_search(own.begin(), own.end(), r.id)) candidates.push_back(r.id);
    };
    grid.near(me.geometry[mid].p, [&](int item) {
      // The grid holds every sample of an edge: each entity once.
      if (seen[static_cast<std::size_t>(item)] == static_cast<int>(e)) return;
      seen[static_cast<std::size_t>(item)] = static_cast<int>(e);
      take(item < static_cast<int>(ne) ? mo.edges[item].defining : mo.vertices[item - ne].defining);
    });
    take(mo.vertices[me.v0].defining);
    take(mo.vertices[me.v1].defining);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    std::vector<int> u = own;
    for (int f : candidates) {
      auto equal_at = [&](std::size_t i) {
        const MedialSample& s = me.geometry[i];
        if (box_distance(f, s.p) > s.r + options.tolerance) return false;
        return std::fabs(geom.closest_point(f, s.p).distance - s.r) <= options.tolerance;
      };
      bool equal = equal_at(mid);
      for (std::size_t i = 0; equal && i < me.geometry.size(); ++i) equal = i == mid || equal_at(i);
      if (equal) u.push_back(f);
    }
    if (u.size() < 4) continue;
    std::sort(u.begin(), u.end());
    key[e] = std::move(u);
  }

  // Fragments of one curve: the same faces, and a shared vertex or samples within `join`.
  std::vector<int> fragments;
  for (std::size_t e = 0; e < ne; ++e)
    if (!key[e].empty()) fragments.push_back(static_cast<int>(e));
  if (fragments.size() < 2) return stats;
  PointGrid fragment_grid(join);
  for (int e : fragments)
    for (const MedialSample& s : mo.edges[e].geometry) fragment_grid.add(s.p, e);
  UnionFind uf(ne);
  for (int e : fragments)
    for (const MedialSample& s : mo.edges[e].geometry)
      fragment_grid.near(s.p, [&](int item) {
        if (item == e || key[item] != key[e] || uf.find(item) == uf.find(e)) return;
        for (const MedialSample& t : mo.edges[item].geometry)
          if (dist(s.p, t.p) <= join) {
            uf.unite(e, item);
            return;
          }
      });
  for (int e : fragments)
    for (int v : {mo.edges[e].v0, mo.edges[e].v1})
      for (int o : mo.vertices[v].edges)
        if (!key[o].empty() && key[o] == key[e]) uf.unite(e, o);
  std::map<int, std::vector<int>> groups;
  for (int e : fragments) groups[uf.find(e)].push_back(e);

  std::vector<char> drop_edge(ne, 0), drop_vertex(nv, 0);
  std::vector<MedialEdge> added;
  std::vector<MedialVertex> new_vertices;  // appended after the existing ones
  const double diag = mo.solid->diagonal();
  for (auto& [root, group] : groups) {
    if (group.size() < 2) continue;
    const std::vector<int>& faces = key[group.front()];
    std::set<int> in_group(group.begin(), group.end());
    // Vertices that only join fragments go; the others are where the curve meets the rest.
    std::set<int> touched, inner, attach;
    for (int e : group) touched.insert(mo.edges[e].v0), touched.insert(mo.edges[e].v1);
    for (int v : touched) {
      bool only = true;
      for (int o : mo.vertices[v].edges) only = only && in_group.count(o) > 0;
      (only ? inner : attach).insert(v);
    }
    if (attach.size() > 2) continue;
    // Vertices without edges on the curve (cells of three of its faces, left alone) go too.
    for (int e : group)
      for (const MedialSample& sm : mo.edges[e].geometry)
        grid.near(sm.p, [&](int item) {
          if (item < static_cast<int>(ne)) return;
          const int v = item - static_cast<int>(ne);
          const MedialVertex& mv = mo.vertices[v];
          if (!mv.edges.empty() || inner.count(v) || dist(mv.point, sm.p) > reach) return;
          const std::vector<int> d = face_ids(mv.defining);
          if (d.size() == mv.defining.size() && std::includes(faces.begin(), faces.end(), d.begin(), d.end()))
            inner.insert(v);
        });
    // The curve's points, ordered along it (geometry/curve_order.hpp); a bent one (a ring's core)
    // is opened at its widest gap, closed when no gap is wider than the fragments may lie apart.
    std::vector<MedialSample> pts;
    for (int e : group)
      for (const MedialSample& s : mo.edges[e].geometry) pts.push_back(s);
    for (int v : inner) pts.push_back({mo.vertices[v].point, mo.vertices[v].radius});
    std::vector<Vec3> xs;
    for (const auto& s : pts) xs.push_back(s.p);
    const CurveOrder co = order_along_curve(xs, diag);
    std::vector<int> order = co.order;
    bool closed = false;
    if (!co.straight) {
      std::rotate(order.begin(), order.begin() + static_cast<long>((co.gap_after + 1) % order.size()), order.end());
      closed = co.widest_gap <= join && attach.empty();
    }
    std::vector<MedialSample> geo{pts[order.front()]};
    for (std::size_t i = 1; i < order.size(); ++i) {
      const MedialSample& s = pts[order[i]];
      if (dist(s.p, geo.back().p) >= 0.5 * options.step || i + 1 == order.size()) geo.push_back(s);
    }
    if (geo.size() < 2) continue;
    // Its ends: the attachment vertices nearest them (each within reach of an end), else new
    // vertices at the ends.
    std::vector<int> ends_at{-1, -1};
    bool fits = true;
    for (int v : attach) {
      const Vec3& p = mo.vertices[v].point;
      const double d0 = dist(p, geo.front().p), d1 = dist(p, geo.back().p);
      const int end = d0 <= d1 ? 0 : 1;
      if (std::min(d0, d1) > reach || ends_at[end] >= 0) {
        fits = false;
        break;
      }
      ends_at[end] = v;
    }
    if (!fits || (closed && !attach.empty())) continue;
    auto new_vertex = [&](const MedialSample& s) {
      MedialVertex v;
      v.point = s.p;
      v.radius = s.r;
      for (int f : faces) {
        v.defining.push_back({EntityKind::Face, f});
        const SurfacePoint q = geom.closest_point(f, s.p);
        v.touching.push_back({{EntityKind::Face, f}, q.point, q.u, q.v});
      }
      new_vertices.push_back(std::move(v));
      return static_cast<int>(nv + new_vertices.size() - 1);
    };
    MedialEdge me;
    me.kind = BisectorKind::Sampled;
    for (int f : faces) me.defining.push_back({EntityKind::Face, f});
    if (closed) {
      ends_at[0] = ends_at[1] = new_vertex(geo.front());
      geo.push_back(geo.front());
    } else {
      for (int end : {0, 1})
        if (ends_at[end] < 0) ends_at[end] = new_vertex(end == 0 ? geo.front() : geo.back());
    }
    auto vertex_point = [&](int v) { return v < static_cast<int>(nv) ? mo.vertices[v].point : new_vertices[v - nv].point; };
    auto vertex_radius = [&](int v) { return v < static_cast<int>(nv) ? mo.vertices[v].radius : new_vertices[v - nv].radius; };
    geo.front() = {vertex_point(ends_at[0]), vertex_radius(ends_at[0])};
    geo.back() = {vertex_point(ends_at[1]), vertex_radius(ends_at[1])};
    me.v0 = ends_at[0];
    me.v1 = ends_at[1];
    me.geometry = std::move(geo);
    std::set<int> sheets;
    for (int e : group) sheets.insert(mo.edges[e].faces.begin(), mo.edges[e].faces.end());
    me.faces.assign(sheets.begin(), sheets.end());
    for (int e : group) drop_edge[e] = 1;
    for (int v : inner) drop_vertex[v] = 1;
    added.push_back(std::move(me));
    ++stats.curves;
    stats.edges_replaced += static_cast<int>(group.size());
    stats.vertices_removed += static_cast<int>(inner.size());
  }
  if (added.empty()) return stats;

  // Renumber: the kept vertices, then the new ones; the kept edges, then the new ones.
  std::vector<int> vertex_id(nv + new_vertices.size(), -1);
  std::vector<MedialVertex> vertices;
  for (std::size_t v = 0; v < nv; ++v)
    if (!drop_vertex[v]) {
      vertex_id[v] = static_cast<int>(vertices.size());
      vertices.push_back(std::move(mo.vertices[v]));
    }
  for (std::size_t k = 0; k < new_vertices.size(); ++k) {
    vertex_id[nv + k] = static_cast<int>(vertices.size());
    vertices.push_back(std::move(new_vertices[k]));
  }
  std::vector<int> edge_id(ne, -1);
  std::vector<MedialEdge> edges;
  for (std::size_t e = 0; e < ne; ++e)
    if (!drop_edge[e]) {
      edge_id[e] = static_cast<int>(edges.size());
      edges.push_back(std::move(mo.edges[e]));
    }
  std::map<int, std::vector<int>> sheet_new_edges;  // sheet -> the new edges bounding it
  for (auto& me : added) {
    for (int f : me.faces) sheet_new_edges[f].push_back(static_cast<int>(edges.size()));
    edges.push_back(std::move(me));
  }
  for (auto& me : edges) {
    me.v0 = vertex_id[me.v0];
    me.v1 = vertex_id[me.v1];
  }
  for (auto& v : vertices) v.edges.clear();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    vertices[edges[e].v0].edges.push_back(static_cast<int>(e));
    vertices[edges[e].v1].edges.push_back(static_cast<int>(e));
  }
  for (std::size_t f = 0; f < mo.faces.size(); ++f) {
    std::vector<int> es;
    for (int e : mo.faces[f].edges)
      if (e >= 0 && e < static_cast<int>(ne) && edge_id[e] >= 0) es.push_back(edge_id[e]);
    if (auto it = sheet_new_edges.find(static_cast<int>(f)); it != sheet_new_edges.end())
      es.insert(es.end(), it->second.begin(), it->second.end());
    std::sort(es.begin(), es.end());
    es.erase(std::unique(es.begin(), es.end()), es.end());
    mo.faces[f].edges = std::move(es);
  }
  mo.vertices = std::move(vertices);
  mo.edges = std::move(edges);
  return stats;
}

}  // namespace medmesh
