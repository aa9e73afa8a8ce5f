#include "io/stl_solid.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/errors.hpp"
#include "geometry/closed_surface.hpp"
#include "geometry/triangle_bvh.hpp"
#include "io/input_file.hpp"

namespace medmesh {

namespace {

constexpr double kPi = std::numbers::pi;

bool finite(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::vector<std::array<Vec3, 3>> parse_binary(const std::string& path, const std::string& data) {
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  std::vector<std::array<Vec3, 3>> out;
  out.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = data.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // skip the normal
    std::array<Vec3, 3> tri;
    for (int k = 0; k < 3; ++k) {
      float c[3];
      std::memcpy(c, rec + 12 * k, 12);
      tri[k] = {c[0], c[1], c[2]};
      if (!finite(tri[k])) throw InputError(path + ": triangle " + std::to_string(t + 1) + " has a non-finite coordinate");
    }
    out.push_back(tri);
  }
  return out;
}

std::vector<std::array<Vec3, 3>> parse_ascii(const std::string& path, const std::string& data) {
  std::istringstream in(data);
  std::string word;
  std::vector<Vec3> corners;
  long line_words = 0;
  bool saw_facet = false;
  while (in >> word) {
    ++line_words;
    for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (word == "facet") saw_facet = true;
    if (word != "vertex") continue;
    std::string xs, ys, zs;
    if (!(in >> xs >> ys >> zs)) throw InputError(path + ": truncated ASCII STL (a vertex without three coordinates)");
    Vec3 p;
    try {
      std::size_t i1, i2, i3;
      p = {std::stod(xs, &i1), std::stod(ys, &i2), std::stod(zs, &i3)};
      if (i1 != xs.size() || i2 != ys.size() || i3 != zs.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(path + ": ASCII STL vertex " + std::to_string(corners.size() + 1) + " has a non-numeric coordinate (\"" +
                       xs + " " + ys + " " + zs + "\")");
    }
    if (!finite(p)) throw InputError(path + ": ASCII STL vertex " + std::to_string(corners.size() + 1) + " is not finite");
    corners.push_back(p);
  }
  if (!saw_facet || corners.empty()) throw InputError(path + ": not an STL file (no facets)");
  if (corners.size() % 3 != 0) throw InputError(path + ": truncated ASCII STL (" + std::to_string(corners.size()) + " vertices, not a multiple of 3)");
  std::vector<std::array<Vec3, 3>> out(corners.size() / 3);
  for (std::size_t t = 0; t < out.size(); ++t) out[t] = {corners[3 * t], corners[3 * t + 1], corners[3 * t + 2]};
  return out;
}

/// Geometry of an STL solid: the triangles of each patch.
class MeshGeometry final : public SurfaceGeometry {
 public:
  struct Patch {
    TriangleBVH triangles;
    std::vector<Vec3> normals;  // per triangle, outward unit
    Vec3 origin, ux, uy, n;     // best-fit plane frame, for (u, v)
  };
  MeshGeometry(std::string source, std::vector<Patch> patches) : source_(std::move(source)), patches_(std::move(patches)) {}

  const Patch& patch(int id) const {
    if (id < 1 || id > static_cast<int>(patches_.size()))
      throw InvalidArgument("the solid of " + source_ + " has no face " + std::to_string(id));
    return patches_[id - 1];
  }
  SurfacePoint closest_point(int face_id, const Vec3& p) const override {
    const Patch& pa = patch(face_id);
    TriangleBVH::Hit h = pa.triangles.closest(p);
    SurfacePoint s;
    s.point = h.point;
    s.distance = h.distance;
    s.normal = pa.normals[h.triangle];
    Vec3 d = h.point - pa.origin;
    s.u = dot(d, pa.ux);
    s.v = dot(d, pa.uy);
    return s;
  }
  // The patch point above (u, v) of its best-fit plane: the crossing of the plane's normal line
  // there with the nearest triangle (exact inverse of closest_point where the patch is a height
  // field over that plane), else the patch point closest to the plane point.
  Vec3 point_at(int face_id, double u, double v, Vec3* normal) const override {
    const Patch& pa = patch(face_id);
    Vec3 q = pa.origin + pa.ux * u + pa.uy * v;
    const auto& nodes = pa.triangles.nodes();
    const auto& tris = pa.triangles.triangles();
    double best = INFINITY;
    Vec3 out;
    int best_t = -1;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const Vec3 &a = nodes[tris[t][0]], &b = nodes[tris[t][1]], &c = nodes[tris[t][2]];
      // q + s n in triangle abc (Moller-Trumbore).
      Vec3 e1 = b - a, e2 = c - a, pv = cross(pa.n, e2);
      double det = dot(e1, pv);
      if (std::fabs(det) < 1e-300) continue;
      Vec3 tv = q - a;
      double bu = dot(tv, pv) / det;
      if (bu < -1e-12 || bu > 1 + 1e-12) continue;
      Vec3 qv = cross(tv, e1);
      double bv = dot(pa.n, qv) / det;
      if (bv < -1e-12 || bu + bv > 1 + 1e-12) continue;
      double sd = dot(e2, qv) / det;
      if (std::fabs(sd) < best) {
        best = std::fabs(sd);
        out = q + pa.n * sd;
        best_t = static_cast<int>(t);
      }
    }
    if (best_t < 0) {
      TriangleBVH::Hit h = pa.triangles.closest(q);
      out = h.point;
      best_t = h.triangle;
    }
    if (normal) *normal = pa.normals[best_t];
    return out;
  }

 private:
  std::string source_;
  std::vector<Patch> patches_;
};

}  // namespace

std::vector<std::array<Vec3, 3>> read_stl_triangles(const std::string& path) {
  std::string data = read_input_file(path);
  if (data.empty()) throw InputError(path + ": the file is empty");
  // Binary: an 80-byte header, a count, 50 bytes per triangle; the size must match exactly.
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + 50 * static_cast<std::uint64_t>(n) == data.size()) {
      if (n == 0) throw InputError(path + ": the STL file has no triangles");
      return parse_binary(path, data);
    }
  }
  std::size_t first = data.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && data.compare(first, 5, "solid") == 0) return parse_ascii(path, data);
  if (data.size() >= 84) throw InputError(path + ": not an STL file (neither ASCII \"solid\" nor a binary STL of matching size)");
  throw InputError(path + ": not an STL file (too short for a binary STL, no ASCII \"solid\" header)");
}

Solid read_stl_solid(const std::string& path, const SolidReadOptions& options) {
  std::vector<std::array<Vec3, 3>> soup = read_stl_triangles(path);

  // Merge coincident corners (within 1e-9 of the bounding-box diagonal) through a hash grid.
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& t : soup)
    for (const Vec3& p : t) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
  const double diag = dist(lo, hi);
  if (!(diag > 0)) throw InputError(path + ": all triangles are at one point");
  const double eps = 1e-9 * diag;
  struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
      return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, CellHash> grid;
  Solid s;
  s.id = 1;
  s.source = path;
  std::vector<Vec3>& nodes = s.boundary.nodes;
  auto node_of = [&](const Vec3& p) {
    std::array<std::int64_t, 3> c{static_cast<std::int64_t>(std::floor((p.x - lo.x) / eps)),
                                  static_cast<std::int64_t>(std::floor((p.y - lo.y) / eps)),
                                  static_cast<std::int64_t>(std::floor((p.z - lo.z) / eps))};
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int k : it->second)
            if (dist(nodes[k], p) <= eps) return k;
        }
    int k = static_cast<int>(nodes.size());
    nodes.push_back(p);
    grid[c].push_back(k);
    return k;
  };
  std::vector<std::array<int, 3>>& tris = s.boundary.triangles;
  for (const auto& t : soup) {
    std::array<int, 3> tri{node_of(t[0]), node_of(t[1]), node_of(t[2])};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;  // collapsed sliver
    tris.push_back(tri);
  }
  if (tris.empty()) throw InputError(path + ": every triangle is degenerate");
  std::string problem = orient_closed_surface(nodes, tris);
  if (!problem.empty()) throw InputError(path + ": the STL surface is not a closed manifold (" + problem + ")");
  s.volume = signed_volume(nodes, tris);
  if (!(s.volume > 1e-12 * diag * diag * diag))
    throw InputError(path + ": the solid's volume is not positive (" + std::to_string(s.volume) + ")");
  s.box_lo = lo;
  s.box_hi = hi;

  // Triangle normals and edge adjacency.
  const int nt = static_cast<int>(tris.size());
  std::vector<Vec3> normal(nt);
  std::vector<double> area(nt);
  for (int t = 0; t < nt; ++t) {
    Vec3 c = cross(nodes[tris[t][1]] - nodes[tris[t][0]], nodes[tris[t][2]] - nodes[tris[t][0]]);
    area[t] = 0.5 * norm(c);
    normal[t] = normalized(c);
  }
  std::map<std::pair<int, int>, std::array<int, 2>> edge_tris;
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      int a = tris[t][k], b = tris[t][(k + 1) % 3];
      auto [it, fresh] = edge_tris.emplace(std::make_pair(std::min(a, b), std::max(a, b)), std::array<int, 2>{t, -1});
      if (!fresh) it->second[1] = t;
    }

  // Patches: flood fill across edges whose normals differ by less than the feature angle.
  const double cos_feature = std::cos(options.feature_angle * kPi / 180);
  std::vector<std::vector<int>> nb(nt);
  for (const auto& [e, tt] : edge_tris)
    if (dot(normal[tt[0]], normal[tt[1]]) > cos_feature) {
      nb[tt[0]].push_back(tt[1]);
      nb[tt[1]].push_back(tt[0]);
    }
  std::vector<int> patch(nt, 0);  // face id, from 1
  int npatch = 0;
  for (int t0 = 0; t0 < nt; ++t0) {
    if (patch[t0]) continue;
    patch[t0] = ++npatch;
    std::vector<int> todo{t0};
    while (!todo.empty()) {
      int t = todo.back();
      todo.pop_back();
      for (int o : nb[t])
        if (!patch[o]) {
          patch[o] = npatch;
          todo.push_back(o);
        }
    }
  }
  s.boundary.triangle_face = patch;

  // Object vertices: nodes where three or more patches meet.
  std::vector<std::set<int>> node_patches(nodes.size());
  for (int t = 0; t < nt; ++t)
    for (int v : tris[t]) node_patches[v].insert(patch[t]);
  std::vector<int> vertex_id(nodes.size(), -1);
  auto make_vertex = [&](int n) {
    if (vertex_id[n] < 0) {
      vertex_id[n] = static_cast<int>(s.vertices.size()) + 1;
      s.vertices.push_back({vertex_id[n], nodes[n]});
    }
    return vertex_id[n];
  };
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (node_patches[n].size() >= 3) make_vertex(static_cast<int>(n));

  // Object edges: per pair of patches, the graph of their shared mesh edges, cut into chains at
  // object vertices and at chain ends (degree != 2).
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> pair_edges;
  for (const auto& [e, tt] : edge_tris) {
    int p = patch[tt[0]], q = patch[tt[1]];
    if (p != q) pair_edges[{std::min(p, q), std::max(p, q)}].push_back(e);
  }
  for (const auto& [pq, list] : pair_edges) {
    std::map<int, std::vector<int>> adj;
    for (const auto& [a, b] : list) {
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
    auto is_break = [&](int n) { return vertex_id[n] >= 0 || adj[n].size() != 2; };
    std::set<std::pair<int, int>> used;
    auto walk = [&](int start, int first_step) {
      std::vector<int> chain{start};
      int cur = start, next = first_step;
      while (true) {
        used.insert({std::min(cur, next), std::max(cur, next)});
        chain.push_back(next);
        if (next == start || is_break(next)) break;
        int after = -1;
        for (int o : adj[next])
          if (!used.count({std::min(next, o), std::max(next, o)})) {
            after = o;
            break;
          }
        if (after < 0) break;
        cur = next;
        next = after;
      }
      return chain;
    };
    std::vector<std::vector<int>> chains;
    for (const auto& [n, nbs] : adj)
      if (is_break(n))
        for (int o : nbs)
          if (!used.count({std::min(n, o), std::max(n, o)})) chains.push_back(walk(n, o));
    for (const auto& [n, nbs] : adj)  // closed loops without an object vertex
      for (int o : nbs)
        if (!used.count({std::min(n, o), std::max(n, o)})) chains.push_back(walk(n, o));
    for (const auto& chain : chains) {
      SolidEdge e;
      e.id = static_cast<int>(s.edges.size()) + 1;
      e.faces = {pq.first, pq.second};
      bool closed = chain.front() == chain.back();
      if (!closed || vertex_id[chain.front()] >= 0) {
        // chain ends are object vertices (made here when only the chain ends there)
        e.v0 = make_vertex(chain.front());
        e.v1 = make_vertex(chain.back());
      }
      double total = 0, weight = 0;
      for (std::size_t k = 0; k < chain.size(); ++k) {
        e.polyline.push_back(nodes[chain[k]]);
        if (k + 1 == chain.size()) break;
        int a = chain[k], b = chain[k + 1];
        const auto& tt = edge_tris.at({std::min(a, b), std::max(a, b)});
        int t1 = patch[tt[0]] == pq.first ? tt[0] : tt[1], t2 = t1 == tt[0] ? tt[1] : tt[0];
        double theta = std::acos(std::clamp(dot(normal[t1], normal[t2]), -1.0, 1.0));
        int c2 = tris[t2][0] + tris[t2][1] + tris[t2][2] - a - b;
        bool convex = dot(nodes[c2] - nodes[a], normal[t1]) < 0;
        double len = dist(nodes[a], nodes[b]);
        total += len * (convex ? kPi - theta : kPi + theta);
        weight += len;
      }
      e.dihedral = weight > 0 ? total / weight : kPi;
      s.edges.push_back(std::move(e));
    }
  }

  // Faces and their geometry.
  std::vector<MeshGeometry::Patch> patches(npatch);
  s.faces.resize(npatch);
  for (int p = 0; p < npatch; ++p) {
    s.faces[p].id = p + 1;
    s.faces[p].kind = SurfaceKind::Mesh;
  }
  for (const SolidEdge& e : s.edges)
    for (int f : {e.faces[0], e.faces[1]}) {
      SolidFace& face = s.faces[f - 1];
      if (face.edges.empty() || face.edges.back() != e.id) face.edges.push_back(e.id);
      for (int v : {e.v0, e.v1})
        if (v >= 0 && std::find(face.vertices.begin(), face.vertices.end(), v) == face.vertices.end()) face.vertices.push_back(v);
    }
  std::vector<std::vector<int>> patch_tris(npatch);
  for (int t = 0; t < nt; ++t) {
    patch_tris[patch[t] - 1].push_back(t);
    s.faces[patch[t] - 1].area += area[t];
  }
  for (int p = 0; p < npatch; ++p) {
    std::sort(s.faces[p].vertices.begin(), s.faces[p].vertices.end());
    std::vector<std::array<int, 3>> local_tris;
    std::unordered_map<int, int> local;
    std::vector<Vec3> local_nodes;
    MeshGeometry::Patch& pa = patches[p];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double wsum = 0;
    for (int t : patch_tris[p]) {
      std::array<int, 3> lt;
      for (int k = 0; k < 3; ++k) {
        auto [it, fresh] = local.emplace(tris[t][k], static_cast<int>(local_nodes.size()));
        if (fresh) local_nodes.push_back(nodes[tris[t][k]]);
        lt[k] = it->second;
      }
      local_tris.push_back(lt);
      pa.normals.push_back(normal[t]);
      Vec3 m = (nodes[tris[t][0]] + nodes[tris[t][1]] + nodes[tris[t][2]]) / 3.0;
      c += Eigen::Vector3d(m.x, m.y, m.z) * area[t];
      wsum += area[t];
    }
    c /= std::max(wsum, 1e-300);
    // Best-fit plane: the area-weighted covariance of the triangle centroids; u, v along its
    // two largest axes.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    for (int t : patch_tris[p]) {
      Vec3 m = (nodes[tris[t][0]] + nodes[tris[t][1]] + nodes[tris[t][2]]) / 3.0;
      Eigen::Vector3d d = Eigen::Vector3d(m.x, m.y, m.z) - c;
      cov += area[t] * d * d.transpose();
      nsum += area[t] * Eigen::Vector3d(normal[t].x, normal[t].y, normal[t].z);
    }
    Eigen::Vector3d nrm;
    if (nsum.norm() > 0.5 * wsum) {
      nrm = nsum.normalized();  // a near-flat patch: its mean normal
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      nrm = es.eigenvectors().col(0);
    }
    Eigen::Vector3d ax = std::fabs(nrm.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    Eigen::Vector3d ux = (ax - ax.dot(nrm) * nrm).normalized(), uy = nrm.cross(ux);
    pa.origin = {c.x(), c.y(), c.z()};
    pa.n = {nrm.x(), nrm.y(), nrm.z()};
    pa.ux = {ux.x(), ux.y(), ux.z()};
    pa.uy = {uy.x(), uy.y(), uy.z()};
    pa.triangles = TriangleBVH(std::move(local_nodes), std::move(local_tris));
  }
  s.geometry = std::make_shared<MeshGeometry>(path, std::move(patches));
  return s;
}

}  // namespace medmesh
