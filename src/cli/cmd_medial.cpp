// `medmesh medial FACE [-o out.json] [--svg out.svg] [--sample-step S] [--summary] [--face TAG] [--quiet]`
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/medial_json.hpp"
#include "io/medial_svg.hpp"
#include "medial/medial_axis_2d.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh::cli {
namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

struct MedialArgs {
  std::string input;
  std::string output;
  std::string svg;
  double sample_step = 0;
  bool summary = false;
  int face_tag = -1;
  bool quiet = false;
  CLI::Option* output_opt = nullptr;
  CLI::Option* svg_opt = nullptr;
  CLI::Option* step_opt = nullptr;
  CLI::Option* face_opt = nullptr;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void run_medial(const MedialArgs& a) {
  const auto start = clock_type::now();
  const bool has_output = a.output_opt->count() > 0;
  const bool has_svg = a.svg_opt->count() > 0;
  if (!a.summary && !has_output)
    throw UsageError("medial: give an output file with -o FILE, or --summary (or both)");
  if (a.step_opt->count() > 0 && !(a.sample_step > 0 && std::isfinite(a.sample_step)))
    throw UsageError("medial: --sample-step must be a positive number");
  if (has_output && a.output.empty()) throw UsageError("medial: -o needs a file name");
  if (has_svg && a.svg.empty()) throw UsageError("medial: --svg needs a file name");
  if (has_output) check_output_folder(a.output);
  if (has_svg) check_output_folder(a.svg);

  std::optional<int> tag;
  if (a.face_opt->count() > 0) tag = a.face_tag;
  FacePtr face = load_face(a.input, tag, a.quiet);
  const double t_read = seconds_since(start);

  MedialAxis2DOptions options;
  options.progress = progress_printer(a.quiet);
  MedialAxis2DStats stats;
  MedialObject mo = compute_medial_axis_2d(face, options, &stats);
  mo.validate();

  // Radius range: the minimum over primary edges (flaps run to 0 at convex corners; all edges if
  // there is no primary edge), the maximum over all edges.
  // In parallel (min and max do not depend on the order); no exception leaves the parallel loop.
  std::size_t primary = 0;
  for (const MedialEdge& e : mo.edges) primary += e.primary ? 1 : 0;
  double rmin = INFINITY, rmax = -INFINITY;
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1024) reduction(min : rmin) reduction(max : rmax)
  for (long long il = 0; il < static_cast<long long>(mo.edges.size()); ++il) {
    const std::size_t i = static_cast<std::size_t>(il);
    try {
      const MedialRef ref{EntityKind::Edge, static_cast<int>(i)};
      if (primary == 0 || mo.edges[i].primary) rmin = std::min(rmin, toolkit::min_radius(mo, ref).radius);
      rmax = std::max(rmax, toolkit::max_radius(mo, ref).radius);
    } catch (...) {
#pragma omp critical(medial_summary_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);

  nlohmann::json summary = {
      {"input", a.input},
      {"object_vertices", face->vertices.size()},
      {"object_edges", face->edges.size()},
      {"loops", face->loops.size()},
      {"medial_vertices", mo.vertices.size()},
      {"medial_edges", mo.edges.size()},
      {"primary_edges", primary},
      {"min_radius", number(rmin)},
      {"max_radius", number(rmax)},
      {"seconds",
       {{"read", t_read},
        {"sites", stats.seconds_sites},
        {"voronoi", stats.seconds_voronoi},
        {"extract", stats.seconds_extract},
        {"refine", stats.seconds_refine},
        {"write", 0.0},
        {"total", 0.0}}},
      {"voronoi_sites", stats.sites},
  };

  // Build every output before writing any, so that a failure leaves no file. "write" covers
  // building the documents; the summary is embedded in out.json, so the final copy of its bytes
  // to disk cannot be counted in it (and is not, in either copy, so that both are the same).
  const auto write_start = clock_type::now();
  std::string svg_text, json_text;
  if (has_svg) svg_text = medial_to_svg(mo, a.sample_step);
  const std::string placeholder = "@@medmesh-summary-placeholder@@";
  if (has_output) {
    MedialJsonOptions jo;
    jo.sample_step = a.sample_step;
    json_text = medial_to_json(mo, nlohmann::json(placeholder), jo);
  }
  summary["seconds"]["write"] = seconds_since(write_start);
  summary["seconds"]["total"] = seconds_since(start);
  if (has_output) {
    const std::string quoted = "\"" + placeholder + "\"";
    const auto at = json_text.find(quoted);
    if (at == std::string::npos) throw InternalError("medial: the summary slot is missing from the JSON document");
    json_text.replace(at, quoted.size(), summary.dump());
  }
  RunOutputs outputs;
  if (has_output) outputs.write(a.output, json_text);
  if (has_svg) outputs.write(a.svg, svg_text);
  if (a.summary) std::cout << summary.dump(2) << "\n";
  // The process ends next: leave the medial object (and the face it holds) to the system with the
  // rest of the memory instead of freeing their million blocks one by one (0.1 s at 100k
  // segments; clang's -disable-free does the same). Still reachable, so leak checkers stay quiet.
  static MedialObject* kept = nullptr;
  delete kept;
  kept = new MedialObject(std::move(mo));
}

}  // namespace

void register_medial(CLI::App& app) {
  auto args = std::make_shared<MedialArgs>();
  CLI::App* sub = app.add_subcommand("medial", "Compute the medial axis of a planar face and write it as JSON/SVG");
  sub->add_option("FACE", args->input, "Input face: a .json face file, or a CAD file (.step .stp .brep .igs .iges) with --face")
      ->required();
  args->output_opt = sub->add_option("-o,--output", args->output, "Write the medial object as JSON to this file");
  args->svg_opt = sub->add_option("--svg", args->svg, "Also write an SVG picture to this file");
  args->step_opt = sub->add_option("--sample-step", args->sample_step,
                                   "Largest distance between written samples of a medial edge (default: 1% of the face diagonal)");
  sub->add_flag("--summary", args->summary, "Print a JSON summary (sizes, radius range, timings) on stdout");
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_medial(*args); });
}

}  // namespace medmesh::cli
