// Planar faces of CAD files through the Gmsh SDK (the only file that includes gmsh.h for reading).
// Built as the module medmesh_cad (libmedmesh_cad.so, linked with Gmsh), which cad_face.cpp loads
// on the first CAD file: a JSON face never loads Gmsh and OpenCASCADE (about 90 shared libraries,
// 0.2-0.4 s of start-up for every run of the command).
//
// Gmsh is a process-wide singleton. These functions initialise it when needed (silently), clear
// the current model, import the file with OpenCASCADE and leave the imported model loaded, so
// that callers may query it further with the Gmsh API.
#include "io/cad_backend.hpp"
#include "io/cad_face.hpp"
#include "io/gmsh_session.hpp"
#include "io/input_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <gmsh.h>

#include "core/errors.hpp"
#include "geometry/face_validation.hpp"

namespace medmesh {
namespace {

constexpr double kPi = std::numbers::pi;

using namespace gmsh_io;

std::vector<int> surface_tags() {
  gmsh::vectorpair s;
  gmsh::model::getEntities(s, 2);
  std::vector<int> tags;
  for (const auto& dt : s) tags.push_back(dt.second);
  std::sort(tags.begin(), tags.end());
  return tags;
}

Vec3 value3(int dim, int tag, const std::vector<double>& param) {
  std::vector<double> xyz;
  gmsh::model::getValue(dim, tag, param, xyz);
  return {xyz.at(0), xyz.at(1), xyz.at(2)};
}

std::vector<Vec3> values3(int dim, int tag, const std::vector<double>& params) {
  std::vector<double> xyz;
  gmsh::model::getValue(dim, tag, params, xyz);
  std::vector<Vec3> out(xyz.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return out;
}

struct PlaneFrame {
  Vec3 origin, u, v, n;
  Vec2 to2d(Vec3 p) const {
    Vec3 d = p - origin;
    return {dot(d, u), dot(d, v)};
  }
  Vec2 dir2d(Vec3 d) const { return {dot(d, u), dot(d, v)}; }
};

double surface_diagonal(int tag) {
  double x0, y0, z0, x1, y1, z1;
  gmsh::model::getBoundingBox(2, tag, x0, y0, z0, x1, y1, z1);
  return dist(Vec3{x0, y0, z0}, Vec3{x1, y1, z1});
}

// The plane of a surface, if it is one: an OpenCASCADE plane, or any surface whose samples lie
// within `tolerance` (relative to its diagonal) of their best-fit plane. `type` gets Gmsh's type.
std::optional<PlaneFrame> plane_of(int tag, double tolerance, std::string* type) {
  std::string t;
  gmsh::model::getType(2, tag, t);
  if (type) *type = t;
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(2, tag, lo, hi);
  if (lo.size() < 2 || hi.size() < 2) return std::nullopt;
  PlaneFrame f;
  if (t == "Plane") {
    std::vector<double> d;
    gmsh::model::getDerivative(2, tag, {0, 0}, d);
    Vec3 du{d.at(0), d.at(1), d.at(2)}, dv{d.at(3), d.at(4), d.at(5)};
    f.origin = value3(2, tag, {0, 0});
    f.u = normalized(du);
    f.n = normalized(cross(du, dv));
    f.v = cross(f.n, f.u);
    if (norm(f.u) > 0.5 && norm(f.n) > 0.5) return f;
  }
  // Sample the surface on a grid of its parameters and fit a plane.
  const int k = 9;
  std::vector<double> params;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      params.push_back(lo[0] + (hi[0] - lo[0]) * i / (k - 1));
      params.push_back(lo[1] + (hi[1] - lo[1]) * j / (k - 1));
    }
  std::vector<Vec3> pts = values3(2, tag, params);
  if (pts.size() < 3) return std::nullopt;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Vec3& p : pts) c += Eigen::Vector3d(p.x, p.y, p.z);
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) {
    Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - c;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0), u = eig.eigenvectors().col(2);
  double diag = std::max(surface_diagonal(tag), 1e-300);
  double worst = 0;
  for (const Vec3& p : pts) worst = std::max(worst, std::fabs((Eigen::Vector3d(p.x, p.y, p.z) - c).dot(n)));
  if (!(worst <= tolerance * diag)) return std::nullopt;
  f.origin = {c.x(), c.y(), c.z()};
  f.n = normalized(Vec3{n.x(), n.y(), n.z()});
  std::vector<double> nn;
  gmsh::model::getNormal(tag, {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])}, nn);
  if (nn.size() >= 3 && dot(f.n, Vec3{nn[0], nn[1], nn[2]}) < 0) f.n = -f.n;
  f.u = normalized(Vec3{u.x(), u.y(), u.z()});
  f.v = cross(f.n, f.u);
  return f;
}

// Centre and radius of the circle through three points (nullopt if they are collinear).
std::optional<std::pair<Vec2, double>> circle_through(Vec2 a, Vec2 b, Vec2 c) {
  Vec2 ab = b - a, ac = c - a;
  double d = 2 * cross(ab, ac);
  if (d == 0) return std::nullopt;
  Vec2 o = a + Vec2{ac.y * norm2(ab) - ab.y * norm2(ac), ab.x * norm2(ac) - ac.x * norm2(ab)} / d;
  double r = (dist(o, a) + dist(o, b) + dist(o, c)) / 3;
  return std::make_pair(o, r);
}

struct OrientedCurve {
  int tag = 0;
  bool forward = true;  // loop order follows the curve's parametrisation
  int start = 0, end = 0;  // point tags in loop order
};

// Splits the boundary curves of a face into closed loops by chaining shared end points
// (following Gmsh's order and orientation where it chains, reversing curves where needed).
std::vector<std::vector<OrientedCurve>> chain_loops(const std::vector<OrientedCurve>& curves, const std::string& where) {
  std::unordered_map<int, std::vector<int>> at_point;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    at_point[curves[i].start].push_back(static_cast<int>(i));
    if (curves[i].end != curves[i].start) at_point[curves[i].end].push_back(static_cast<int>(i));
  }
  std::vector<char> used(curves.size(), 0);
  std::vector<std::vector<OrientedCurve>> loops;
  for (std::size_t first = 0; first < curves.size(); ++first) {
    if (used[first]) continue;
    used[first] = 1;
    std::vector<OrientedCurve> loop{curves[first]};
    std::size_t last = first;
    while (loop.back().end != loop.front().start) {
      int here = loop.back().end;
      int pick = -1;
      if (last + 1 < curves.size() && !used[last + 1] &&
          (curves[last + 1].start == here || curves[last + 1].end == here))
        pick = static_cast<int>(last + 1);
      if (pick < 0) {
        auto it = at_point.find(here);
        if (it != at_point.end())
          for (int c : it->second)
            if (!used[c]) {
              pick = c;
              break;
            }
      }
      if (pick < 0) throw InputError(where + " has an open boundary at point " + std::to_string(here));
      used[pick] = 1;
      OrientedCurve c = curves[pick];
      if (c.start != here) {
        std::swap(c.start, c.end);
        c.forward = !c.forward;
      }
      loop.push_back(c);
      last = static_cast<std::size_t>(pick);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

// Points of a curve between parameters t0 < t1, no two consecutive farther apart than `step`.
void sample_curve(int tag, double t0, double t1, double step, const PlaneFrame& frame, std::vector<double>& ts,
                  std::vector<Vec2>& pts) {
  auto eval = [&](const std::vector<double>& params) {
    std::vector<Vec3> p = values3(1, tag, params);
    std::vector<Vec2> q(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) q[i] = frame.to2d(p[i]);
    return q;
  };
  const std::size_t cap = 2000000;
  int n = 32;
  ts.clear();
  for (int i = 0; i <= n; ++i) ts.push_back(t0 + (t1 - t0) * i / n);
  pts = eval(ts);
  double length = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) length += dist(pts[i - 1], pts[i]);
  if (step > 0 && std::isfinite(length)) {
    double want = std::ceil(1.25 * length / step);
    n = static_cast<int>(std::clamp(want, 8.0, 1e6));
    ts.clear();
    for (int i = 0; i <= n; ++i) ts.push_back(t0 + (t1 - t0) * i / n);
    pts = eval(ts);
    for (int pass = 0; pass < 30; ++pass) {
      std::vector<double> more;
      std::vector<double> merged;
      bool refined = false;
      for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
        merged.push_back(ts[i]);
        double d = dist(pts[i], pts[i + 1]);
        if (d > step && ts.size() < cap) {
          int k = static_cast<int>(std::ceil(d / step)) + 1;
          for (int j = 1; j < k; ++j) merged.push_back(ts[i] + (ts[i + 1] - ts[i]) * j / k);
          refined = true;
        }
      }
      merged.push_back(ts.back());
      if (!refined) break;
      ts = std::move(merged);
      pts = eval(ts);
    }
  }
}

std::string face_place(const std::string& path, int tag) { return path + " face " + std::to_string(tag); }

/// A polyline edge whose samples lie on a straight segment or a circular arc within `tol` (a
/// B-spline or other curve type that is one: exporters write lines as degree-1 B-splines, and a
/// scaled shape has only B-splines) becomes that Line or Arc, with its parameters kept in a table
/// (ObjectEdge::param_at_t). Exact geometry for the medial axis, and a query costs one segment or
/// circle instead of a scan of a thousand.
void exact_line_or_arc(ObjectEdge& e, bool closed, double tol) {
  const std::vector<Vec2>& p = e.polyline;
  const std::size_t n = p.size();
  if (n < 3 || e.polyline_params.size() != n) return;
  // The parameter at k / (m - 1) of the length, from the polyline (lines and arcs: t is that
  // fraction), as finely as it was sampled (a rational B-spline circle's parameter is far from
  // linear in the angle: 33 entries put Gmsh's point 1e-4 of the length off).
  std::vector<double> acc(n, 0);  // length along the polyline
  for (std::size_t i = 1; i < n; ++i) acc[i] = acc[i - 1] + dist(p[i - 1], p[i]);
  auto table = [&] {
    const std::size_t m = std::max<std::size_t>(33, n);
    std::vector<double> out;
    out.reserve(m);
    std::size_t i = 1;
    for (std::size_t k = 0; k < m; ++k) {
      const double want = acc[n - 1] * static_cast<double>(k) / static_cast<double>(m - 1);
      while (i + 1 < n && acc[i] < want) ++i;
      const double l = acc[i] - acc[i - 1];
      const double f = l > 0 ? std::clamp((want - acc[i - 1]) / l, 0.0, 1.0) : 0.0;
      out.push_back(e.polyline_params[i - 1] + f * (e.polyline_params[i] - e.polyline_params[i - 1]));
    }
    return out;
  };
  const Vec2 a = p.front(), b = p.back();
  const double len = dist(a, b);
  if (!closed && len > 0) {
    const Vec2 d = (b - a) * (1 / len);
    bool straight = true;
    double along = -tol;
    for (std::size_t i = 0; i < n && straight; ++i) {
      const Vec2 q = p[i] - a;
      const double s = dot(q, d);
      straight = std::fabs(cross(d, q)) <= tol && s >= along - tol && s <= len + tol;
      along = std::max(along, s);
    }
    if (straight) {
      e.param_at_t = table();
      e.kind = CurveKind::Line;
      e.polyline.clear();
      e.polyline_params.clear();
      return;
    }
  }
  auto circ = circle_through(p[0], p[n / 3], p[(2 * n) / 3]);
  // Against the polyline's length (a closed curve has no chord).
  if (!circ || !(circ->second > 0) || circ->second > 1e6 * acc[n - 1]) return;
  const Vec2 c = circ->first;
  const double r = circ->second;
  double sweep = 0;
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::fabs(dist(p[i], c) - r) > tol) return;
    if (i == 0) continue;
    const double turn = std::atan2(cross(p[i - 1] - c, p[i] - c), dot(p[i - 1] - c, p[i] - c));
    if (turn == 0) continue;
    const int s = turn > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return;  // back and forth: no arc
    sign = s;
    sweep += turn;
  }
  if (sign == 0 || std::fabs(sweep) > 2 * kPi + 1e-6) return;
  if (closed) sweep = sign * 2 * kPi;
  e.param_at_t = table();
  e.kind = CurveKind::Arc;
  e.center = c;
  e.radius = r;
  e.angle0 = std::atan2(a.y - c.y, a.x - c.x);
  e.sweep = sweep;
  e.polyline.clear();
  e.polyline_params.clear();
}

Face build_cad_face(const std::string& path, int face_tag, const CadFaceOptions& options, std::vector<double>* frame_out) {
  std::vector<int> tags = surface_tags();
  if (!std::binary_search(tags.begin(), tags.end(), face_tag)) {
    std::ostringstream m;
    m << path << ": no face with tag " << face_tag;
    if (tags.empty())
      m << " (the file has no faces)";
    else if (tags.front() == 1 && tags.back() == static_cast<int>(tags.size()))
      m << " (faces are 1.." << tags.back() << ")";
    else
      m << " (face tags are " << tags.front() << ".." << tags.back() << ", " << tags.size() << " faces)";
    throw InputError(m.str());
  }
  std::string type;
  std::optional<PlaneFrame> plane = plane_of(face_tag, options.planarity_tolerance, &type);
  if (!plane) throw InputError(path + ": face " + std::to_string(face_tag) + " is not planar (type " + type + ")");
  const PlaneFrame& frame = *plane;
  const std::string where = face_place(path, face_tag);

  // Boundary curves with their end points, oriented as Gmsh gives them.
  gmsh::vectorpair boundary;
  gmsh::model::getBoundary({{2, face_tag}}, boundary, false, true, false);
  if (boundary.empty()) throw InputError(where + " has no boundary curves");
  std::vector<OrientedCurve> curves;
  std::map<int, int> seen;
  for (const auto& dt : boundary) {
    OrientedCurve c;
    c.tag = std::abs(dt.second);
    c.forward = dt.second > 0;
    if (seen[c.tag]++)
      throw InputError(where + " uses curve " + std::to_string(c.tag) + " twice (a slit or seam)");
    gmsh::vectorpair ends;
    gmsh::model::getBoundary({{1, c.tag}}, ends, false, false, false);
    if (ends.empty()) throw InputError(where + ": curve " + std::to_string(c.tag) + " has no end points");
    int a = std::abs(ends.front().second), b = std::abs(ends.back().second);
    if (a != b) {  // make `a` the point at the start of the parametrisation
      std::vector<double> lo, hi;
      gmsh::model::getParametrizationBounds(1, c.tag, lo, hi);
      Vec3 s = value3(1, c.tag, {lo.at(0)});
      if (dist(s, value3(0, b, {})) < dist(s, value3(0, a, {}))) std::swap(a, b);
    }
    c.start = c.forward ? a : b;
    c.end = c.forward ? b : a;
    curves.push_back(c);
  }
  std::vector<std::vector<OrientedCurve>> loops = chain_loops(curves, where);

  // The face diagonal in the plane (from samples of the curves: a lower bound of the final
  // face's, so the polyline spacing is within options.polyline_step of the face diagonal).
  Box2 box;
  for (const OrientedCurve& c : curves) {
    std::vector<double> lo, hi;
    gmsh::model::getParametrizationBounds(1, c.tag, lo, hi);
    std::vector<double> ts;
    for (int i = 0; i <= 64; ++i) ts.push_back(lo.at(0) + (hi.at(0) - lo.at(0)) * i / 64);
    for (const Vec3& p : values3(1, c.tag, ts)) box.add(frame.to2d(p));
  }
  const double diag = box.diagonal();
  const double step = options.polyline_step * diag;

  Face face;
  face.source = where;
  std::unordered_map<int, int> vertex_of;
  auto vertex = [&](int ptag) {
    auto it = vertex_of.find(ptag);
    if (it != vertex_of.end()) return it->second;
    int idx = static_cast<int>(face.vertices.size());
    face.vertices.push_back({ptag, frame.to2d(value3(0, ptag, {}))});
    vertex_of[ptag] = idx;
    return idx;
  };

  for (const auto& loop_curves : loops) {
    Loop loop;
    for (const OrientedCurve& c : loop_curves) {
      ObjectEdge e;
      e.id = c.tag;
      e.v0 = vertex(c.start);
      e.v1 = vertex(c.end);
      std::string ctype;
      gmsh::model::getType(1, c.tag, ctype);
      e.curve_name = lower(ctype);
      std::vector<double> lo, hi;
      gmsh::model::getParametrizationBounds(1, c.tag, lo, hi);
      const double t0 = lo.at(0), t1 = hi.at(0);
      e.param0 = c.forward ? t0 : t1;
      e.param1 = c.forward ? t1 : t0;
      const bool closed = c.start == c.end;
      const Vec2 p0 = face.vertices[e.v0].p, p1 = face.vertices[e.v1].p;

      bool done = false;
      if (ctype == "Line" && !closed) {
        e.kind = CurveKind::Line;
        done = true;
      } else if (ctype == "Circle" || ctype == "Ellipse") {
        // Circles (and ellipses with equal axes) stay exact arcs; their parameter is the angle.
        std::vector<double> ts;
        const int k = 8;
        for (int i = 0; i < k; ++i) ts.push_back(t0 + (t1 - t0) * i / (closed ? k : k - 1));
        std::vector<Vec3> p3 = values3(1, c.tag, ts);
        std::vector<Vec2> p(p3.size());
        for (std::size_t i = 0; i < p3.size(); ++i) p[i] = frame.to2d(p3[i]);
        auto circ = circle_through(p[0], p[k / 3], p[(2 * k) / 3]);
        bool round = circ.has_value() && circ->second > 0;
        if (round)
          for (const Vec2& q : p) round = round && std::fabs(dist(q, circ->first) - circ->second) <= 1e-9 * diag;
        if (round) {
          Vec2 center = circ->first;
          double r = circ->second;
          std::vector<double> d;
          gmsh::model::getDerivative(1, c.tag, {t0}, d);
          Vec2 tangent = frame.dir2d(Vec3{d.at(0), d.at(1), d.at(2)});
          bool ccw = cross(p[0] - center, tangent) > 0;
          double natural = (ccw ? 1.0 : -1.0) * (t1 - t0);
          double sweep = c.forward ? natural : -natural;
          e.kind = CurveKind::Arc;
          e.center = center;
          e.radius = r;
          e.angle0 = std::atan2(p0.y - center.y, p0.x - center.x);
          if (closed) {
            e.sweep = sweep > 0 ? 2 * kPi : -2 * kPi;
          } else {
            // End exactly on the far vertex when it agrees with the parameter range.
            double a1 = std::atan2(p1.y - center.y, p1.x - center.x);
            double off = sweep >= 0 ? a1 - e.angle0 : e.angle0 - a1;
            off = std::fmod(off, 2 * kPi);
            if (off < 0) off += 2 * kPi;
            e.sweep = std::fabs(off - std::fabs(sweep)) <= 1e-6 ? (sweep >= 0 ? off : -off) : sweep;
          }
          done = true;
        }
      }
      if (!done) {
        e.kind = CurveKind::Polyline;
        std::vector<double> ts;
        std::vector<Vec2> pts;
        sample_curve(c.tag, t0, t1, step, frame, ts, pts);
        if (!c.forward) {
          std::reverse(ts.begin(), ts.end());
          std::reverse(pts.begin(), pts.end());
        }
        pts.front() = p0;
        pts.back() = p1;
        e.polyline = std::move(pts);
        e.polyline_params = std::move(ts);
        exact_line_or_arc(e, closed, 1e-9 * diag);
      }
      loop.edges.push_back(static_cast<int>(face.edges.size()));
      face.edges.push_back(std::move(e));
    }
    face.loops.push_back(std::move(loop));
  }

  // The outer loop is the one enclosing the largest area.
  std::size_t outer = 0;
  double best = -1;
  for (std::size_t i = 0; i < face.loops.size(); ++i) {
    double a = std::fabs(face.loop_area(static_cast<int>(i)));
    if (a > best) {
      best = a;
      outer = i;
    }
  }
  std::swap(face.loops[0], face.loops[outer]);
  face.normalise();
  validate_face(face);
  if (frame_out)
    *frame_out = {frame.origin.x, frame.origin.y, frame.origin.z, frame.u.x, frame.u.y,
                  frame.u.z,      frame.v.x,      frame.v.y,      frame.v.z};
  return face;
}

Face gmsh_read_cad_face(const std::string& path, int face_tag, const CadFaceOptions& options, std::vector<double>* frame) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  import_file(path);
  try {
    return build_cad_face(path, face_tag, options, frame);
  } catch (...) {
    rethrow_as_input_error(path, "cannot read face " + std::to_string(face_tag));
  }
}

std::vector<int> gmsh_planar_face_tags(const std::string& path) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  import_file(path);
  std::vector<int> out;
  try {
    const CadFaceOptions defaults;
    for (int tag : surface_tags())
      if (plane_of(tag, defaults.planarity_tolerance, nullptr)) out.push_back(tag);
  } catch (...) {
    rethrow_as_input_error(path, "cannot inspect the faces");
  }
  return out;
}

}  // namespace

}  // namespace medmesh

extern "C" __attribute__((visibility("default"))) const medmesh::detail::CadBackend* medmesh_cad_backend() {
  static const medmesh::detail::CadBackend backend{&medmesh::gmsh_read_cad_face, &medmesh::gmsh_planar_face_tags,
                                                   &medmesh::gmsh_io::read_cad_solids};
  return &backend;
}
