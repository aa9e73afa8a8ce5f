// `medmesh inspect FACE [--face TAG] [--top N] [--quiet]`: thickness report on stdout.
// `medmesh inspect SOLID [--top N] [--thin-ratio R] [--sample-step S] [--feature-angle DEG] [--force] [--quiet]`:
// minimum wall thickness and where, thin regions, constrictions, for every solid of the file.
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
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
  double thin_ratio = SolidInspectOptions{}.thin_ratio;
  double sample_step = 0;
  double feature_angle = 30;
  bool quiet = false;
  bool force = false;
  CLI::Option* face_opt = nullptr;
  CLI::Option* step_opt = nullptr;
  CLI::Option* angle_opt = nullptr;
  CLI::Option* thin_opt = nullptr;
};

void run_inspect(const InspectArgs& a) {
  if (a.top < 0) throw UsageError("inspect: --top must be 0 or more");
  if (a.step_opt->count() > 0 && !(a.sample_step > 0 && std::isfinite(a.sample_step)))
    throw UsageError("inspect: --sample-step must be a positive number");
  if (a.angle_opt->count() > 0 && !(a.feature_angle > 0 && a.feature_angle < 180))
    throw UsageError("inspect: --feature-angle must be between 0 and 180 degrees");
  if (a.thin_opt->count() > 0 && !(a.thin_ratio > 0 && std::isfinite(a.thin_ratio)))
    throw UsageError("inspect: --thin-ratio must be a positive number");
  {
    std::error_code ec;
    if (!std::filesystem::exists(a.input, ec)) throw InputError("cannot read " + a.input + ": no such file");
  }
  if (is_solid_input(a.input, a.face_opt->count() > 0)) {
    SolidRunOptions ro;
    ro.feature_angle = a.feature_angle;
    ro.sample_step = a.sample_step;
    ro.quiet = a.quiet;
    ro.force = a.force;
    SolidRun run = run_solids(a.input, ro);
    SolidInspectOptions so;
    so.top = a.top;
    so.thin_ratio = a.thin_ratio;
    std::string text;
    for (std::size_t i = 0; i < run.medial.size(); ++i) {
      if (i > 0) text += "\n";
      text += format_solid_inspect_report(inspect_solid(run.medial[i], so));
    }
    std::cout << text;
    return;
  }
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
  CLI::App* sub = app.add_subcommand(
      "inspect",
      "Report the thickness of a planar face from its medial axis, or of every solid of a file from its medial "
      "surface (minimum wall thickness and where, thin regions, constrictions)");
  sub->add_option("INPUT", args->input,
                  "Input: a .json face file, a CAD file with --face, or a solid file (.stl, or a CAD file without --face)")
      ->required();
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_option("--top", args->top, "How many entries to list per section (aspect ratios; thin regions, constrictions)")
      ->capture_default_str();
  args->thin_opt = sub->add_option("--thin-ratio", args->thin_ratio,
                                   "Solids: a medial face is a thin region when its max radius / longest extent is "
                                   "below this")
                       ->capture_default_str();
  args->step_opt = sub->add_option("--sample-step", args->sample_step,
                                   "Solids: edge length of the medial surface triangles (default: 1% of the diagonal)");
  args->angle_opt = sub->add_option("--feature-angle", args->feature_angle, "STL: feature angle of the object faces (degrees)")
                        ->capture_default_str();
  sub->add_flag("--force", args->force, kForceSamplesHelp);
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_inspect(*args); });
}

}  // namespace medmesh::cli
