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

std::vector<ChildResult> run_in_children(int count, const std::function<std::string(int)>& work, double timeout_seconds,
                                         const std::function<bool(int, const std::string&)>& finished) {
  const std::size_t n = static_cast<std::size_t>(std::max(1, count));
  std::vector<ChildResult> out(n);
  std::vector<int> fd(n, -1);
  std::vector<pid_t> pid(n, -1);
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  for (std::size_t k = 0; k < n; ++k) {
    int fds[2];
    if (::pipe(fds) != 0) {
      out[k].why = "cannot create a pipe";
      continue;
    }
    const pid_t p = ::fork();
    if (p < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      out[k].why = "cannot fork";
      continue;
    }
    if (p == 0) {  // child
      ::close(fds[0]);
      for (std::size_t j = 0; j < k; ++j)  // the earlier children's pipes: not ours to hold open
        if (fd[j] >= 0) ::close(fd[j]);
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
      int status = 0;
      try {
        const std::string bytes = work(static_cast<int>(k));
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
    fd[k] = fds[0];
    pid[k] = p;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  std::vector<char> open(n, 0);
  for (std::size_t k = 0; k < n; ++k) open[k] = fd[k] >= 0;
  char buf[1 << 16];
  bool timed_out = false, stop = false;
  while (!stop && std::count(open.begin(), open.end(), 1) > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    std::vector<pollfd> p;
    std::vector<std::size_t> who;
    for (std::size_t k = 0; k < n; ++k)
      if (open[k]) p.push_back({fd[k], POLLIN, 0}), who.push_back(k);
    const int r = ::poll(p.data(), p.size(), static_cast<int>(std::min<long long>(left, 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!(p[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const std::size_t k = who[i];
      const ssize_t got = ::read(fd[k], buf, sizeof buf);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        open[k] = 0;  // EOF: the child is done
        if (finished && finished(static_cast<int>(k), out[k].bytes)) stop = true;
        continue;
      }
      out[k].bytes.append(buf, static_cast<std::size_t>(got));
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (fd[k] < 0) continue;
    ::close(fd[k]);
    if (open[k]) {
      out[k].timed_out = timed_out;
      out[k].stopped = stop && !timed_out;
      ::kill(pid[k], SIGKILL);
    }
    int status = 0;
    while (::waitpid(pid[k], &status, 0) < 0 && errno == EINTR) {
    }
    if (out[k].timed_out)
      out[k].why = "did not finish in " + std::to_string(static_cast<int>(timeout_seconds)) + " s";
    else if (out[k].stopped)
      out[k].why = "was stopped";
    else if (open[k])
      out[k].why = "failed";  // its pipe could not be read
    else if (WIFSIGNALED(status))
      out[k].why = "crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
    else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      out[k].why = "failed";
    else
      out[k].ok = true;
    if (!out[k].ok) out[k].bytes.clear();
  }
  return out;
}

ChildResult run_in_child(const std::function<std::string()>& work, double timeout_seconds) {
  return run_in_children(1, [&](int) { return work(); }, timeout_seconds).front();
}

}  // namespace medmesh
