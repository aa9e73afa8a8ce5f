// core/temp_files: the process's temporary folder and watched files, and their removal (the
// command's signal handler calls remove_temp_files_now()).
#include "core/temp_files.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "core/errors.hpp"

namespace {

namespace fs = std::filesystem;
using namespace medmesh;

void touch(const std::string& path) { std::ofstream(path) << "x"; }

TEST(TempFiles, PathsAreInOneFolderOfThisProcess) {
  const fs::path a = temp_file_path("a.brep"), b = temp_file_path("b.brep");
  EXPECT_EQ(a.parent_path(), b.parent_path());
  EXPECT_TRUE(fs::is_directory(a.parent_path()));
  EXPECT_EQ(a.parent_path().parent_path(), fs::temp_directory_path());
  EXPECT_EQ(a.parent_path().filename().string().rfind("medmesh-" + std::to_string(::getpid()) + "-", 0), 0u);
  EXPECT_EQ(a.filename(), "a.brep");
  EXPECT_THROW(temp_file_path("sub/a.brep"), InvalidArgument);
  EXPECT_THROW(temp_file_path(""), InvalidArgument);
}

TEST(TempFiles, RemovalTakesTheFolderAndTheWatchedFilesOnly) {
  const std::string inside = temp_file_path("kernels.brep");
  touch(inside);
  const fs::path folder = fs::path(inside).parent_path();
  const fs::path outside = fs::temp_directory_path() / ("medmesh-temp-files-test-" + std::to_string(::getpid()));
  fs::create_directories(outside);
  const std::string watched = (outside / "out.msh.tmp").string(), unwatched = (outside / "out.msh").string(),
                    released = (outside / "done.tmp").string();
  touch(watched), touch(unwatched), touch(released);
  { TempFileWatch gone(released); }  // no longer watched
  {
    TempFileWatch w(watched);
    remove_temp_files_now();
  }
  EXPECT_FALSE(fs::exists(inside));
  EXPECT_FALSE(fs::exists(folder));
  EXPECT_FALSE(fs::exists(watched));
  EXPECT_TRUE(fs::exists(unwatched));
  EXPECT_TRUE(fs::exists(released));
  fs::remove_all(outside);
  // The next path makes a folder again.
  const fs::path again = temp_file_path("again.brep");
  EXPECT_TRUE(fs::is_directory(again.parent_path()));
}

TEST(TempFiles, AForkedChildLeavesItsParentsFilesAlone) {
  const std::string inside = temp_file_path("parent.brep");
  touch(inside);
  const pid_t p = ::fork();
  ASSERT_GE(p, 0);
  if (p == 0) {
    remove_temp_files_now();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(p, &status, 0), p);
  EXPECT_TRUE(fs::exists(inside));
}

// What the command's handler does on SIGTERM: in a child that made the folder itself (as the
// command does), the signal removes it, and the child still dies of the signal.
TEST(TempFiles, ASignalHandlerRemovesTheFolderOfItsProcess) {
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t p = ::fork();
  ASSERT_GE(p, 0);
  if (p == 0) {
    ::close(pipe_fd[0]);
    struct sigaction sa {};
    sa.sa_handler = [](int sig) {
      remove_temp_files_now();
      std::signal(sig, SIG_DFL);
      std::raise(sig);
    };
    sigaction(SIGTERM, &sa, nullptr);
    // A folder of the child's own (another process than the one whose folder the parent has).
    const std::string path = temp_file_path("child.brep");
    touch(path);
    const std::string folder = fs::path(path).parent_path().string() + "\n";
    if (::write(pipe_fd[1], folder.data(), folder.size()) < 0) ::_exit(2);
    ::close(pipe_fd[1]);
    for (;;) ::pause();
  }
  ::close(pipe_fd[1]);
  std::string folder;
  char c;
  while (::read(pipe_fd[0], &c, 1) == 1 && c != '\n') folder += c;
  ::close(pipe_fd[0]);
  ASSERT_FALSE(folder.empty());
  EXPECT_TRUE(fs::exists(fs::path(folder) / "child.brep"));
  ::kill(p, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(p, &status, 0), p);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(fs::exists(folder));
}

}  // namespace
