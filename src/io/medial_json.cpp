#include "io/medial_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

using nlohmann::json;

// JSON has no infinity or NaN: write them as null.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json point2(Vec2 p) { return json::array({num(p.x), num(p.y)}); }
json point2(Vec3 p) { return point2(p.xy()); }

std::string_view bisector_name(BisectorKind k) {
  switch (k) {
    case BisectorKind::Line: return "line";
    case BisectorKind::Parabola: return "parabola";
    case BisectorKind::Conic: return "conic";
    case BisectorKind::Sampled: return "sampled";
  }
  return "sampled";
}

std::string curve_name(const ObjectEdge& e) {
  switch (e.kind) {
    case CurveKind::Line: return "line";
    case CurveKind::Arc: return "arc";
    case CurveKind::Polyline: return e.curve_name.empty() ? std::string("polyline") : e.curve_name;
  }
  return e.curve_name;
}

json refs(const std::vector<ObjectRef>& rs) {
  json a = json::array();
  for (const ObjectRef& r : rs) a.push_back({{"kind", std::string(to_string(r.kind))}, {"id", r.id}});
  return a;
}

double default_step(const MedialObject& mo) {
  double diag = mo.face ? mo.face->diagonal() : 0.0;
  if (!(diag > 0)) {  // no face: fall back to the extent of the medial object itself
    Box2 b;
    for (const auto& v : mo.vertices) b.add(v.point.xy());
    for (const auto& e : mo.edges)
      for (const auto& s : e.geometry) b.add(s.p.xy());
    diag = b.diagonal();
  }
  return diag > 0 ? 0.01 * diag : 1.0;
}

json object_json(const Face& face, double step) {
  const double angle = 5.0 * std::numbers::pi / 180.0;
  json vertices = json::array();
  for (const ObjectVertex& v : face.vertices) vertices.push_back({{"id", v.id}, {"point", point2(v.p)}});
  json edges = json::array();
  for (const ObjectEdge& e : face.edges) {
    json poly = json::array();
    for (const Vec2& p : e.discretise(face, step, angle)) poly.push_back(point2(p));
    edges.push_back({{"id", e.id},
                     {"vertices", json::array({face.vertices[e.v0].id, face.vertices[e.v1].id})},
                     {"curve", curve_name(e)},
                     {"polyline", std::move(poly)}});
  }
  json loops = json::array();
  for (const Loop& l : face.loops) {
    json ids = json::array();
    for (int ei : l.edges) ids.push_back(face.edges[ei].id);
    loops.push_back(std::move(ids));
  }
  return {{"vertices", std::move(vertices)}, {"edges", std::move(edges)}, {"loops", std::move(loops)}};
}

json medial_json(const MedialObject& mo, double step) {
  json vertices = json::array();
  for (std::size_t i = 0; i < mo.vertices.size(); ++i) {
    const MedialVertex& v = mo.vertices[i];
    json touching = json::array();
    for (const TouchingPoint& t : v.touching) touching.push_back(point2(t.point));
    vertices.push_back({{"id", static_cast<int>(i)},
                        {"point", point2(v.point)},
                        {"radius", num(v.radius)},
                        {"defining", refs(v.defining)},
                        {"touching", std::move(touching)},
                        {"edges", v.edges}});
  }
  json edges = json::array();
  for (std::size_t i = 0; i < mo.edges.size(); ++i) {
    const MedialEdge& e = mo.edges[i];
    const int id = static_cast<int>(i);
    const MedialRef ref{EntityKind::Edge, id};
    const toolkit::Taper taper = toolkit::taper(mo, id);
    json samples = json::array();
    for (const MedialSample& s : toolkit::resample(mo, id, step))
      samples.push_back(json::array({num(s.p.x), num(s.p.y), num(s.r)}));
    edges.push_back({{"id", id},
                     {"vertices", json::array({e.v0, e.v1})},
                     {"primary", e.primary},
                     {"kind", std::string(bisector_name(e.kind))},
                     {"length", num(toolkit::edge_length(mo, id))},
                     {"min_radius", num(toolkit::min_radius(mo, ref).radius)},
                     {"max_radius", num(toolkit::max_radius(mo, ref).radius)},
                     {"aspect_ratio", num(toolkit::aspect_ratio(mo, id, toolkit::AspectVariant::Average))},
                     {"taper", num(taper.end_ratio)},
                     {"max_taper_rate", num(taper.max_rate)},
                     {"defining", refs(e.defining)},
                     {"samples", std::move(samples)}});
  }
  return {{"vertices", std::move(vertices)}, {"edges", std::move(edges)}};
}

}  // namespace

std::string medial_to_json(const MedialObject& mo, const nlohmann::json& summary,
                           const MedialJsonOptions& options) {
  const double step = options.sample_step > 0 && std::isfinite(options.sample_step) ? options.sample_step
                                                                                    : default_step(mo);
  json doc;
  doc["format"] = "medmesh-medial";
  doc["version"] = 1;
  doc["dimension"] = mo.dimension;
  doc["object"] = mo.face ? object_json(*mo.face, step)
                          : json{{"vertices", json::array()}, {"edges", json::array()}, {"loops", json::array()}};
  doc["medial"] = medial_json(mo, step);
  doc["summary"] = summary;
  // Pretty-printed with indent 1; invalid UTF-8 in names (a CAD curve name) is replaced, not fatal.
  std::string text = doc.dump(1, ' ', false, json::error_handler_t::replace);
  text += '\n';
  return text;
}

}  // namespace medmesh
