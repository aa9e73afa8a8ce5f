// Running a step that may crash or hang (Gmsh's surface mesher: segmentation faults in its curvature
// sizing on some STEP faces, aborts from exceptions inside its OpenMP regions, loops) in a forked
// child process, so that a bad file cannot take the program down: the child does the work and sends
// its result back through a pipe; the parent waits at most a timeout.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace medmesh {

struct ChildResult {
  bool ok = false;          ///< the child exited normally with its whole result sent
  bool timed_out = false;   ///< killed at the timeout
  bool stopped = false;     ///< killed because another child's result made this one's unneeded
  std::string bytes;        ///< what the child sent (valid when ok)
  std::string why;          ///< when not ok, without a subject: "crashed (signal 11)", "did not finish in 120 s", "failed"
};

/// Forks; the child runs `work` with stdout and stderr sent to /dev/null, writes the bytes it returns
/// to the pipe and leaves with _exit (no destructors, no atexit handlers); an exception from `work`
/// makes it fail. The parent collects the bytes for at most `timeout_seconds`, then kills the child.
ChildResult run_in_child(const std::function<std::string()>& work, double timeout_seconds);

/// The same with `count` children at once (at least one), child k running work(k): for work split
/// across processes (each its own copy of the parent's memory; they share only what the parent
/// mapped as shared before). Their results in child order; at the timeout every child still
/// running is killed and marked timed out. `finished(k, bytes)`, if given, is called as soon as
/// child k has sent all its bytes; if it returns true, the children still running are killed and
/// marked stopped.
std::vector<ChildResult> run_in_children(int count, const std::function<std::string(int)>& work, double timeout_seconds,
                                         const std::function<bool(int, const std::string&)>& finished = {});

}  // namespace medmesh
