#include "io/medial_json.hpp"

#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <numbers>

#include "core/errors.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh {
namespace {

using nlohmann::json;

// JSON has no infinity or NaN: write them as null.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json point2(Vec2 p) { return json::array({num(p.x), num(p.y)}); }
json point2(Vec3 p) { return point2(p.xy()); }
json point3(Vec3 p) { return json::array({num(p.x), num(p.y), num(p.z)}); }
json point_of(const MedialObject& mo, Vec3 p) { return mo.dimension == 3 ? point3(p) : point2(p); }

std::string_view surface_name(SurfaceKind k) {
  switch (k) {
    case SurfaceKind::Plane: return "plane";
    case SurfaceKind::Cylinder: return "cylinder";
    case SurfaceKind::Cone: return "cone";
    case SurfaceKind::Sphere: return "sphere";
    case SurfaceKind::Torus: return "torus";
    case SurfaceKind::BSpline: return "bspline";
    case SurfaceKind::Other: return "other";
    case SurfaceKind::Mesh: return "mesh";
  }
  return "other";
}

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
  double diag = mo.face ? mo.face->diagonal() : mo.solid ? mo.solid->diagonal() : 0.0;
  if (!(diag > 0)) {  // no face: fall back to the extent of the medial object itself
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    auto add = [&](Vec3 p) {
      lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z)};
      hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z)};
    };
    for (const auto& v : mo.vertices) add(v.point);
    for (const auto& e : mo.edges)
      for (const auto& s : e.geometry) add(s.p);
    for (const auto& f : mo.faces)
      for (const auto& s : f.points) add(s.p);
    diag = hi.x >= lo.x ? dist(lo, hi) : 0.0;
  }
  return diag > 0 ? 0.01 * diag : 1.0;
}

json solid_object_json(const Solid& s) {
  json vertices = json::array();
  for (const SolidVertex& v : s.vertices) vertices.push_back({{"id", v.id}, {"point", point3(v.point)}});
  json edges = json::array();
  for (const SolidEdge& e : s.edges) {
    json poly = json::array();
    for (const Vec3& p : e.polyline) poly.push_back(point3(p));
    edges.push_back({{"id", e.id},
                     {"vertices", json::array({e.v0, e.v1})},
                     {"faces", e.faces},
                     {"convex", e.convex()},
                     {"dihedral", num(e.dihedral)},
                     {"polyline", std::move(poly)}});
  }
  json faces = json::array();
  for (const SolidFace& f : s.faces)
    faces.push_back({{"id", f.id},
                     {"kind", std::string(surface_name(f.kind))},
                     {"area", num(f.area)},
                     {"edges", f.edges},
                     {"vertices", f.vertices}});
  return {{"vertices", std::move(vertices)}, {"edges", std::move(edges)}, {"faces", std::move(faces)}};
}

json solid_json(const Solid& s) {
  return {{"id", s.id},
          {"source", s.source},
          {"volume", num(s.volume)},
          {"box", json::array({point3(s.box_lo), point3(s.box_hi)})}};
}

/// Runs body(i) for i in [0, n) in parallel; the first exception is rethrown after the loop.
template <class Body>
void parallel_for(std::size_t n, Body&& body) {
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 4)
  for (long long i = 0; i < static_cast<long long>(n); ++i) {
    try {
      body(static_cast<std::size_t>(i));
    } catch (...) {
#pragma omp critical(medial_json_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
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
    for (const TouchingPoint& t : v.touching) touching.push_back(point_of(mo, t.point));
    vertices.push_back({{"id", static_cast<int>(i)},
                        {"point", point_of(mo, v.point)},
                        {"radius", num(v.radius)},
                        {"defining", refs(v.defining)},
                        {"touching", std::move(touching)},
                        {"edges", v.edges}});
  }
  // Each edge's figures query the object (closest points on CAD faces in 3D): in parallel.
  std::vector<json> edge_docs(mo.edges.size());
  const bool solid = mo.dimension == 3;
  auto edge_doc = [&](std::size_t i) {
    const MedialEdge& e = mo.edges[i];
    const int id = static_cast<int>(i);
    const MedialRef ref{EntityKind::Edge, id};
    const toolkit::Taper taper = toolkit::taper(mo, id);
    json samples = json::array();
    for (const MedialSample& s : toolkit::resample(mo, id, step))
      samples.push_back(solid ? json::array({num(s.p.x), num(s.p.y), num(s.p.z), num(s.r)})
                              : json::array({num(s.p.x), num(s.p.y), num(s.r)}));
    json doc = {{"id", id},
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
                     {"samples", std::move(samples)}};
    if (solid) doc["faces"] = e.faces;
    edge_docs[i] = std::move(doc);
  };
  if (solid) parallel_for(mo.edges.size(), edge_doc);
  else for (std::size_t i = 0; i < mo.edges.size(); ++i) edge_doc(i);
  json edges = json::array();
  for (json& d : edge_docs) edges.push_back(std::move(d));
  json out = {{"vertices", std::move(vertices)}, {"edges", std::move(edges)}};
  if (!solid) return out;

  std::vector<json> face_docs(mo.faces.size());
  parallel_for(mo.faces.size(), [&](std::size_t i) {
    const MedialFace& f = mo.faces[i];
    const int id = static_cast<int>(i);
    const MedialRef ref{EntityKind::Face, id};
    json points = json::array();
    for (const MedialSample& s : f.points) points.push_back(json::array({num(s.p.x), num(s.p.y), num(s.p.z), num(s.r)}));
    json triangles = json::array();
    for (const auto& t : f.triangles) triangles.push_back(json::array({t[0], t[1], t[2]}));
    json doc = {{"id", id}, {"defining", refs(f.defining)}, {"primary", f.primary}, {"edges", f.edges}};
    if (f.points.empty()) {  // a face without nodes has no radius figures
      doc["area"] = 0.0;
      for (const char* k : {"min_radius", "max_radius", "mean_radius", "aspect_ratio", "aspect_ratio_extent", "taper",
                            "max_radius_gradient"})
        doc[k] = nullptr;
    } else {
      const toolkit::FaceTaper taper = toolkit::face_taper(mo, id);
      doc["area"] = num(toolkit::face_area(mo, id));
      doc["min_radius"] = num(toolkit::min_radius(mo, ref).radius);
      doc["max_radius"] = num(toolkit::max_radius(mo, ref).radius);
      doc["mean_radius"] = num(toolkit::mean_radius(mo, id));
      doc["aspect_ratio"] = num(toolkit::face_aspect_ratio(mo, id, toolkit::FaceSize::SqrtArea));
      doc["aspect_ratio_extent"] = num(toolkit::face_aspect_ratio(mo, id, toolkit::FaceSize::LongestExtent));
      doc["taper"] = num(taper.ratio);
      doc["max_radius_gradient"] = num(taper.max_gradient);
    }
    doc["points"] = std::move(points);
    doc["triangles"] = std::move(triangles);
    face_docs[i] = std::move(doc);
  });
  json faces = json::array();
  for (json& d : face_docs) faces.push_back(std::move(d));
  out["faces"] = std::move(faces);
  return out;
}

double step_of(const MedialObject& mo, const MedialJsonOptions& options) {
  return options.sample_step > 0 && std::isfinite(options.sample_step) ? options.sample_step : default_step(mo);
}

/// The body of one medial object's document (no format/version/summary).
json body(const MedialObject& mo, double step) {
  json doc;
  if (mo.dimension == 3) {
    if (mo.solid) doc["solid"] = solid_json(*mo.solid);
    doc["object"] = mo.solid ? solid_object_json(*mo.solid)
                             : json{{"vertices", json::array()}, {"edges", json::array()}, {"faces", json::array()}};
  } else {
    doc["object"] = mo.face ? object_json(*mo.face, step)
                            : json{{"vertices", json::array()}, {"edges", json::array()}, {"loops", json::array()}};
  }
  doc["medial"] = medial_json(mo, step);
  return doc;
}

// Pretty-printed with indent 1; invalid UTF-8 in names (a CAD curve name) is replaced, not fatal.
std::string dump(const json& doc) {
  std::string text = doc.dump(1, ' ', false, json::error_handler_t::replace);
  text += '\n';
  return text;
}

}  // namespace

std::string medial_to_json(const MedialObject& mo, const nlohmann::json& summary,
                           const MedialJsonOptions& options) {
  json doc;
  doc["format"] = "medmesh-medial";
  doc["version"] = 1;
  doc["dimension"] = mo.dimension;
  doc.update(body(mo, step_of(mo, options)));
  doc["summary"] = summary;
  return dump(doc);
}

std::string medial_solids_to_json(const std::vector<const MedialObject*>& mos, const std::vector<json>& summaries,
                                  const json& summary, const MedialJsonOptions& options) {
  json solids = json::array();
  for (std::size_t i = 0; i < mos.size(); ++i) {
    if (!mos[i] || mos[i]->dimension != 3)
      throw InvalidArgument("medial_solids_to_json: medial object " + std::to_string(i) + " is not of dimension 3");
    json d = body(*mos[i], step_of(*mos[i], options));
    d["summary"] = i < summaries.size() ? summaries[i] : json(nullptr);
    solids.push_back(std::move(d));
  }
  json doc;
  doc["format"] = "medmesh-medial";
  doc["version"] = 1;
  doc["dimension"] = 3;
  doc["solids"] = std::move(solids);
  doc["summary"] = summary;
  return dump(doc);
}

}  // namespace medmesh
