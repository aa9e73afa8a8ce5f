// Translational and rotational sweep recognition (see sweep_recognition.hpp).
#include "subdivide/sweep_recognition.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

#include "core/errors.hpp"

namespace medmesh::subdivide {
namespace {

struct FaceData {
  const SolidFace* face = nullptr;
  std::vector<int> nodes;   // boundary-mesh nodes on the face
  std::vector<Vec3> triangle_normals;  // of its boundary triangles (cheap early rejection)
  std::vector<Vec3> triangle_centres;
  std::vector<double> triangle_areas;
  std::vector<Vec3> normals;  // exact outward normals there (filled lazily)
  bool normals_done = false;
  Vec3 plane_normal;        // planar faces: the outward unit normal
  double plane_offset = 0;  // dot(plane_normal, x) on the plane
};

std::string face_name(int id) { return "face " + std::to_string(id); }

class Recogniser {
 public:
  Recogniser(const Solid& s, const SweepRecognitionOptions& o) : s_(s), o_(o) {
    faces_.resize(s.faces.size());
    std::vector<std::vector<char>> seen(s.faces.size());
    for (std::size_t i = 0; i < s.faces.size(); ++i) {
      faces_[i].face = &s.faces[i];
      seen[i].assign(s.boundary.nodes.size(), 0);
    }
    for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t) {
      const int fi = s.face_index(s.boundary.triangle_face[t]);
      if (fi < 0) continue;
      const auto& tr = s.boundary.triangles[t];
      faces_[fi].triangle_normals.push_back(normalized(cross(s.boundary.nodes[tr[1]] - s.boundary.nodes[tr[0]],
                                                             s.boundary.nodes[tr[2]] - s.boundary.nodes[tr[0]])));
      faces_[fi].triangle_centres.push_back((s.boundary.nodes[tr[0]] + s.boundary.nodes[tr[1]] + s.boundary.nodes[tr[2]]) / 3.0);
      faces_[fi].triangle_areas.push_back(0.5 * norm(cross(s.boundary.nodes[tr[1]] - s.boundary.nodes[tr[0]],
                                                           s.boundary.nodes[tr[2]] - s.boundary.nodes[tr[0]])));
      for (int v : s.boundary.triangles[t])
        if (!seen[fi][v]) {
          seen[fi][v] = 1;
          faces_[fi].nodes.push_back(v);
        }
    }
    for (auto& f : faces_) {
      if (f.face->kind != SurfaceKind::Plane || f.nodes.empty()) continue;
      const Vec3 p = s.boundary.nodes[f.nodes.front()];
      f.plane_normal = normalized(s.geometry->closest_point(f.face->id, p).normal);
      f.plane_offset = dot(f.plane_normal, p);
    }
  }

  SweepRecognition run() {
    SweepRecognition out;
    std::optional<SweepSpec> best;
    std::string first_reason;  // of the rejected pair with the largest faces (the likeliest sweep)
    double reason_area = -1;
    // Planar faces grouped by plane (a side split into several faces, e.g. imprinted by a
    // neighbouring kernel, is one side).
    const double tol_d = o_.distance_tolerance * s_.diagonal();
    std::vector<std::vector<std::size_t>> planes;
    for (std::size_t a = 0; a < faces_.size(); ++a) {
      if (faces_[a].face->kind != SurfaceKind::Plane || faces_[a].nodes.empty()) continue;
      bool placed = false;
      for (auto& g : planes) {
        const FaceData& f = faces_[g.front()];
        if (dot(f.plane_normal, faces_[a].plane_normal) > 1 - o_.angle_tolerance &&
            std::fabs(f.plane_offset - faces_[a].plane_offset) <= 10 * tol_d) {
          g.push_back(a);
          placed = true;
          break;
        }
      }
      if (!placed) planes.push_back({a});
    }
    // Translations between opposite parallel sides first; where there is none, rotations between
    // sides whose planes meet (a bend, a revolved section), the angle in place of the height.
    auto examine = [&](bool rotational) {
      for (std::size_t a = 0; a < planes.size(); ++a)
        for (std::size_t b = a + 1; b < planes.size(); ++b) {
          const double c = dot(faces_[planes[a].front()].plane_normal, faces_[planes[b].front()].plane_normal);
          if (rotational ? std::fabs(c) > 1 - o_.angle_tolerance : c > -1 + o_.angle_tolerance) continue;
          if (planes[a].size() > 1 && planes[b].size() > 1) continue;  // both sides split: not one-to-many
          ++out.candidates;
          // The split side (several faces) is the source; of two single faces the smaller id.
          bool a_source = planes[a].size() > 1 ||
                          (planes[b].size() == 1 && faces_[planes[a].front()].face->id < faces_[planes[b].front()].face->id);
          const auto& src = a_source ? planes[a] : planes[b];
          const auto& tgt = a_source ? planes[b] : planes[a];
          std::string reason;
          std::optional<SweepSpec> spec = check_pair(src, tgt.front(), reason, rotational);
          if ((!spec || spec->unmatched_target_vertices > 0) && src.size() == 1 && tgt.size() == 1) {
            // The other way: a vertex imprinted on one face's edge has no image on the other; the
            // face that has it is preferred as the source (its images then grade the target).
            std::string other;
            std::optional<SweepSpec> back = check_pair(tgt, src.front(), other, rotational);
            if (back && (!spec || back->unmatched_target_vertices == 0)) spec = std::move(back);
          }
          if (!spec) {
            // The reason of the rejected translation with the largest faces (a rotation's only
            // where no translation was a candidate).
            double area = faces_[tgt.front()].face->area;
            for (std::size_t i : src) area += faces_[i].face->area;
            if (rotational ? first_reason.empty() : area > reason_area) {
              first_reason = reason;
              reason_area = area;
            }
            continue;
          }
          // One-to-one ends first: a target curve graded by several source curves may disagree
          // with a neighbour that meshes it uniformly. Then the fewest layers, the largest source.
          const int su = spec->unmatched_vertices + spec->unmatched_target_vertices;
          const int bu = best ? best->unmatched_vertices + best->unmatched_target_vertices : 0;
          const double ks = rotational ? spec->angle : spec->height, kb = best ? (rotational ? best->angle : best->height) : 0;
          const double kt = rotational ? 1e-9 : tol_d;
          if (!best || su < bu ||
              (su == bu && (ks < kb - kt || (ks < kb + kt && spec->source_area > best->source_area * (1 + 1e-9)))))
            best = std::move(spec);
        }
    };
    examine(false);
    if (!best) examine(true);
    if (best) {
      out.sweepable = true;
      out.sweep = std::move(*best);
    } else if (out.candidates == 0) {
      bool facets = !s_.faces.empty();
      for (const SolidFace& f : s_.faces) facets = facets && f.kind == SurfaceKind::Mesh;
      out.reason = facets ? "an STL's faces are facet patches without CAD planes; read the part from STEP, BREP or IGES to sweep it"
                          : "no two planar faces are parallel and opposite, or meet in an axis of rotation";
    } else {
      out.reason = first_reason;
    }
    return out;
  }

 private:
  const std::vector<Vec3>& normals(FaceData& f) {
    if (!f.normals_done) {
      f.normals.reserve(f.nodes.size());
      for (int v : f.nodes) f.normals.push_back(s_.geometry->closest_point(f.face->id, s_.boundary.nodes[v]).normal);
      f.normals_done = true;
    }
    return f.normals;
  }

  // The other face across edge e from face `face_id`, or -1.
  int other_face(const SolidEdge& e, int face_id) const {
    for (int f : e.faces)
      if (f != face_id) return f;
    return -1;
  }

  /// The rotation that turns the source side's plane onto the target's about their common line,
  /// moving the source into the solid (spec: direction, axis, angle, height); false with a
  /// reason if the source touches or crosses that line or the target lies across it.
  bool rotation(const std::vector<std::size_t>& sources, const FaceData& src, const FaceData& tgt, SweepSpec& spec,
                const std::string& pair, std::string& reason) const {
    const Vec3 ns = src.plane_normal, nt = tgt.plane_normal;
    Vec3 a = cross(ns, nt);
    if (!(norm(a) > 1e-9)) return false;
    a = normalized(a);
    // The point of both planes with a . x = 0 (three planes' intersection).
    const double det = dot(ns, cross(nt, a));
    const Vec3 c = (cross(nt, a) * src.plane_offset + cross(a, ns) * tgt.plane_offset) / det;
    const double tol = o_.distance_tolerance * s_.diagonal();
    auto radial = [&](const Vec3& p) {
      const Vec3 q = p - c;
      return q - a * dot(q, a);
    };
    // The source side's centroid (area-weighted over its triangles).
    Vec3 mean{};
    double area = 0;
    for (std::size_t i : sources)
      for (std::size_t t = 0; t < faces_[i].triangle_areas.size(); ++t) {
        mean = mean + faces_[i].triangle_centres[t] * faces_[i].triangle_areas[t];
        area += faces_[i].triangle_areas[t];
      }
    if (!(area > 0)) return false;
    mean = mean / area;
    const Vec3 u = normalized(radial(mean));
    for (std::size_t i : sources)
      for (int v : faces_[i].nodes)
        if (!(dot(radial(s_.boundary.nodes[v]), u) > 10 * tol)) {
          reason = "with " + pair + " as source and target of a rotation, the source touches or crosses the axis";
          return false;
        }
    // Turning about a moves u towards a x u: that must be into the solid (-ns).
    if (dot(cross(a, u), ns) > 0) a = -a;
    const Vec3 w = cross(a, u);
    double phi = -1;
    for (int v : tgt.nodes) {
      const Vec3 q = s_.boundary.nodes[v] - c;
      if (norm(radial(s_.boundary.nodes[v])) <= 10 * tol) continue;  // on the axis
      double f = std::atan2(dot(q, w), dot(q, u));
      if (f <= 0) f += 2 * M_PI;
      if (phi < 0) phi = f;
      else if (std::fabs(f - phi) > 1e-6) {
        reason = "with " + pair + " as source and target of a rotation, the target lies across the axis";
        return false;
      }
    }
    if (!(phi > o_.angle_tolerance && phi < 2 * M_PI - o_.angle_tolerance)) {
      reason = pair + " meet, but no rotation turns one onto the other through the solid";
      return false;
    }
    spec.rotational = true;
    spec.axis = a;
    spec.axis_point = c;
    spec.angle = phi;
    spec.direction = -ns;
    spec.source_point = s_.boundary.nodes[faces_[sources.front()].nodes.front()];
    spec.height = phi * dot(radial(mean), u);
    return true;
  }

  std::optional<SweepSpec> check_pair(const std::vector<std::size_t>& sources, std::size_t b, std::string& reason,
                                      bool rotational = false) {
    // The direction points into the solid from the source side.
    FaceData& src = faces_[sources.front()];
    FaceData& tgt = faces_[b];
    std::vector<int> source_ids;
    double source_area = 0;
    for (std::size_t i : sources) source_ids.push_back(faces_[i].face->id), source_area += faces_[i].face->area;
    auto is_source = [&](int id) { return std::find(source_ids.begin(), source_ids.end(), id) != source_ids.end(); };
    const Vec3 d = -src.plane_normal;
    const double h = src.plane_offset + tgt.plane_offset;  // dot(d, x_tgt) - dot(d, x_src), n_tgt = -n_src = d
    const double tol = o_.distance_tolerance * s_.diagonal();
    std::string src_name = face_name(src.face->id);
    for (std::size_t i = 1; i < source_ids.size(); ++i) src_name += (i + 1 == source_ids.size() ? " and " : ", ") + std::to_string(source_ids[i]);
    if (source_ids.size() > 1) src_name = "faces " + src_name.substr(5);
    const std::string pair = src_name + " and " + face_name(tgt.face->id);
    SweepSpec spec;
    spec.source_face = src.face->id;
    spec.source_faces = source_ids;
    spec.target_face = tgt.face->id;
    spec.source_area = source_area;
    if (rotational) {
      if (!rotation(sources, src, tgt, spec, pair, reason)) return std::nullopt;
    } else {
      if (!(h > tol)) {
        reason = pair + " are parallel but the solid does not lie between them";
        return std::nullopt;
      }
      spec.direction = d;
      spec.height = h;
      spec.source_point = s_.boundary.nodes[src.nodes.front()];
    }
    // The direction of the motion at p (unit).
    auto motion = [&](const Vec3& p) { return rotational ? normalized(cross(spec.axis, p - spec.axis_point)) : d; };
    const char* kind = rotational ? "rotation" : "sweep direction";
    // Every other face contains the direction at every sampled point.
    for (std::size_t i = 0; i < faces_.size(); ++i) {
      if (i == b || is_source(faces_[i].face->id)) continue;
      FaceData& f = faces_[i];
      // Cheap rejection first (exact normals of free-form faces are slow): a face containing the
      // direction has no boundary triangle nearly facing it.
      bool facing = false;
      for (std::size_t k = 0; k < f.triangle_normals.size(); ++k)
        facing |= std::fabs(dot(f.triangle_normals[k], motion(f.triangle_centres[k]))) > 0.7;
      if (facing) {
        reason = "with " + pair + " as source and target, " + face_name(f.face->id) +
                 " is not a linking face (it does not contain the " + kind + ")";
        return std::nullopt;
      }
      // A plane's one normal serves every point of a translation; a rotation's direction turns.
      std::vector<Vec3> plane_n;
      if (f.face->kind == SurfaceKind::Plane) plane_n.assign(rotational ? f.nodes.size() : 1, f.plane_normal);
      const auto& n = f.face->kind == SurfaceKind::Plane ? plane_n : normals(f);
      for (std::size_t k = 0; k < n.size(); ++k) {
        const double off = std::fabs(dot(n[k], motion(s_.boundary.nodes[f.nodes[k]])));
        if (off > o_.angle_tolerance) {
          std::ostringstream m;
          m << "with " << pair << " as source and target, " << face_name(f.face->id)
            << " is not a linking face (it does not contain the " << kind << ": |n.d| = " << off << ")";
          reason = m.str();
          return std::nullopt;
        }
      }
      // A linking face runs from the source to the target: it has edges on both.
      bool on_src = false, on_tgt = false;
      for (int eid : f.face->edges) {
        const int ei = s_.edge_index(eid);
        if (ei < 0) continue;
        for (int g : s_.edges[ei].faces) {
          on_src |= is_source(g);
          on_tgt |= g == tgt.face->id;
        }
      }
      // Linking sides stacked along the sweep (a side split into faces by curves across the
      // direction) are refused even where every split curve lies at one height on all sides, the
      // layer planes that kernel_intervals.cpp puts through vertices part way along linking sides.
      // Accepting them needs the meshers to follow: the sweep mesher tags each side quad with the
      // face of its source edge (SweepSpec::linking_face_of_edge), one face per edge, where it would
      // need the face of each band; and the interval assignment would have to tie each split curve
      // to the source curve it is the image of. Refusing here keeps the decomposition's hex share
      // (from this recognition) true to what the mesher makes. Measured on the generated plate and
      // rib parts of tests/cli/test_mesh_parts.py: the only kernel refused for this is the foot of
      // a rib crossing with its plate piece (crossing_edge), which is no sweep anyway (its two ends
      // differ), so none of them would gain.
      if (!on_src || !on_tgt) {
        reason = "with " + pair + " as source and target, linking " + face_name(f.face->id) + " does not run from the " +
                 "source to the target (it is split along the sweep direction)";
        return std::nullopt;
      }
      spec.linking_faces.push_back(f.face->id);
    }
    std::vector<int> outer_vertices;  // of the source side's boundary (edges with a linking face)
    std::map<int, std::vector<int>> outer_links;  // outer vertex -> linking faces of its outer edges
    for (std::size_t si : sources)
      for (int eid : faces_[si].face->edges) {
        const int ei = s_.edge_index(eid);
        if (ei < 0)
          throw InvalidArgument("recognise_sweep: face " + std::to_string(faces_[si].face->id) + " names missing edge " +
                                std::to_string(eid));
        const SolidEdge& e = s_.edges[ei];
        const int g = other_face(e, faces_[si].face->id);
        if (g >= 0 && is_source(g) && g != faces_[si].face->id) continue;  // between two source faces
        if (g < 0 || g == tgt.face->id) {
          reason = "edge " + std::to_string(eid) + " of source " + face_name(faces_[si].face->id) + " has no linking face";
          return std::nullopt;
        }
        spec.linking_face_of_edge[eid] = g;
        for (int v : {e.v0, e.v1})
          if (v >= 0) outer_vertices.push_back(v), outer_links[v].push_back(g);
      }
    std::sort(outer_vertices.begin(), outer_vertices.end());
    outer_vertices.erase(std::unique(outer_vertices.begin(), outer_vertices.end()), outer_vertices.end());
    // The target is the source side translated by h d: same area, outer vertices matched one to one,
    // except a vertex between two outer edges of one linking face (a neighbour's corner imprinted
    // on the source side's edge): its image lies on a target edge, where the mesh puts a node.
    if (std::fabs(source_area - tgt.face->area) > 1e-6 * std::max(source_area, tgt.face->area)) {
      reason = face_name(tgt.face->id) + " is not " + src_name + (rotational ? " turned" : " translated") + " (areas or vertex counts differ)";
      return std::nullopt;
    }
    std::set<int> imaged;  // target vertices that are a source vertex's image
    for (int vid : outer_vertices) {
      const int vi = s_.vertex_index(vid);
      if (vi < 0) continue;
      const Vec3 q = spec.moved(s_.vertices[vi].point, 1);
      bool found = false;
      for (int wid : tgt.face->vertices) {
        const int wi = s_.vertex_index(wid);
        if (wi >= 0 && dist(s_.vertices[wi].point, q) <= 10 * tol) {
          found = true;
          imaged.insert(wid);
          break;
        }
      }
      if (found) continue;
      ++spec.unmatched_vertices;
      const std::vector<int>& links = outer_links[vid];
      bool on_target_edge = false;
      // On a target edge: near its polyline, or exactly on the linking face and the target plane
      // (the polyline's chords may pass a curved edge by more than the tolerance).
      const bool on_link_and_target =
          links.size() == 2 && s_.geometry->closest_point(links[0], q).distance <= 10 * tol &&
          std::fabs(dot(tgt.plane_normal, q) - tgt.plane_offset) <= 10 * tol;
      if (links.size() == 2 && links[0] == links[1])
        for (int eid : tgt.face->edges) {
          const int ei = s_.edge_index(eid);
          if (ei < 0) continue;
          const double d = distance_to_polyline(q, s_.edges[static_cast<std::size_t>(ei)].polyline);
          if (d <= 10 * tol || (on_link_and_target && d <= 0.01 * s_.diagonal())) on_target_edge = true;
        }
      if (!on_target_edge) {
        reason = face_name(tgt.face->id) + " is not " + src_name + (rotational ? " turned" : " translated") + " (vertex " +
                 std::to_string(vid) + " has no image)";
        return std::nullopt;
      }
    }
    // A target vertex that is no source vertex's image: allowed (one source face) where it lies
    // between two target edges of one linking face and its preimage on a source edge (the seam
    // vertex of a neighbouring piece): the mesh grades that source edge to put a node there.
    for (int wid : tgt.face->vertices) {
      if (imaged.count(wid)) continue;
      const int wi = s_.vertex_index(wid);
      std::vector<int> links;
      for (int eid : tgt.face->edges) {
        const int ei = s_.edge_index(eid);
        if (ei < 0) continue;
        const SolidEdge& e = s_.edges[static_cast<std::size_t>(ei)];
        if (e.v0 == wid || e.v1 == wid) links.push_back(other_face(e, tgt.face->id));
      }
      bool on_source_edge = false;
      if (wi >= 0 && sources.size() == 1 && links.size() == 2 && links[0] == links[1] && links[0] >= 0) {
        const Vec3 q = spec.moved(s_.vertices[static_cast<std::size_t>(wi)].point, -1);
        const bool on_link_and_source = s_.geometry->closest_point(links[0], q).distance <= 10 * tol &&
                                        std::fabs(dot(src.plane_normal, q) - src.plane_offset) <= 10 * tol;
        for (const auto& [eid, g] : spec.linking_face_of_edge) {
          const int ei = s_.edge_index(eid);
          if (ei < 0 || g != links[0]) continue;
          const double d = distance_to_polyline(q, s_.edges[static_cast<std::size_t>(ei)].polyline);
          if (d <= 10 * tol || (on_link_and_source && d <= 0.01 * s_.diagonal())) on_source_edge = true;
        }
      }
      if (!on_source_edge) {
        reason = face_name(tgt.face->id) + " is not " + src_name + (rotational ? " turned" : " translated") +
                 " (a target vertex is no source vertex's image)";
        return std::nullopt;
      }
      ++spec.unmatched_target_vertices;
    }
    return spec;
  }

  const Solid& s_;
  SweepRecognitionOptions o_;
  std::vector<FaceData> faces_;
};

}  // namespace

SweepRecognition recognise_sweep(const Solid& solid, const SweepRecognitionOptions& options) {
  if (!solid.geometry) throw InvalidArgument("recognise_sweep: the solid has no surface geometry");
  return Recogniser(solid, options).run();
}

SweepSpec reversed_sweep(const Solid& solid, const SweepSpec& sweep) {
  if (sweep.source_faces.size() > 1) throw InvalidArgument("reversed_sweep: the source side has several faces");
  SweepSpec r = sweep;
  r.source_face = sweep.target_face;
  r.source_faces = {sweep.target_face};
  r.target_face = sweep.source_face;
  r.direction = -sweep.direction;
  if (sweep.rotational) {
    // Back about the reversed axis; the motion at the new source is the old one's at the end.
    r.axis = -sweep.axis;
    r.direction = -normalized(sweep.moved(sweep.axis_point + sweep.direction, 1) - sweep.moved(sweep.axis_point, 1));
  }
  r.source_point = sweep.moved(sweep.source_point, 1);
  std::swap(r.unmatched_vertices, r.unmatched_target_vertices);
  const int fi = solid.face_index(sweep.target_face);
  if (fi >= 0) r.source_area = solid.faces[static_cast<std::size_t>(fi)].area;
  r.linking_face_of_edge.clear();
  for (const SolidEdge& e : solid.edges) {
    if (std::find(e.faces.begin(), e.faces.end(), r.source_face) == e.faces.end()) continue;
    for (int g : e.faces)
      if (g != r.source_face) r.linking_face_of_edge[e.id] = g;
  }
  return r;
}

Vec3 SweepSpec::moved(const Vec3& p, double f) const {
  if (!rotational) return p + direction * (height * f);
  // Rodrigues' rotation about the axis by f * angle.
  const double t = angle * f, c = std::cos(t), s = std::sin(t);
  const Vec3 q = p - axis_point;
  return axis_point + q * c + cross(axis, q) * s + axis * (dot(axis, q) * (1 - c));
}

double SweepSpec::progress(const Vec3& p) const {
  if (!rotational) return dot(p - source_point, direction);
  auto radial = [&](const Vec3& x) {
    const Vec3 q = x - axis_point;
    return q - axis * dot(q, axis);
  };
  const Vec3 u = normalized(radial(source_point)), w = cross(axis, u);
  const Vec3 q = radial(p);
  double phi = std::atan2(dot(q, w), dot(q, u));
  if (phi < -1e-9) phi += 2 * M_PI;
  return phi / angle * height;
}

}  // namespace medmesh::subdivide
