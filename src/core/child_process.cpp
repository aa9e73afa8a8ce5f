#include "core/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace medmesh {

ChildResult run_in_child(const std::function<std::string()>& work, double timeout_seconds) {
  ChildResult out;
  int fds[2];
  if (::pipe(fds) != 0) {
    out.why = "cannot create a pipe";
    return out;
  }
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    out.why = "cannot fork";
    return out;
  }
  if (pid == 0) {  // child
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
    int status = 0;
    try {
      const std::string bytes = work();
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
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  char buf[1 << 16];
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      out.timed_out = true;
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
    out.bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (out.timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (out.timed_out)
    out.why = "did not finish in " + std::to_string(static_cast<int>(timeout_seconds)) + " s";
  else if (WIFSIGNALED(status))
    out.why = "crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
  else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    out.why = "failed";
  else
    out.ok = true;
  if (!out.ok) out.bytes.clear();
  return out;
}

}  // namespace medmesh
