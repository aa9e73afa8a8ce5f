// `medmesh subdivide FACE -o kernels.json [--svg kernels.svg] [--face TAG] [--quiet]`
// `medmesh subdivide SOLID -o kernels.step [--report report.json] [--thin-ratio R] [--sample-step S] [--force] [--quiet]`
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "medial/medial_axis_2d.hpp"
#include "subdivide/kernels_io.hpp"
#include "subdivide/medial_subdivision_2d.hpp"
#include "subdivide/occ_cuts.hpp"
#include "subdivide/solid_decomposition.hpp"

namespace medmesh::cli {
namespace {

struct SubdivideArgs {
  std::string input, output, svg;
  int face_tag = -1;
  bool quiet = false;
  std::string reflex = "normal";
  CLI::Option* svg_opt = nullptr;
  CLI::Option* face_opt = nullptr;
  // solids
  std::string report;
  double thin_ratio = subdivide::DecompositionOptions{}.thin_ratio;
  double sample_step = 0;
  bool force = false;
  CLI::Option* report_opt = nullptr;
  CLI::Option* thin_opt = nullptr;
  CLI::Option* step_opt = nullptr;
};

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// The kernels of each solid of the file, all in one STEP file of named solids, and the report.
void run_subdivide_solid(const SubdivideArgs& a) {
  if (a.svg_opt->count() > 0) throw UsageError("subdivide: --svg draws the kernels of a planar face, not of a solid");
  const std::string ext = lower_ext(a.output);
  if (ext != ".step" && ext != ".stp")
    throw UsageError("subdivide: the kernels of a solid are written as STEP: -o must end in .step or .stp");
  const bool has_report = a.report_opt->count() > 0;
  if (has_report && a.report.empty()) throw UsageError("subdivide: --report needs a file name");
  if (!(a.thin_ratio >= 0) || !std::isfinite(a.thin_ratio)) throw UsageError("subdivide: --thin-ratio must be >= 0");
  if (a.step_opt->count() > 0 && !(a.sample_step > 0 && std::isfinite(a.sample_step)))
    throw UsageError("subdivide: --sample-step must be a positive number");
  check_output_path(a.output, a.input);
  if (has_report) check_output_path(a.report, a.input);
  if (lower_ext(a.input) == ".stl")
    throw InputError(a.input + ": subdivide needs a CAD solid (STEP, BREP or IGES); an STL has no BREP to cut");
  SolidRunOptions ro;
  ro.sample_step = a.sample_step;
  ro.quiet = a.quiet;
  ro.force = a.force;
  SolidRun run = run_solids(a.input, ro);
  const std::size_t n = run.medial.size();
  subdivide::DecompositionOptions opt;
  opt.thin_ratio = a.thin_ratio;
  opt.sample_step = a.sample_step;
  // The solids one by one, each cut into its own kernels (several solids: each kernel's name
  // starts with its solid's volume tag, so that the names stay distinct in the one STEP file).
  struct Cleanup {
    std::vector<std::string> paths;
    ~Cleanup() {
      std::error_code ec;
      for (const auto& p : paths) std::filesystem::remove(p, ec);
    }
  } cleanup;
  std::vector<std::string> breps;
  std::vector<std::vector<std::pair<int, std::string>>> names;
  nlohmann::json solids = nlohmann::json::array();
  double hex_volume = 0, total = 0;
  int n_kernels = 0, n_sweeps = 0, n_cuts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const MedialObject& mo = run.medial[i];
    subdivide::DecompositionReport rep;
    subdivide::KernelModel km = subdivide::decompose_solid(*mo.solid, mo, opt, &rep);
    if (!km.brep_path.empty()) cleanup.paths.push_back(km.brep_path);
    const std::string prefix = n > 1 ? "solid " + std::to_string(km.solid_id) + " " : "";
    if (n > 1 && !a.quiet)
      print_progress("solid " + std::to_string(i + 1) + "/" + std::to_string(n) + " (volume " +
                     std::to_string(km.solid_id) + "): " + std::to_string(km.kernels.size()) +
                     (km.kernels.size() == 1 ? " kernel" : " kernels"));
    if (!rep.fallback_reason.empty() && !a.quiet)
      print_warning((n > 1 ? "solid " + std::to_string(km.solid_id) + ": " : std::string()) +
                    "one tet kernel: " + rep.fallback_reason);
    double s_hex = 0, s_total = 0;
    nlohmann::json kernels = nlohmann::json::array();
    std::vector<std::pair<int, std::string>> solid_names;
    for (const auto& k : km.kernels) {
      solid_names.push_back({k.volume, prefix + k.name});
      s_total += k.volume_value;
      if (k.scheme != subdivide::KernelScheme::Tet) s_hex += k.volume_value;
      n_sweeps += k.scheme == subdivide::KernelScheme::Sweep ? 1 : 0;
      kernels.push_back({{"name", prefix + k.name},   {"volume_tag", k.volume},          {"scheme", to_string(k.scheme)},
                         {"volume", k.volume_value}, {"medial_face", k.medial_face},    {"source_face", k.source_face},
                         {"target_face", k.target_face}});
    }
    breps.push_back(km.brep_path);
    names.push_back(std::move(solid_names));
    hex_volume += s_hex;
    total += s_total;
    n_kernels += static_cast<int>(km.kernels.size());
    n_cuts += rep.cuts_applied;
    nlohmann::json regions = nlohmann::json::array();
    int thin = 0;
    for (const auto& r : rep.regions) {
      regions.push_back(region_json(r));
      thin += r.thin ? 1 : 0;
    }
    solids.push_back({{"solid", km.solid_id},
                      {"solid_volume", km.solid_volume},
                      {"kernels", kernels},
                      {"kernel_volume_sum", s_total},
                      {"volume_error", rep.volume_error},
                      {"hex_share", s_total > 0 ? s_hex / s_total : 0.0},
                      {"whole_sweep", rep.whole_sweep},
                      {"candidate_medial_faces", rep.candidate_faces},
                      {"thin_regions", thin},
                      {"regions", regions},
                      {"cuts", {{"planned", rep.cuts_planned}, {"applied", rep.cuts_applied},
                                {"dropped", rep.cuts_dropped}, {"trimmed", rep.cuts_trimmed}, {"straight", rep.straight_cuts},
                                {"curved", rep.curved_cuts}, {"closed", rep.closed_cuts},
                                {"junction_caps", rep.junction_caps}, {"merged", rep.merged_cuts},
                                {"snapped", rep.snapped_cuts}}},
                      {"fallback_reason", rep.fallback_reason},
                      {"notes", rep.notes},
                      {"seconds", {{"medial", run.seconds_medial[i]}, {"decomposition", rep.seconds}}}});
  }
  const std::string step = subdivide::named_step_text(breps, names);
  // One solid: its fields at the top (as before several solids were taken); several: `solids`,
  // one such object each, and the totals.
  nlohmann::json j;
  if (n == 1) {
    j = solids.front();
  } else {
    j = {{"solids", solids}, {"kernel_volume_sum", total}, {"hex_share", total > 0 ? hex_volume / total : 0.0}};
    j["seconds"] = nlohmann::json::object();
  }
  j["input"] = a.input;
  j["thin_ratio"] = a.thin_ratio;
  j["seconds"]["read"] = run.seconds_read;
  RunOutputs outputs;
  outputs.write(a.output, step);
  if (has_report) outputs.write(a.report, j.dump(1));
  if (!a.quiet) {
    char share[32];
    std::snprintf(share, sizeof share, "%.1f%%", total > 0 ? 100 * hex_volume / total : 0.0);
    print_progress(std::to_string(n_kernels) + " kernels (" + std::to_string(n_sweeps) + " sweep)" +
                   (n > 1 ? " in " + std::to_string(n) + " solids" : std::string()) + ", " + std::to_string(n_cuts) +
                   " cuts, hex share " + share + " of the volume; wrote " + a.output +
                   (has_report ? " and " + a.report : std::string()));
  }
}

void run_subdivide(const SubdivideArgs& a) {
  if (a.output.empty()) throw UsageError("subdivide: -o needs a file name");
  if (is_solid_input(a.input, a.face_opt->count() > 0)) return run_subdivide_solid(a);
  if (a.report_opt->count() > 0 || a.thin_opt->count() > 0)
    throw UsageError("subdivide: --report and --thin-ratio are for solids; " + a.input + " is read as a face");
  if (a.output.empty()) throw UsageError("subdivide: -o needs a file name");
  const bool has_svg = a.svg_opt->count() > 0;
  if (has_svg && a.svg.empty()) throw UsageError("subdivide: --svg needs a file name");
  check_output_path(a.output, a.input);
  if (has_svg) check_output_path(a.svg, a.input);
  std::optional<int> tag;
  if (a.face_opt->count() > 0) tag = a.face_tag;
  FacePtr face = load_face(a.input, tag, a.quiet);
  MedialAxis2DOptions mopt;
  mopt.progress = progress_printer(a.quiet);
  MedialObject mo = compute_medial_axis_2d(face, mopt);
  subdivide::MedialSubdivision2DStats st;
  subdivide::MedialSubdivision2DOptions so;
  so.reflex_normal_cuts = a.reflex == "normal";
  subdivide::Subdivision2D sd = subdivide::subdivide_face(mo, so, &st);
  nlohmann::json j = subdivide::kernels_to_json(sd);
  j["input"] = a.input;
  j["cuts"] = {{"branch", st.branch_cuts},     {"reflex", st.reflex_cuts},   {"constriction", st.constriction_cuts},
               {"end", st.end_cuts},           {"turning", st.turning_cuts}, {"repair", st.repair_cuts},
               {"cores", st.cores}};
  std::string svg_text = has_svg ? subdivide::kernels_to_svg(sd) : std::string();
  RunOutputs outputs;
  outputs.write(a.output, j.dump(1));
  if (has_svg) outputs.write(a.svg, svg_text);
  if (!a.quiet)
    print_progress(std::to_string(sd.kernels.size()) + " kernels, " + std::to_string(sd.num_cuts()) +
                   " cuts; wrote " + a.output + (has_svg ? " and " + a.svg : std::string()));
}

}  // namespace

void register_subdivide(CLI::App& app) {
  auto args = std::make_shared<SubdivideArgs>();
  CLI::App* sub = app.add_subcommand(
      "subdivide",
      "Cut a planar face (medial axis) or a solid (medial surface: thin extruded regions isolated) into meshable kernels");
  sub->add_option("INPUT", args->input,
                  "A .json face file or a CAD file with --face (face); a STEP/BREP/IGES file without --face (solid)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "Write the kernels: JSON for a face; STEP for a solid (one named solid per kernel: "
                  "'kernel N (sweep|mapped|tet)')")
      ->required();
  args->report_opt = sub->add_option("--report", args->report,
                                     "Solids: write a JSON report (kernels, schemes, volumes, hex share, regions, cuts)");
  args->thin_opt = sub->add_option("--thin-ratio", args->thin_ratio,
                                   "Solids: an extruded region is thin when its medial face's radius / sqrt(area) is "
                                   "below this (0 = every extruded region; default 0.25)");
  args->step_opt = sub->add_option("--sample-step", args->sample_step,
                                   "Solids: medial surface sample step (default: 1% of the bounding-box diagonal)");
  sub->add_flag("--force", args->force, kForceSamplesHelp);
  args->svg_opt = sub->add_option("--svg", args->svg, "Also write an SVG picture of the kernels");
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_option("--reflex-cuts", args->reflex,
                  "Cuts at reflex corners: 'normal' (along the corner's edge normals, default) or 'bisector'")
      ->check(CLI::IsMember({"normal", "bisector"}));
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_subdivide(*args); });
}

nlohmann::json region_json(const subdivide::ExtrudedRegion& r) {
  return {{"medial_faces", r.medial_faces}, {"faces", {r.face_a, r.face_b}}, {"aspect_ratio", r.aspect_ratio},
          {"taper", r.taper},           {"thickness", r.thickness},         {"thin", r.thin},
          {"planar_parallel", r.planar_parallel}, {"coaxial", r.coaxial}, {"junction_edges", r.junction_edges},
          {"end_edges", r.end_edges},   {"cuts", r.cuts},                   {"note", r.note}};
}

}  // namespace medmesh::cli
