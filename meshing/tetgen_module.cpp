// The TetGen module (libmedmesh_tetgen.so, see meshing/detail/tetgen_call.hpp): pieces 1 and 2 of
// the adapter (our arrays -> tetgenio, tetrahedralize) and the copy out of tetgenio. The only file
// that includes tetgen.h.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

#include <cstdio>
#include <exception>
#include <new>

#include "meshing/detail/tetgen_call.hpp"

// TETLIBRARY makes terminatetetgen() throw an int (the Debian library is built that way: it calls
// __cxa_throw and never exit()).
#define TETLIBRARY
#include <tetgen.h>

namespace {

using medmesh::meshing::detail::TetgenInput;
using medmesh::meshing::detail::TetgenOutput;

// Silences TetGen's printf on stdout during a call (its texts would reach the command's standard
// output; the caller's message carries the reason).
class StdoutMute {
 public:
  StdoutMute() {
    std::fflush(stdout);
    saved_ = ::dup(1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 1);
    if (null >= 0) ::close(null);
  }
  ~StdoutMute() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, 1);
      ::close(saved_);
    }
  }
  StdoutMute(const StdoutMute&) = delete;
  StdoutMute& operator=(const StdoutMute&) = delete;

 private:
  int saved_ = -1;
};

void run(const TetgenInput& s, TetgenOutput& r) {
  tetgenio in, out;
  in.firstnumber = 0;
  const std::size_t np = s.points.size() / 3, nt = s.triangles.size() / 3, nh = s.holes.size() / 3;
  in.numberofpoints = static_cast<int>(np);
  in.pointlist = new REAL[np * 3];
  for (std::size_t i = 0; i < np * 3; ++i) in.pointlist[i] = s.points[i];
  in.numberoffacets = static_cast<int>(nt);
  in.facetlist = new tetgenio::facet[nt];
  in.facetmarkerlist = new int[nt];
  for (std::size_t i = 0; i < nt; ++i) {
    tetgenio::facet& f = in.facetlist[i];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3]{s.triangles[3 * i], s.triangles[3 * i + 1], s.triangles[3 * i + 2]};
    in.facetmarkerlist[i] = 1;
  }
  if (nh > 0) {
    in.numberofholes = static_cast<int>(nh);
    in.holelist = new REAL[nh * 3];
    for (std::size_t i = 0; i < nh * 3; ++i) in.holelist[i] = s.holes[i];
  }
  // p: PLC; Y: keep the boundary (no Steiner point on it); z: numbers from 0; Q: quiet; q: quality.
  // The numbers are set as the parser would set them from "q<ratio>/<angle>a<volume>S<n>".
  tetgenbehavior b;
  char switches[] = "pYzQq";
  if (!b.parse_commandline(switches)) {
    r.code = -2;
    r.message = "TetGen rejected its switches";
    return;
  }
  b.minratio = s.radius_edge_ratio;
  b.mindihedral = s.min_dihedral;
  if (s.max_volume > 0) {
    b.fixedvolume = 1;
    b.maxvolume = s.max_volume;
  }
  b.steinerleft = s.steiner_left;
  {
    StdoutMute mute;
    tetrahedralize(&b, &in, &out);
  }
  // Piece 3 begins: copy out of tetgenio before it frees its arrays.
  if (out.numberofcorners != 4) {
    r.code = -2;
    r.message = "TetGen returned tets with " + std::to_string(out.numberofcorners) + " corners";
    return;
  }
  r.points.assign(out.pointlist, out.pointlist + 3 * static_cast<std::size_t>(out.numberofpoints));
  r.tets.assign(out.tetrahedronlist, out.tetrahedronlist + 4 * static_cast<std::size_t>(out.numberoftetrahedra));
}


void run_caught(const TetgenInput& s, TetgenOutput& r) {
  r = TetgenOutput{};
  try {
    run(s, r);
  } catch (int code) {
    r = TetgenOutput{};
    r.code = code > 0 ? code : -2;
  } catch (const std::bad_alloc&) {
    r = TetgenOutput{};
    r.code = -1;
  } catch (const std::exception& e) {
    r = TetgenOutput{};
    r.code = -2;
    r.message = e.what();
  } catch (...) {
    r = TetgenOutput{};
    r.code = -2;
    r.message = "unknown exception";
  }
}

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}
bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = ::read(fd, p, n);
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// Waits until `fd` has data or is closed (true), polling `cancel` every 20 ms (false once it is set).
bool wait_readable(int fd, const std::atomic<bool>& cancel) {
  for (;;) {
    if (cancel.load()) return false;
    pollfd p{fd, POLLIN, 0};
    const int k = ::poll(&p, 1, 20);
    if (k > 0) return true;
    if (k < 0 && errno != EINTR) return true;  // let the reads report it
  }
}

}  // namespace

// TetGen runs in a child process: on some failures (e.g. a self-intersecting boundary) TetGen 1.5
// frees its memory pools twice while unwinding and crashes; the child's crash is reported as a
// failure instead of taking the caller down. The result comes back through a pipe.
extern "C" __attribute__((visibility("default"))) void medmesh_tetgen_run(const TetgenInput& s, TetgenOutput& r) {
  r = TetgenOutput{};
  int fds[2];
  if (::pipe(fds) != 0) {
    run_caught(s, r);
    return;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    run_caught(s, r);
    return;
  }
  if (pid == 0) {
    ::close(fds[0]);
    TetgenOutput out;
    run_caught(s, out);
    const std::int64_t head[4] = {out.code, static_cast<std::int64_t>(out.message.size()),
                                  static_cast<std::int64_t>(out.points.size()), static_cast<std::int64_t>(out.tets.size())};
    bool ok = write_all(fds[1], head, sizeof head) && write_all(fds[1], out.message.data(), out.message.size()) &&
              write_all(fds[1], out.points.data(), out.points.size() * sizeof(double)) &&
              write_all(fds[1], out.tets.data(), out.tets.size() * sizeof(int));
    ::close(fds[1]);
    ::_exit(ok ? 0 : 1);
  }
  ::close(fds[1]);
  if (s.cancel && !wait_readable(fds[0], *s.cancel)) {
    ::kill(pid, SIGKILL);
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r = TetgenOutput{};
    r.code = -3;
    return;
  }
  std::int64_t head[4] = {0, 0, 0, 0};
  bool ok = read_all(fds[0], head, sizeof head) && head[1] >= 0 && head[2] >= 0 && head[3] >= 0;
  if (ok) {
    r.code = static_cast<int>(head[0]);
    r.message.resize(static_cast<std::size_t>(head[1]));
    r.points.resize(static_cast<std::size_t>(head[2]));
    r.tets.resize(static_cast<std::size_t>(head[3]));
    ok = read_all(fds[0], r.message.data(), r.message.size()) &&
         read_all(fds[0], r.points.data(), r.points.size() * sizeof(double)) &&
         read_all(fds[0], r.tets.data(), r.tets.size() * sizeof(int));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    // The child crashed: TetGen's crash paths are its failure paths (bad input), so code 3.
    r = TetgenOutput{};
    r.code = 3;
  }
}
