// The Gmsh surface-mesh module (libmedmesh_gmsh_surface.so, see meshing/detail/gmsh_surface_call.hpp):
// the faces of a fragmented BREP meshed in 2D by Gmsh with transfinite node counts on given curves.
// The only meshing/ file that includes gmsh.h. Gmsh runs in a forked child (the pattern of
// src/io/cad_solid_gmsh.cpp): a crash or a hang of its mesher becomes an error code, and the model
// the parent's Gmsh holds (read_solids' geometry) is not touched.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include <gmsh.h>

#include "meshing/detail/gmsh_surface_call.hpp"

namespace {

using medmesh::meshing::detail::GmshSurfaceInput;
using medmesh::meshing::detail::GmshSurfaceOutput;

// Flat byte encoding of the output, child -> parent.
struct Writer {
  std::string b;
  void u64(std::uint64_t x) { b.append(reinterpret_cast<const char*>(&x), 8); }
  void f64(double x) { b.append(reinterpret_cast<const char*>(&x), 8); }
  template <class T> void ints(const std::vector<T>& v) {
    u64(v.size());
    for (T x : v) u64(static_cast<std::uint64_t>(x));
  }
};
struct Reader {
  const std::string& b;
  std::size_t at = 0;
  bool u64(std::uint64_t& x) {
    if (at + 8 > b.size()) return false;
    std::memcpy(&x, b.data() + at, 8);
    at += 8;
    return true;
  }
  bool f64(double& x) {
    if (at + 8 > b.size()) return false;
    std::memcpy(&x, b.data() + at, 8);
    at += 8;
    return true;
  }
  template <class T> bool ints(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!u64(n) || n > b.size()) return false;
    v.resize(n);
    for (auto& x : v) {
      std::uint64_t y;
      if (!u64(y)) return false;
      x = static_cast<T>(y);
    }
    return true;
  }
};

std::string encode(const GmshSurfaceOutput& o) {
  Writer w;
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
  Reader r{bytes};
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
  int fds[2];
  if (::pipe(fds) != 0) {
    out.code = 1, out.message = "cannot create a pipe";
    return;
  }
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    out.code = 1, out.message = "cannot fork";
    return;
  }
  if (pid == 0) {  // child: mesh, send, _exit (no destructors, no atexit handlers)
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
    int status = 0;
    try {
      GmshSurfaceOutput o;
      mesh_and_collect(in, o);
      const std::string bytes = encode(o);
      std::size_t done = 0;
      while (done < bytes.size()) {
        const ssize_t w = ::write(fds[1], bytes.data() + done, bytes.size() - done);
        if (w <= 0) {
          status = 3;
          break;
        }
        done += static_cast<std::size_t>(w);
      }
    } catch (...) {
      status = 2;
    }
    ::close(fds[1]);
    ::_exit(status);
  }
  ::close(fds[1]);
  std::string bytes;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(in.timeout_seconds);
  char buf[1 << 16];
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child is done
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    out.code = 1, out.message = "Gmsh's surface mesher did not finish in " + std::to_string(static_cast<int>(in.timeout_seconds)) + " s";
  } else if (WIFSIGNALED(status)) {
    out.code = 1, out.message = "Gmsh's surface mesher crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    out.code = 1, out.message = "Gmsh's surface mesher failed on " + in.brep_path;
  } else if (!decode(bytes, out)) {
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
