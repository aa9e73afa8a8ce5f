// `medmesh medial FACE [-o out.json] [--svg out.svg] [--vtu out.vtu] [--sample-step S] [--summary] [--face TAG] [--quiet]`
// `medmesh medial SOLID [-o out.json] [--vtu out.vtu] [--sample-step S] [--summary] [--feature-angle DEG] [--force] [--quiet]`
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <sstream>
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
#include "io/medial_vtu.hpp"
#include "medial/medial_axis_2d.hpp"
#include "toolkit/inspect.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh::cli {
namespace {

// The summary is known only once the document is written (its seconds include the writing), so
// the document carries a placeholder string where the summary goes.
constexpr const char* kSummaryPlaceholder = "@@medmesh-summary-placeholder@@";

void fill_summary_slot(std::string& json_text, const std::string& placeholder, const nlohmann::json& summary) {
  const std::string quoted = "\"" + placeholder + "\"";
  const auto at = json_text.find(quoted);
  if (at == std::string::npos) throw InternalError("medial: the summary slot is missing from the JSON document");
  json_text.replace(at, quoted.size(), summary.dump());
}

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) {
  return std::chrono::duration<double>(clock_type::now() - t).count();
}

struct MedialArgs {
  std::string input;
  std::string output;
  std::string svg;
  std::string vtu;
  double sample_step = 0;
  double feature_angle = 30;
  bool summary = false;
  int face_tag = -1;
  bool quiet = false;
  bool force = false;
  CLI::Option* output_opt = nullptr;
  CLI::Option* svg_opt = nullptr;
  CLI::Option* vtu_opt = nullptr;
  CLI::Option* angle_opt = nullptr;
  CLI::Option* step_opt = nullptr;
  CLI::Option* face_opt = nullptr;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The summary of one solid's medial surface: sizes, radius range, area, timings.
nlohmann::json solid_summary(const MedialObject& mo, const MedialSurfaceStats& st, double seconds) {
  std::size_t primary_faces = 0, primary_edges = 0;
  for (const MedialFace& f : mo.faces) primary_faces += f.primary;
  for (const MedialEdge& e : mo.edges) primary_edges += e.primary;
  // The radius range and area as `medmesh inspect` gives them (one rule: the minimum over the
  // primary faces, flaps at their thickest where there are none; the maximum over everything).
  const SolidInspectReport ir = inspect_solid(mo);
  const double rmin = ir.min_wall_thickness / 2, rmax = ir.max_thickness / 2, area = ir.medial_area;
  const Solid* s = mo.solid.get();
  return {{"solid", s ? s->id : -1},
          {"object_faces", s ? s->faces.size() : 0},
          {"object_edges", s ? s->edges.size() : 0},
          {"object_vertices", s ? s->vertices.size() : 0},
          {"volume", number(s ? s->volume : 0.0)},
          {"medial_vertices", mo.vertices.size()},
          {"medial_edges", mo.edges.size()},
          {"medial_faces", mo.faces.size()},
          {"primary_faces", primary_faces},
          {"flaps", mo.faces.size() - primary_faces},
          {"primary_edges", primary_edges},
          {"min_radius", number(rmin)},
          {"max_radius", number(rmax)},
          {"min_wall_thickness", number(2 * rmin)},
          {"medial_area", number(area)},
          {"boundary_samples", st.boundary_samples},
          {"seconds",
           {{"sampling", st.seconds_sampling},
            {"delaunay", st.seconds_delaunay},
            {"grouping", st.seconds_grouping},
            {"refinement", st.seconds_refinement},
            {"assembly", st.seconds_assembly},
            {"total", seconds}}}};
}

// Stamps the write and total seconds, puts the summary into out.json (when `json_text`, built with
// kSummaryPlaceholder) and writes every output given, each built before any is written (a failure
// leaves no file); then prints the summary with --summary.
void write_outputs(const MedialArgs& a, nlohmann::json& summary, std::string* json_text,
                   const std::vector<std::pair<std::string, const std::string*>>& others,
                   clock_type::time_point start, clock_type::time_point write_start) {
  summary["seconds"]["write"] = seconds_since(write_start);
  summary["seconds"]["total"] = seconds_since(start);
  if (json_text) fill_summary_slot(*json_text, kSummaryPlaceholder, summary);
  RunOutputs outputs;
  if (json_text) outputs.write(a.output, *json_text);
  for (const auto& [path, text] : others)
    if (text) outputs.write(path, *text);
  if (a.summary) std::cout << summary.dump(2) << "\n";
}

void run_medial_solid(const MedialArgs& a, clock_type::time_point start) {
  const bool has_output = a.output_opt->count() > 0;
  const bool has_vtu = a.vtu_opt->count() > 0;
  if (a.svg_opt->count() > 0)
    throw UsageError("medial: --svg draws planar faces; for a solid use --vtu FILE (" + a.input + " is a solid file)");
  SolidRunOptions ro;
  ro.feature_angle = a.feature_angle;
  ro.sample_step = a.sample_step;
  ro.quiet = a.quiet;
  ro.force = a.force;
  SolidRun run = run_solids(a.input, ro);

  std::vector<nlohmann::json> summaries;
  std::vector<const MedialObject*> mos;
  double medial_seconds = 0;
  std::size_t faces = 0, edges = 0, vertices = 0;
  for (std::size_t i = 0; i < run.medial.size(); ++i) {
    summaries.push_back(solid_summary(run.medial[i], run.stats[i], run.seconds_medial[i]));
    mos.push_back(&run.medial[i]);
    medial_seconds += run.seconds_medial[i];
    faces += run.medial[i].faces.size();
    edges += run.medial[i].edges.size();
    vertices += run.medial[i].vertices.size();
  }
  nlohmann::json summary = {{"input", a.input},
                            {"dimension", 3},
                            {"solids", run.medial.size()},
                            {"medial_vertices", vertices},
                            {"medial_edges", edges},
                            {"medial_faces", faces},
                            {"seconds", {{"read", run.seconds_read}, {"medial", medial_seconds}, {"write", 0.0}, {"total", 0.0}}}};
  if (run.medial.size() == 1) {  // one solid: its figures at the top level, as in 2D
    nlohmann::json one = summaries.front();
    one["seconds"]["read"] = run.seconds_read;
    one["seconds"]["medial"] = medial_seconds;
    one["seconds"]["write"] = 0.0;
    one["seconds"]["total"] = 0.0;
    one["input"] = a.input;
    one["dimension"] = 3;
    one["solids"] = 1;
    summary = std::move(one);
  } else {
    summary["per_solid"] = summaries;
  }

  // Every output is built before any is written (a failure leaves no file).
  const auto write_start = clock_type::now();
  const std::string placeholder = kSummaryPlaceholder;
  std::string json_text, vtu_text;
  if (has_output) {
    MedialJsonOptions jo;
    jo.sample_step = a.sample_step;
    json_text = run.medial.size() == 1 ? medial_to_json(run.medial.front(), nlohmann::json(placeholder), jo)
                                       : medial_solids_to_json(mos, summaries, nlohmann::json(placeholder), jo);
  }
  if (has_vtu) vtu_text = medial_to_vtu(mos);
  write_outputs(a, summary, has_output ? &json_text : nullptr, {{a.vtu, has_vtu ? &vtu_text : nullptr}}, start,
                write_start);
}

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
  const bool has_vtu = a.vtu_opt->count() > 0;
  if (has_vtu && a.vtu.empty()) throw UsageError("medial: --vtu needs a file name");
  if (a.angle_opt->count() > 0 && !(a.feature_angle > 0 && a.feature_angle < 180))
    throw UsageError("medial: --feature-angle must be between 0 and 180 degrees");
  if (has_output) check_output_path(a.output, a.input);
  if (has_svg) check_output_path(a.svg, a.input);
  if (has_vtu) check_output_path(a.vtu, a.input);
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(a.input, ec)) throw InputError("cannot read " + a.input + ": no such file");
  }
  if (is_solid_input(a.input, a.face_opt->count() > 0)) {
    run_medial_solid(a, start);
    return;
  }

  std::optional<int> tag;
  if (a.face_opt->count() > 0) tag = a.face_tag;
  FacePtr face = load_face(a.input, tag, a.quiet);
  const double t_read = seconds_since(start);

  MedialAxis2DOptions options;
  options.progress = progress_printer(a.quiet);
  MedialAxis2DStats stats;
  MedialObject mo = compute_medial_axis_2d(face, options, &stats);
  mo.validate();
  // The JSON and the SVG write a sample every --sample-step along each medial edge: a tiny step
  // would fill the memory (a 10 x 10 face at 1e-9: about 10^10 samples), so it is refused first.
  if ((has_output || has_svg) && a.step_opt->count() > 0 && !a.force) {
    double n = 0;
    for (std::size_t e = 0; e < mo.edges.size(); ++e) n += toolkit::edge_length(mo, static_cast<int>(e)) / a.sample_step + 1;
    if (n > kMaxEdgeSamples) {
      std::ostringstream m;
      m << a.input << ": --sample-step " << a.sample_step << " would write about " << count_text(n)
        << " medial edge samples (more than " << count_text(kMaxEdgeSamples) << "); use a larger step, or --force";
      throw InputError(m.str());
    }
  }

  // Radius range: the minimum over primary edges (flaps run to 0 at convex corners; with no primary
  // edge, each flap at its thickest, as `medmesh inspect` takes it), the maximum over all edges.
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
      if (primary == 0) rmin = std::min(rmin, toolkit::max_radius(mo, ref).radius);
      else if (mo.edges[i].primary) rmin = std::min(rmin, toolkit::min_radius(mo, ref).radius);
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
      {"arc_retries", stats.arc_retries},
  };

  // Build every output before writing any, so that a failure leaves no file. "write" covers
  // building the documents; the summary is embedded in out.json, so the final copy of its bytes
  // to disk cannot be counted in it (and is not, in either copy, so that both are the same).
  const auto write_start = clock_type::now();
  std::string svg_text, json_text, vtu_text;
  if (has_svg) svg_text = medial_to_svg(mo, a.sample_step);
  if (has_vtu) vtu_text = medial_to_vtu({&mo});
  const std::string placeholder = kSummaryPlaceholder;
  if (has_output) {
    MedialJsonOptions jo;
    jo.sample_step = a.sample_step;
    json_text = medial_to_json(mo, nlohmann::json(placeholder), jo);
  }
  write_outputs(a, summary, has_output ? &json_text : nullptr,
                {{a.svg, has_svg ? &svg_text : nullptr}, {a.vtu, has_vtu ? &vtu_text : nullptr}}, start, write_start);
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
  CLI::App* sub = app.add_subcommand(
      "medial",
      "Compute the medial axis of a planar face (JSON/SVG) or the medial surface of the solids of a file (JSON/VTU).\n"
      "A solid file is an STL, or a STEP/BREP/IGES file without --face. With several solids in one file, out.json is\n"
      "{\"format\", \"version\", \"dimension\": 3, \"solids\": [one document per solid: solid, object, medial, summary],\n"
      "\"summary\"} and the .vtu holds them all (cell data `solid`); with one solid, out.json has the 2D shape with 3D\n"
      "points and the medial and object `faces`.");
  sub->add_option("INPUT", args->input,
                  "Input: a .json face file; a CAD file (.step .stp .brep .igs .iges) with --face for one planar face; "
                  "a solid file (.stl, or a CAD file without --face)")
      ->required();
  args->output_opt = sub->add_option("-o,--output", args->output, "Write the medial object as JSON to this file");
  args->svg_opt = sub->add_option("--svg", args->svg, "Also write an SVG picture to this file (planar faces)");
  args->vtu_opt = sub->add_option("--vtu", args->vtu,
                                  "Also write a VTK .vtu file: medial faces as triangles, medial edges as lines, point "
                                  "data radius, cell data medial_face, medial_edge, primary, solid");
  args->step_opt = sub->add_option("--sample-step", args->sample_step,
                                   "Largest distance between written samples of a medial edge, and edge length of "
                                   "medial face triangles for a solid (default: 1% of the bounding-box diagonal)");
  args->angle_opt = sub->add_option("--feature-angle", args->feature_angle,
                                    "STL: triangles whose normals differ by less than this angle (degrees) belong to "
                                    "the same object face")
                        ->capture_default_str();
  sub->add_flag("--summary", args->summary, "Print a JSON summary (sizes, radius range, timings) on stdout");
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_flag("--force", args->force, kForceSamplesHelp);
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_medial(*args); });
}

}  // namespace medmesh::cli
