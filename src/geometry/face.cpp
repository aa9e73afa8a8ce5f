#include "geometry/face.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/errors.hpp"

namespace medmesh {
namespace {
constexpr double kPi = std::numbers::pi;

Vec2 on_circle(Vec2 c, double r, double a) { return {c.x + r * std::cos(a), c.y + r * std::sin(a)}; }

// Angle of `a` measured from `start` in the direction of `sweep`, in [0, 2 pi).
double angle_from(double start, double a, double sweep) {
  double d = sweep >= 0 ? a - start : start - a;
  d = std::fmod(d, 2 * kPi);
  if (d < 0) d += 2 * kPi;
  return d;
}

ClosestPoint closest_on_segment(Vec2 a, Vec2 b, Vec2 q) {
  Vec2 d = b - a;
  double l2 = norm2(d);
  double t = l2 > 0 ? std::clamp(dot(q - a, d) / l2, 0.0, 1.0) : 0.0;
  ClosestPoint c;
  c.point = a + d * t;
  c.t = t;
  c.distance = dist(q, c.point);
  return c;
}
}  // namespace

// ------------------------------------------------------------------ ObjectEdge

double ObjectEdge::parameter_at(double t) const {
  if (kind == CurveKind::Polyline && polyline_params.size() == polyline.size() && polyline.size() >= 2) {
    // t is a fraction of polyline length; walk it.
    double total = 0;
    for (std::size_t i = 1; i < polyline.size(); ++i) total += dist(polyline[i - 1], polyline[i]);
    double target = t * total, acc = 0;
    for (std::size_t i = 1; i < polyline.size(); ++i) {
      double l = dist(polyline[i - 1], polyline[i]);
      if (acc + l >= target || i + 1 == polyline.size()) {
        double f = l > 0 ? std::clamp((target - acc) / l, 0.0, 1.0) : 0.0;
        return polyline_params[i - 1] + f * (polyline_params[i] - polyline_params[i - 1]);
      }
      acc += l;
    }
  }
  if (kind != CurveKind::Polyline && param_at_t.size() >= 2) {
    const double x = std::clamp(t, 0.0, 1.0) * static_cast<double>(param_at_t.size() - 1);
    const std::size_t i = std::min(param_at_t.size() - 2, static_cast<std::size_t>(x));
    return param_at_t[i] + (x - static_cast<double>(i)) * (param_at_t[i + 1] - param_at_t[i]);
  }
  return param0 + t * (param1 - param0);
}

Vec2 ObjectEdge::point_at(const Face& face, double t) const {
  switch (kind) {
    case CurveKind::Line: {
      Vec2 a = face.vertices[v0].p, b = face.vertices[v1].p;
      return a + (b - a) * t;
    }
    case CurveKind::Arc:
      return on_circle(center, radius, angle0 + t * sweep);
    case CurveKind::Polyline:
      return polyline.empty() ? face.vertices[v0].p : polyline_point_at(polyline, t);
  }
  return {};
}

Vec2 polyline_point_at(const std::vector<Vec2>& pl, double u) {
  if (pl.empty()) return {};
  double total = 0;
  for (std::size_t i = 1; i < pl.size(); ++i) total += dist(pl[i - 1], pl[i]);
  const double target = std::clamp(u, 0.0, 1.0) * total;
  double acc = 0;
  for (std::size_t i = 1; i < pl.size(); ++i) {
    double l = dist(pl[i - 1], pl[i]);
    if (acc + l >= target || i + 1 == pl.size()) {
      double f = l > 0 ? std::clamp((target - acc) / l, 0.0, 1.0) : 0.0;
      return pl[i - 1] + (pl[i] - pl[i - 1]) * f;
    }
    acc += l;
  }
  return pl.back();
}

Vec2 ObjectEdge::tangent_at(const Face& face, double t) const {
  switch (kind) {
    case CurveKind::Line:
      return normalized(face.vertices[v1].p - face.vertices[v0].p);
    case CurveKind::Arc: {
      double a = angle0 + t * sweep;
      Vec2 d{-std::sin(a), std::cos(a)};
      return sweep >= 0 ? d : -d;
    }
    case CurveKind::Polyline: {
      if (polyline.size() < 2) return {};
      double total = length(face), target = t * total, acc = 0;
      for (std::size_t i = 1; i < polyline.size(); ++i) {
        double l = dist(polyline[i - 1], polyline[i]);
        if ((acc + l >= target && l > 0) || i + 1 == polyline.size())
          return normalized(polyline[i] - polyline[i - 1]);
        acc += l;
      }
      return {};
    }
  }
  return {};
}

double ObjectEdge::length(const Face& face) const {
  switch (kind) {
    case CurveKind::Line: return dist(face.vertices[v0].p, face.vertices[v1].p);
    case CurveKind::Arc: return radius * std::fabs(sweep);
    case CurveKind::Polyline: {
      double l = 0;
      for (std::size_t i = 1; i < polyline.size(); ++i) l += dist(polyline[i - 1], polyline[i]);
      return l;
    }
  }
  return 0;
}

ClosestPoint ObjectEdge::closest(const Face& face, Vec2 q) const {
  ClosestPoint c;
  switch (kind) {
    case CurveKind::Line:
      c = closest_on_segment(face.vertices[v0].p, face.vertices[v1].p, q);
      break;
    case CurveKind::Arc: {
      Vec2 d = q - center;
      double nd = norm(d);
      double span = std::fabs(sweep);
      if (nd == 0) {  // the centre: every point is closest; report the middle of the arc
        c.t = 0.5;
        c.point = on_circle(center, radius, angle0 + 0.5 * sweep);
        c.distance = radius;
        break;
      }
      double a = std::atan2(d.y, d.x);
      double off = angle_from(angle0, a, sweep);
      if (off <= span) {
        c.t = span > 0 ? off / span : 0;
        c.point = center + d * (radius / nd);
        c.distance = std::fabs(nd - radius);
      } else {
        Vec2 p0 = on_circle(center, radius, angle0), p1 = on_circle(center, radius, angle0 + sweep);
        double d0 = dist(q, p0), d1 = dist(q, p1);
        c.t = d0 <= d1 ? 0 : 1;
        c.point = d0 <= d1 ? p0 : p1;
        c.distance = std::min(d0, d1);
      }
      break;
    }
    case CurveKind::Polyline: {
      double best = INFINITY, acc = 0, best_s = 0, total = 0;
      std::size_t best_i = 0;
      double best_f = 0;
      for (std::size_t i = 1; i < polyline.size(); ++i) {
        ClosestPoint s = closest_on_segment(polyline[i - 1], polyline[i], q);
        double l = dist(polyline[i - 1], polyline[i]);
        if (s.distance < best) {
          best = s.distance;
          c.point = s.point;
          best_s = acc + s.t * l;
          best_i = i;
          best_f = s.t;
        }
        acc += l;
      }
      total = acc;
      c.distance = best;
      c.t = total > 0 ? best_s / total : 0;
      if (polyline_params.size() == polyline.size() && best_i > 0) {
        c.parameter = polyline_params[best_i - 1] + best_f * (polyline_params[best_i] - polyline_params[best_i - 1]);
        return c;
      }
      break;
    }
  }
  c.parameter = parameter_at(c.t);
  return c;
}

std::vector<Vec2> ObjectEdge::discretise(const Face& face, double max_step, double max_angle) const {
  std::vector<Vec2> pts;
  switch (kind) {
    case CurveKind::Line: {
      Vec2 a = face.vertices[v0].p, b = face.vertices[v1].p;
      int n = max_step > 0 ? std::max(1, static_cast<int>(std::ceil(dist(a, b) / max_step))) : 1;
      for (int i = 0; i <= n; ++i) pts.push_back(a + (b - a) * (double(i) / n));
      break;
    }
    case CurveKind::Arc: {
      double len = radius * std::fabs(sweep);
      int n = 1;
      if (max_angle > 0) n = std::max(n, static_cast<int>(std::ceil(std::fabs(sweep) / max_angle)));
      if (max_step > 0) n = std::max(n, static_cast<int>(std::ceil(len / max_step)));
      for (int i = 0; i <= n; ++i) pts.push_back(on_circle(center, radius, angle0 + sweep * (double(i) / n)));
      // End exactly on the vertices (no round-off gap at the joints).
      pts.front() = face.vertices[v0].p;
      pts.back() = face.vertices[v1].p;
      break;
    }
    case CurveKind::Polyline: {
      for (std::size_t i = 0; i < polyline.size(); ++i) {
        if (i > 0 && max_step > 0) {
          double l = dist(polyline[i - 1], polyline[i]);
          int n = static_cast<int>(std::ceil(l / max_step));
          for (int k = 1; k < n; ++k) pts.push_back(polyline[i - 1] + (polyline[i] - polyline[i - 1]) * (double(k) / n));
        }
        pts.push_back(polyline[i]);
      }
      break;
    }
  }
  return pts;
}

// ------------------------------------------------------------------ Face

void Face::normalise() {
  bbox_valid_ = false;
  vertex_index_.clear();
  edge_index_.clear();
  // Ids 0..n-1 in storage order (JSON faces) need no map: the index is the id.
  auto dense = [](const auto& entities) {
    for (std::size_t i = 0; i < entities.size(); ++i)
      if (entities[i].id != static_cast<int>(i)) return false;
    return true;
  };
  dense_vertex_ids_ = dense(vertices);
  dense_edge_ids_ = dense(edges);
  if (!dense_vertex_ids_)
    for (std::size_t i = 0; i < vertices.size(); ++i) vertex_index_[vertices[i].id] = static_cast<int>(i);
  if (!dense_edge_ids_)
    for (std::size_t i = 0; i < edges.size(); ++i) edge_index_[edges[i].id] = static_cast<int>(i);
  for (std::size_t li = 0; li < loops.size(); ++li) {
    if (loops[li].edges.empty()) throw InputError(source + ": loop " + std::to_string(li) + " is empty");
    double a = loop_area(static_cast<int>(li));
    bool want_ccw = li == 0;
    if ((a > 0) != want_ccw && a != 0) {
      std::reverse(loops[li].edges.begin(), loops[li].edges.end());
      for (int ei : loops[li].edges) {
        ObjectEdge& e = edges[ei];
        std::swap(e.v0, e.v1);
        std::swap(e.param0, e.param1);
        if (e.kind == CurveKind::Arc) {
          e.angle0 += e.sweep;
          e.sweep = -e.sweep;
        }
        std::reverse(e.polyline.begin(), e.polyline.end());
        std::reverse(e.polyline_params.begin(), e.polyline_params.end());
        std::reverse(e.param_at_t.begin(), e.param_at_t.end());
      }
    }
  }
  in_edge_.assign(vertices.size(), -1);
  out_edge_.assign(vertices.size(), -1);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (edges[i].v1 >= 0 && edges[i].v1 < static_cast<int>(vertices.size())) in_edge_[edges[i].v1] = static_cast<int>(i);
    if (edges[i].v0 >= 0 && edges[i].v0 < static_cast<int>(vertices.size())) out_edge_[edges[i].v0] = static_cast<int>(i);
  }  // Queries (diagonal, tolerances) ask for the box often; the arcs make it a scan of the boundary.
  bbox_ = compute_bbox();
  bbox_valid_ = true;
}

namespace {

// Index of the entity with this id, or -1: the id itself where ids are the indices (always tried
// first: JSON faces number their entities 0..n-1 in storage order), else the map.
template <class Entities>
int find_index(const Entities& entities, bool dense, const std::unordered_map<int, int>& map, int id) {
  if (id >= 0 && id < static_cast<int>(entities.size()) && entities[id].id == id) return id;
  if (dense) return -1;
  auto it = map.find(id);
  return it == map.end() ? -1 : it->second;
}

}  // namespace

int Face::vertex_index(int id) const {
  int i = find_index(vertices, dense_vertex_ids_, vertex_index_, id);
  if (i < 0) throw InvalidArgument("no object vertex with id " + std::to_string(id));
  return i;
}

int Face::edge_index(int id) const {
  int i = find_index(edges, dense_edge_ids_, edge_index_, id);
  if (i < 0) throw InvalidArgument("no object edge with id " + std::to_string(id));
  return i;
}

bool Face::has(ObjectRef r) const {
  if (r.kind == EntityKind::Vertex) return find_index(vertices, dense_vertex_ids_, vertex_index_, r.id) >= 0;
  if (r.kind == EntityKind::Edge) return find_index(edges, dense_edge_ids_, edge_index_, r.id) >= 0;
  return false;
}

Box2 Face::compute_bbox() const {
  Box2 b;
  for (const auto& v : vertices) b.add(v.p);
  for (const auto& e : edges) {
    if (e.kind == CurveKind::Arc) {
      for (const Vec2& p : e.discretise(*this, 0, kPi / 36)) b.add(p);
    }
    for (const Vec2& p : e.polyline) b.add(p);
  }
  return b;
}

double Face::loop_area(int loop) const {
  double a = 0;
  for (int ei : loops[loop].edges) {
    const ObjectEdge& e = edges[ei];
    if (e.kind == CurveKind::Polyline && e.polyline.size() >= 2) {
      for (std::size_t i = 1; i < e.polyline.size(); ++i) a += cross(e.polyline[i - 1], e.polyline[i]);
      continue;
    }
    Vec2 p = vertices[e.v0].p, q = vertices[e.v1].p;
    a += cross(p, q);
    if (e.kind == CurveKind::Arc)  // circular segment between chord and arc
      a += e.radius * e.radius * (e.sweep - std::sin(e.sweep));
  }
  return 0.5 * a;
}

double Face::area() const {
  double a = 0;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    double la = std::fabs(loop_area(static_cast<int>(i)));
    a += i == 0 ? la : -la;
  }
  return a;
}

ClosestPoint Face::closest_boundary(Vec2 q, ObjectRef* which) const {
  ClosestPoint best;
  best.distance = INFINITY;
  for (const auto& e : edges) {
    ClosestPoint c = e.closest(*this, q);
    if (c.distance < best.distance) {
      best = c;
      if (which) {
        // A clamped end is the vertex itself.
        if (c.t <= 0 || c.t >= 1) *which = {EntityKind::Vertex, vertices[c.t <= 0 ? e.v0 : e.v1].id};
        else *which = {EntityKind::Edge, e.id};
      }
    }
  }
  return best;
}

ClosestPoint Face::closest(ObjectRef entity, Vec2 q) const {
  if (entity.kind == EntityKind::Vertex) {
    ClosestPoint c;
    c.point = vertices[vertex_index(entity.id)].p;
    c.distance = dist(q, c.point);
    return c;
  }
  if (entity.kind == EntityKind::Edge) return edges[edge_index(entity.id)].closest(*this, q);
  throw InvalidArgument("a face has no object entity of kind face");
}

bool Face::contains(Vec2 q) const {
  double tol = 1e-12 * std::max(1.0, diagonal());
  if (closest_boundary(q).distance <= tol) return true;
  bool inside = false;
  auto crossing = [&](Vec2 a, Vec2 b) {  // half-open rule on a y-monotone piece, straight
    if ((a.y > q.y) != (b.y > q.y)) {
      double x = a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (x > q.x) inside = !inside;
    }
  };
  for (const auto& e : edges) {
    if (e.kind == CurveKind::Line) {
      crossing(vertices[e.v0].p, vertices[e.v1].p);
    } else if (e.kind == CurveKind::Polyline) {
      for (std::size_t i = 1; i < e.polyline.size(); ++i) crossing(e.polyline[i - 1], e.polyline[i]);
    } else {
      // Split the arc at its y-extreme angles into y-monotone pieces; each crosses y = q.y once
      // at most, at a point found exactly from the circle.
      std::vector<double> cuts{0.0};
      double lo = std::min(e.angle0, e.angle0 + e.sweep), hi = std::max(e.angle0, e.angle0 + e.sweep);
      for (double base : {kPi / 2, 3 * kPi / 2}) {
        for (int k = -4; k <= 4; ++k) {
          double a = base + 2 * kPi * k;
          if (a > lo && a < hi) cuts.push_back((a - e.angle0) / e.sweep);
        }
      }
      cuts.push_back(1.0);
      std::sort(cuts.begin(), cuts.end());
      for (std::size_t i = 1; i < cuts.size(); ++i) {
        double t0 = cuts[i - 1], t1 = cuts[i];
        Vec2 a = i == 1 ? vertices[e.v0].p : on_circle(e.center, e.radius, e.angle0 + t0 * e.sweep);
        Vec2 b = i + 1 == cuts.size() ? vertices[e.v1].p : on_circle(e.center, e.radius, e.angle0 + t1 * e.sweep);
        if ((a.y > q.y) != (b.y > q.y)) {
          double dy = q.y - e.center.y;
          double dx = std::sqrt(std::max(0.0, e.radius * e.radius - dy * dy));
          Vec2 mid = on_circle(e.center, e.radius, e.angle0 + 0.5 * (t0 + t1) * e.sweep);
          double x = mid.x >= e.center.x ? e.center.x + dx : e.center.x - dx;
          if (x > q.x) inside = !inside;
        }
      }
    }
  }
  return inside;
}

std::vector<int> Face::edges_at_vertex(int vertex_id) const {
  int vi = vertex_index(vertex_id);
  std::vector<int> out;
  if (vi < static_cast<int>(in_edge_.size())) {
    if (in_edge_[vi] >= 0) out.push_back(edges[in_edge_[vi]].id);
    if (out_edge_[vi] >= 0 && out_edge_[vi] != in_edge_[vi]) out.push_back(edges[out_edge_[vi]].id);
    return out;
  }
  for (const auto& e : edges)
    if (e.v0 == vi || e.v1 == vi) out.push_back(e.id);
  return out;
}

double Face::interior_angle(int vertex_id) const {
  int vi = vertex_index(vertex_id);
  const ObjectEdge *in = nullptr, *out = nullptr;
  if (vi < static_cast<int>(in_edge_.size())) {
    if (in_edge_[vi] >= 0) in = &edges[in_edge_[vi]];
    if (out_edge_[vi] >= 0) out = &edges[out_edge_[vi]];
  }
  if (!in || !out) throw InvalidArgument("object vertex " + std::to_string(vertex_id) + " is not on a loop");
  Vec2 ti = in->tangent_at(*this, 1.0), to = out->tangent_at(*this, 0.0);
  double turn = std::atan2(cross(ti, to), dot(ti, to));
  if (kPi - std::fabs(turn) < 1e-6) {
    // A cusp (tangent curves running back): the sign of the tiny cross product says nothing.
    // The interior wedge is 0 wide if the in-edge lies on the interior (left) side of the out-edge.
    // Points at the same small arc length from the vertex on both curves (t is proportional to
    // length on lines and arcs): their offset across the common tangent is the curvature difference.
    const double li = in->length(*this), lo = out->length(*this), s = 1e-3 * std::min(li, lo);
    Vec2 pin = in->point_at(*this, 1.0 - s / li), pout = out->point_at(*this, s / lo);
    double side = dot(pin - pout, perp(to));
    return side > 0 ? 0.0 : 2 * kPi;
  }
  return kPi - turn;
}

}  // namespace medmesh
