// `medmesh subdivide FACE -o kernels.json [--svg kernels.svg] [--face TAG] [--quiet]`
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "medial/medial_axis_2d.hpp"
#include "subdivide/kernels_io.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::cli {
namespace {

struct SubdivideArgs {
  std::string input, output, svg;
  int face_tag = -1;
  bool quiet = false;
  std::string reflex = "normal";
  CLI::Option* svg_opt = nullptr;
  CLI::Option* face_opt = nullptr;
};

void run_subdivide(const SubdivideArgs& a) {
  if (a.output.empty()) throw UsageError("subdivide: -o needs a file name");
  const bool has_svg = a.svg_opt->count() > 0;
  if (has_svg && a.svg.empty()) throw UsageError("subdivide: --svg needs a file name");
  check_output_folder(a.output);
  if (has_svg) check_output_folder(a.svg);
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
  CLI::App* sub = app.add_subcommand("subdivide", "Cut a planar face into meshable kernels from its medial axis");
  sub->add_option("FACE", args->input, "Input face: a .json face file, or a CAD file with --face")->required();
  sub->add_option("-o,--output", args->output, "Write the kernels as JSON to this file")->required();
  args->svg_opt = sub->add_option("--svg", args->svg, "Also write an SVG picture of the kernels");
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_option("--reflex-cuts", args->reflex,
                  "Cuts at reflex corners: 'normal' (along the corner's edge normals, default) or 'bisector'")
      ->check(CLI::IsMember({"normal", "bisector"}));
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_subdivide(*args); });
}

}  // namespace medmesh::cli
