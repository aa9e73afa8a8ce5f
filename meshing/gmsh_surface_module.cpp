// The Gmsh surface-mesh module (libmedmesh_gmsh_surface.so, see meshing/detail/gmsh_surface_call.hpp):
// the faces of a fragmented BREP meshed in 2D by Gmsh with transfinite node counts on given curves.
// The only meshing/ file that includes gmsh.h. Gmsh runs in a forked child (core/child_process.hpp, as in
// src/io/cad_solid_gmsh.cpp): a crash or a hang of its mesher becomes an error code, and the model
// the parent's Gmsh holds (read_solids' geometry) is not touched.

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include <gmsh.h>

#include "core/byte_codec.hpp"
#include "core/child_process.hpp"
#include "geometry/curvature_size.hpp"
#include "io/gmsh_curvature_sizes.hpp"
#include "meshing/detail/gmsh_surface_call.hpp"

namespace {

using medmesh::meshing::detail::GmshSurfaceInput;
using medmesh::meshing::detail::GmshSurfaceOutput;
using medmesh::CurvedFace;
using medmesh::curved_face_size;

// The output, child -> parent (core/byte_codec.hpp).
std::string encode(const GmshSurfaceOutput& o) {
  medmesh::ByteWriter w;
  w.ints(o.node_tags);
  w.u64(o.xyz.size());
  for (double x : o.xyz) w.f64(x);
  w.ints(o.faces);
  for (const auto& t : o.face_triangles) w.ints(t);
  w.ints(o.curve_tags);
  for (const auto& c : o.curve_chain) w.ints(c);
  w.ints(o.curve_closed);
  return w.b;
}
bool decode(const std::string& bytes, GmshSurfaceOutput& o) {
  medmesh::ByteReader r{bytes};
  std::uint64_t n = 0;
  if (!r.ints(o.node_tags) || !r.u64(n) || n > bytes.size()) return false;
  o.xyz.resize(n);
  for (double& x : o.xyz)
    if (!r.f64(x)) return false;
  if (!r.ints(o.faces)) return false;
  o.face_triangles.resize(o.faces.size());
  for (auto& t : o.face_triangles)
    if (!r.ints(t)) return false;
  if (!r.ints(o.curve_tags)) return false;
  o.curve_chain.resize(o.curve_tags.size());
  for (auto& c : o.curve_chain)
    if (!r.ints(c)) return false;
  return r.ints(o.curve_closed) && r.at == bytes.size() && o.curve_closed.size() == o.curve_tags.size();
}

// The nodes of a curve's line elements in order: a path from one end to the other, or a cycle.
bool chain(const std::vector<std::size_t>& seg, std::vector<long>& out, int& closed) {
  std::map<std::size_t, std::vector<std::size_t>> adj;
  for (std::size_t i = 0; i + 1 < seg.size(); i += 2) {
    adj[seg[i]].push_back(seg[i + 1]);
    adj[seg[i + 1]].push_back(seg[i]);
  }
  if (adj.empty()) return false;
  std::size_t start = adj.begin()->first;
  closed = 1;
  for (const auto& [n, nb] : adj) {
    if (nb.size() > 2) return false;
    if (nb.size() == 1) {
      start = n;
      closed = 0;
      break;
    }
  }
  std::size_t prev = static_cast<std::size_t>(-1), cur = start;
  out.clear();
  while (true) {
    out.push_back(static_cast<long>(cur));
    std::size_t next = static_cast<std::size_t>(-1);
    for (std::size_t nb : adj[cur])
      if (nb != prev && (out.size() < 2 || nb != static_cast<std::size_t>(out[out.size() - 2]))) next = nb;
    if (next == static_cast<std::size_t>(-1) || next == start) break;
    prev = cur;
    cur = next;
    if (out.size() > adj.size()) return false;
  }
  return out.size() == adj.size();
}

// Mesh sizes at the points: curved_face_size of the smallest radius of curvature of the faces
// around the point (Gmsh's principal curvatures on a 7 x 7 grid of each face), 2 pi R / per_circle
// or, with a volume tolerance, the budget's chords, kernel by kernel (geometry/curvature_size.hpp).
// Chords on holes and fillets then keep the volume within the tet kernels' budget.
// \pre 3 <= min_per_circle <= per_circle (mesh_kernels checks its options).
void set_curvature_point_sizes(double size, double per_circle, double volume_tolerance, double min_per_circle) {
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 1);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  std::vector<CurvedFace> curved;
  for (const auto& [dim, f] : faces) {
    std::vector<double> lo, hi, uv, kmax, kmin, dmax, dmin;
    double k = 0;
    try {
      gmsh::model::getParametrizationBounds(2, f, lo, hi);
      if (lo.size() >= 2 && hi.size() >= 2) {
        for (int i = 0; i < 7; ++i)
          for (int j = 0; j < 7; ++j)
            uv.insert(uv.end(), {lo[0] + (hi[0] - lo[0]) * (i + 0.5) / 7, lo[1] + (hi[1] - lo[1]) * (j + 0.5) / 7});
        gmsh::model::getPrincipalCurvatures(f, uv, kmax, kmin, dmax, dmin);
      }
    } catch (...) {
    }
    for (double x : kmax)
      if (std::isfinite(x)) k = std::max(k, std::fabs(x));
    for (double x : kmin)
      if (std::isfinite(x)) k = std::max(k, std::fabs(x));
    double area = 0;
    if (k > 0 && volume_tolerance > 0) try {
        gmsh::model::occ::getMass(2, f, area);
      } catch (...) {
        area = 0;  // left out of the budget: the per-circle size
      }
    curved.push_back({k > 0 ? 1 / k : INFINITY, area});
  }
  std::vector<int> tags;
  for (const auto& [dim, f] : faces) tags.push_back(f);
  std::vector<double> chord(curved.size(), 0);
  if (volume_tolerance > 0) chord = medmesh::gmsh_io::model_volume_chords(tags, curved, volume_tolerance);
  std::map<int, double> face_size;
  for (std::size_t i = 0; i < faces.size(); ++i)
    face_size[tags[i]] = curved_face_size(curved[i].radius, size, per_circle, chord[i], min_per_circle);
  medmesh::gmsh_io::set_point_sizes_from_faces(face_size, size);
}

void mesh_and_collect(const GmshSurfaceInput& in, GmshSurfaceOutput& o) {
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 0);
  gmsh::model::add("medmesh-kernel-surfaces");
  gmsh::vectorpair shapes;
  gmsh::model::occ::importShapes(in.brep_path, shapes, false);
  gmsh::model::occ::synchronize();
  gmsh::option::setNumber("Mesh.MeshSizeMax", in.size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", in.curvature);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 1);
  gmsh::option::setNumber("Mesh.RecombineAll", 0);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  gmsh::option::setNumber("Mesh.Algorithm", in.algorithm);
  gmsh::option::setNumber("General.NumThreads", 1);
  gmsh::option::setNumber("Mesh.MaxNumThreads1D", 1);
  gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
  gmsh::option::setNumber("General.AbortOnError", 0);
  if (in.points_per_circle > 0)
    set_curvature_point_sizes(in.size, in.points_per_circle, in.volume_tolerance, in.min_points_per_circle);
  gmsh::vectorpair curves;
  gmsh::model::getEntities(curves, 1);
  for (std::size_t i = 0; i < in.curves.size(); ++i) {
    // A closed curve repeats its vertex at both ends of Gmsh's count (measured on Gmsh 4.8).
    gmsh::vectorpair ends;
    gmsh::model::getBoundary({{1, in.curves[i]}}, ends, false, false, false);
    const bool closed = ends.size() < 2 || std::abs(ends[0].second) == std::abs(ends[1].second);
    gmsh::model::mesh::setTransfiniteCurve(in.curves[i], in.curve_nodes[i] + (closed ? 1 : 0));
  }
  gmsh::model::mesh::generate(2);

  std::vector<std::size_t> tags;
  std::vector<double> xyz, param;
  gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, false, false);
  for (std::size_t t : tags) o.node_tags.push_back(static_cast<long>(t));
  o.xyz = xyz;
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  for (const auto& [dim, tag] : faces) {
    std::vector<std::size_t> elements, nodes;
    gmsh::model::mesh::getElementsByType(2, elements, nodes, tag);
    o.faces.push_back(tag);
    o.face_triangles.emplace_back(nodes.begin(), nodes.end());
  }
  for (const auto& [dim, tag] : curves) {
    std::vector<std::size_t> elements, nodes;
    gmsh::model::mesh::getElementsByType(1, elements, nodes, tag);
    std::vector<long> c;
    int closed = 0;
    if (!chain(nodes, c, closed)) continue;  // unmeshed or degenerate curve: no chain
    o.curve_tags.push_back(tag);
    o.curve_chain.push_back(std::move(c));
    o.curve_closed.push_back(closed);
  }
}

void run(const GmshSurfaceInput& in, GmshSurfaceOutput& out) {
  const medmesh::ChildResult r = medmesh::run_in_child([&] {
    GmshSurfaceOutput o;
    mesh_and_collect(in, o);
    return encode(o);
  }, in.timeout_seconds);
  if (!r.ok) {
    out.code = 1;
    out.message = r.why == "failed" ? "Gmsh's surface mesher failed on " + in.brep_path : "Gmsh's surface mesher " + r.why;
  } else if (!decode(r.bytes, out)) {
    out = GmshSurfaceOutput{};
    out.code = 1, out.message = "Gmsh's surface mesher's output was incomplete";
  }
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void medmesh_gmsh_surface_run(const GmshSurfaceInput& in,
                                                                                 GmshSurfaceOutput& out) {
  try {
    run(in, out);
  } catch (...) {
    out.code = 1;
    out.message = "Gmsh surface module: unexpected failure";
  }
}
