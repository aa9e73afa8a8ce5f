// The fixture of the end-to-end tests: runs the built `medmesh` (or another program) in a fresh
// folder per test, capturing exit code, stdout and stderr.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace medmesh::testing::cli {

namespace fs = std::filesystem;
using nlohmann::json;

inline const std::string kExe = MEDMESH_EXE;
inline const fs::path kSamples = fs::path(MEDMESH_SOURCE_DIR) / "samples";
inline const char* kPython = "/usr/bin/python3";

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  if (!s.empty() && s.back() != '\n') ++n;
  return n;
}

struct Result {
  int code = -1;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("medmesh-cli-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Runs an arbitrary program with arguments (already quoted), capturing stdout and stderr.
  Result run_program(const std::string& program, const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = quote(program) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  Result run(const std::string& args) { return run_program(kExe, args); }

  fs::path path(const std::string& name) const { return dir_ / "work" / name; }
  // A STEP file `name` in the test's folder made by the Gmsh Python statements `shapes` (OCC);
  // empty path if that is not possible here.
  fs::path step(const std::string& name, const std::string& shapes) {
    const fs::path p = dir_ / name, script = dir_ / (name + ".py");
    spit(script, "import sys, gmsh\n"
                 "gmsh.initialize(['', '-v', '0'])\n"
                 "gmsh.model.add('m')\n" +
                     shapes +
                     "gmsh.model.occ.synchronize()\n"
                     "gmsh.write(sys.argv[1])\n"
                     "gmsh.finalize()\n");
    Result py = run_program(kPython, quote(script.string()) + " " + quote(p.string()));
    if (py.code != 0 || !fs::exists(p)) return {};
    return p;
  }
  // The volumes of a STEP file read back by Gmsh's Python API: (volume, name) each, in its order.
  std::vector<std::pair<double, std::string>> step_volumes(const fs::path& file) {
    const fs::path script = dir_ / "names.py";
    spit(script, "import sys, gmsh\n"
                 "gmsh.initialize(['', '-v', '0'])\n"
                 "gmsh.model.occ.importShapes(sys.argv[1])\n"
                 "gmsh.model.occ.synchronize()\n"
                 "for d, t in gmsh.model.getEntities(3):\n"
                 "    print('%.12g|%s' % (gmsh.model.occ.getMass(3, t), gmsh.model.getEntityName(3, t)))\n"
                 "gmsh.finalize()\n");
    Result py = run_program(kPython, quote(script.string()) + " " + quote(file.string()));
    EXPECT_EQ(py.code, 0) << py.err;
    std::vector<std::pair<double, std::string>> out;
    std::istringstream lines(py.out);
    std::string line;
    while (std::getline(lines, line)) {
      const auto bar = line.find('|');
      EXPECT_NE(bar, std::string::npos) << line;
      if (bar == std::string::npos) continue;
      out.push_back({std::stod(line.substr(0, bar)), line.substr(bar + 1)});
    }
    return out;
  }
  std::vector<std::string> work_files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "work")) names.push_back(e.path().filename().string());
    return names;
  }
  static std::string sample(const std::string& name) { return (kSamples / name).string(); }

  fs::path dir_;
};

inline void expect_one_error_line(const Result& r) {
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("medmesh: error: ", 0), 0u) << r.err;
}

}  // namespace medmesh::testing::cli
