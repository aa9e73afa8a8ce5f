// `medmesh inspect FACE [--face TAG] [--top N] [--quiet]`: thickness report on stdout.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "medial/medial_axis_2d.hpp"
#include "toolkit/inspect.hpp"

namespace medmesh::cli {
namespace {

struct InspectArgs {
  std::string input;
  int face_tag = -1;
  int top = InspectOptions{}.top_aspect;
  bool quiet = false;
  CLI::Option* face_opt = nullptr;
};

void run_inspect(const InspectArgs& a) {
  if (a.top < 0) throw UsageError("inspect: --top must be 0 or more");
  std::optional<int> tag;
  if (a.face_opt->count() > 0) tag = a.face_tag;
  FacePtr face = load_face(a.input, tag, a.quiet);
  MedialAxis2DOptions options;
  options.progress = progress_printer(a.quiet);
  MedialObject mo = compute_medial_axis_2d(face, options);
  mo.validate();
  InspectOptions io;
  io.top_aspect = a.top;
  std::cout << format_inspect_report(inspect(mo, io), mo);
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* sub = app.add_subcommand("inspect", "Report the thickness of a planar face from its medial axis");
  sub->add_option("FACE", args->input, "Input face: a .json face file, or a CAD file with --face")->required();
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_option("--top", args->top, "How many medial edges of highest aspect ratio to list")
      ->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_inspect(*args); });
}

}  // namespace medmesh::cli
