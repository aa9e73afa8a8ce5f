// The `medmesh` command: parse, call, report, exit code. The only code of medmesh that prints or
// exits. Exit codes: 0 ok, 1 internal failure, 2 usage, 3 bad input; an error is one line on
// stderr, "medmesh: error: <message>" (or "medmesh: internal error: <message>").
#include <CLI/CLI.hpp>

#include <csignal>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "core/process_heap.hpp"
#include "core/temp_files.hpp"
#include "io/atomic_file.hpp"
#include "io/cad_face.hpp"
#include "io/face_json.hpp"
#include "meshing/mesh.hpp"
#include "subdivide/subdivide.hpp"

namespace medmesh::cli {
namespace {

// One line: newlines and tabs become spaces, surrounding blanks are dropped.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  const auto b = s.find_first_not_of(' ');
  const auto e = s.find_last_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

void print_line(const std::string& prefix, const std::string& message) {
  std::cerr << ("medmesh: " + prefix + one_line(message) + "\n") << std::flush;
}

}  // namespace

void print_warning(const std::string& message) { print_line("warning: ", message); }

void print_progress(const std::string& message) { print_line("", message); }

void RunOutputs::write(const std::string& path, const std::string& text) {
  write_with(path, [&] { write_file_atomic(path, text); });
}

void RunOutputs::write_with(const std::string& path, const std::function<void()>& writer) {
  try {
    writer();
    written_.push_back(path);
  } catch (...) {
    std::error_code ec;
    for (const auto& w : written_) std::filesystem::remove(w, ec);
    written_.clear();
    throw;
  }
}

void check_output_path(const std::string& path, const std::string& input) {
  namespace fs = std::filesystem;
  fs::path folder = fs::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw InputError("cannot write " + path + ": folder " + folder.string() + " does not exist");
  if (fs::exists(path, ec) && fs::equivalent(path, input, ec))
    throw InputError("cannot write " + path + ": it is the input file (write the output to another file)");
}

FacePtr load_face(const std::string& path, std::optional<int> face_tag, bool quiet) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("cannot read " + path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError("cannot read " + path + ": it is a folder");
  if (is_cad_file(path)) {
    if (!face_tag) {
      std::vector<int> tags = planar_face_tags(path);
      std::ostringstream m;
      m << path << " is a CAD file: choose a planar face with --face TAG";
      if (tags.empty()) {
        m << " (it has no planar faces)";
      } else {
        m << " (planar faces: " << tag_list(tags) << ")";
      }
      throw InputError(m.str());
    }
    return std::make_shared<const Face>(read_cad_face(path, *face_tag));
  }
  if (face_tag && !quiet) print_warning("--face is ignored for a JSON face (" + path + ")");
  std::vector<std::string> warnings;
  Face face = read_face_json(path, &warnings);
  if (!quiet)
    for (const std::string& w : warnings) print_warning(w);
  return std::make_shared<const Face>(std::move(face));
}

std::function<void(const std::string&, double)> progress_printer(bool quiet) {
  if (quiet) return {};
  using clock = std::chrono::steady_clock;
  struct State {
    std::mutex mutex;
    std::string stage;
    clock::time_point start;
    bool printed = false;
  };
  auto state = std::make_shared<State>();
  return [state](const std::string& stage, double fraction) {
    std::lock_guard<std::mutex> lock(state->mutex);
    const auto now = clock::now();
    const double elapsed = std::chrono::duration<double>(now - state->start).count();
    if (stage != state->stage) {
      // A stage that ran over a second without a report in between: mention it as it ends.
      if (!state->stage.empty() && !state->printed && elapsed > 1.0) {
        std::ostringstream m;
        m.precision(3);
        m << state->stage << " ... " << elapsed << " s";
        print_line("", m.str());
      }
      state->stage = stage;
      state->start = now;
      state->printed = false;
      return;
    }
    if (!state->printed && elapsed > 1.0) {
      std::ostringstream m;
      m << stage << " ...";
      if (fraction > 0 && fraction < 1) m << " " << static_cast<int>(fraction * 100) << "%";
      print_line("", m.str());
      state->printed = true;
    }
  };
}

}  // namespace medmesh::cli

namespace {

// Ctrl-C, a scheduler's SIGTERM, a closed terminal: the temporary files go, then the signal ends
// the process as it would have (its exit status says so).
extern "C" void remove_temp_files_and_die(int sig) {
  medmesh::remove_temp_files_now();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void remove_temp_files_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = remove_temp_files_and_die;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal the caller chose to ignore (nohup, a shell's background job) stays ignored.
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace medmesh;
  // A run allocates a few hundred MB in steps and exits: freed memory stays in the heap, in huge
  // pages where the kernel offers them (core/process_heap.hpp).
  configure_process_heap();
  remove_temp_files_on_signals();
  CLI::App app{"medmesh: medial objects of planar faces and solids, and the reports and meshes built on them", "medmesh"};
  app.set_version_flag("--version", std::string("medmesh 0.1.0 (layers: core, ") +
                                        std::string(subdivide::layer_name()) + ", " +
                                        std::string(meshing::layer_name()) + ")");
  app.require_subcommand(1);
  app.fallthrough(false);
  cli::register_medial(app);
  cli::register_inspect(app);
  cli::register_subdivide(app);
  cli::register_quad(app);
  cli::register_mesh(app);

  auto error = [](int code, const std::string& prefix, const std::string& message) {
    cli::print_line(prefix, message);
    return code;
  };
  try {
    app.parse(argc, argv);  // the chosen subcommand runs in its callback
    std::cout.flush();
    if (!std::cout) return error(1, "internal error: ", "cannot write to standard output");
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: printed on stdout
    const auto chosen = app.get_subcommands();
    if (chosen.empty() && argc > 1 && argv[1][0] != '-') {  // `medmesh frobnicate`
      std::string names;
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      return error(2, "error: ", "unknown command '" + std::string(argv[1]) + "' (commands: " + names + ")");
    }
    const std::string help = chosen.empty() ? "medmesh --help" : "medmesh " + chosen.front()->get_name() + " --help";
    return error(2, "error: ", std::string(e.what()) + " (see " + help + ")");
  } catch (const UsageError& e) {
    return error(2, "error: ", e.what());
  } catch (const InputError& e) {
    return error(3, "error: ", e.what());
  } catch (const std::exception& e) {  // InternalError, InvalidArgument (our misuse), bad_alloc...
    return error(1, "internal error: ", e.what());
  } catch (...) {
    return error(1, "internal error: ", "unknown exception");
  }
}
