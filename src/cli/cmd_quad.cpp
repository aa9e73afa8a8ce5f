// `medmesh quad FACE --size H -o out.msh|out.vtu|out.inp [--svg mesh.svg] [--report report.json]
//  [--msh-version 4.1|2.2] [--grading] [--force] [--face TAG] [--quiet]`
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "medial/medial_axis_2d.hpp"
#include "meshing/mesh_svg.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quad_mesher_2d.hpp"
#include "meshing/quality.hpp"
#include "meshing/size_field.hpp"
#include "subdivide/medial_subdivision_2d.hpp"

namespace medmesh::cli {
namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

struct QuadArgs {
  std::string input, output, svg, report;
  double size = 0;
  double msh_version = 4.1;
  bool grading = false, force = false, quiet = false;
  int face_tag = -1;
  CLI::Option* svg_opt = nullptr;
  CLI::Option* report_opt = nullptr;
  CLI::Option* face_opt = nullptr;
};

constexpr double kMaxElements = 20e6;

void run_quad(const QuadArgs& a) {
  const auto start = clock_type::now();
  if (!(a.size > 0) || !std::isfinite(a.size))
    throw InputError("quad: --size must be a positive number (got " + std::to_string(a.size) + ")");
  if (a.msh_version != 4.1 && a.msh_version != 2.2) throw UsageError("quad: --msh-version must be 4.1 or 2.2");
  const std::string ext = std::filesystem::path(a.output).extension().string();
  if (ext != ".msh" && ext != ".vtu" && ext != ".inp")
    throw UsageError("quad: the output file must end in .msh, .vtu or .inp (got '" + a.output + "')");
  const bool has_svg = a.svg_opt->count() > 0, has_report = a.report_opt->count() > 0;
  check_output_path(a.output, a.input);
  if (has_svg) check_output_path(a.svg, a.input);
  if (has_report) check_output_path(a.report, a.input);

  std::optional<int> tag;
  if (a.face_opt->count() > 0) tag = a.face_tag;
  FacePtr face = load_face(a.input, tag, a.quiet);
  const double estimate = meshing::estimate_quads(face->area(), a.size);
  if (estimate > kMaxElements && !a.force) {
    std::ostringstream m;
    m << "quad: --size " << a.size << " would give about " << static_cast<long long>(estimate)
      << " elements (more than 20 million); use a larger size, or --force";
    throw InputError(m.str());
  }
  const double t_read = seconds_since(start);

  auto t = clock_type::now();
  MedialAxis2DOptions mopt;
  mopt.progress = progress_printer(a.quiet);
  MedialObject mo = compute_medial_axis_2d(face, mopt);
  const double t_medial = seconds_since(t);

  // Subdivide and mesh. If the kernels admit no interval assignment (a ring of mapped kernels
  // around a hole with a step in it), subdivide again with one bisecting cut per reflex corner and retry.
  subdivide::MedialSubdivision2DOptions sopt;
  subdivide::MedialSubdivision2DStats sst;
  subdivide::Subdivision2D sd;
  meshing::QuadMeshOptions qopt;
  qopt.size = a.size;
  if (a.grading) qopt.size_at = meshing::medial_size_field(mo, {a.size, 4.0, 0.1});
  meshing::QuadMeshStats qst;
  meshing::Mesh mesh;
  double t_subdivide = 0, t_mesh = 0;
  for (int attempt = 0;; ++attempt) {
    t = clock_type::now();
    sd = subdivide::subdivide_face(mo, sopt, &sst);
    t_subdivide += seconds_since(t);
    if (!a.quiet && t_medial + t_subdivide > 1.0)
      print_progress("subdivided into " + std::to_string(sd.kernels.size()) + " kernels");
    t = clock_type::now();
    try {
      qst = {};
      mesh = meshing::mesh_quads(sd, qopt, &qst);
      t_mesh += seconds_since(t);
      break;
    } catch (const IntervalInfeasible& e) {
      t_mesh += seconds_since(t);
      if (attempt > 0) throw InternalError(e.what());
      if (!a.quiet) print_warning(std::string(e.what()) + "; subdividing again with one bisecting cut per reflex corner");
      sopt.reflex_normal_cuts = false;
    }
  }

  t = clock_type::now();
  meshing::QualityReport q = meshing::quality_report(mesh);
  if (q.non_positive > 0 || !q.conformity.conforming())
    throw InternalError("quad: the mesh of " + a.input + " has " + std::to_string(q.non_positive) +
                        " inverted or degenerate elements or is not conformal");
  const double t_quality = seconds_since(t);

  t = clock_type::now();
  meshing::MeshWriteOptions wo;
  wo.msh_version = a.msh_version;
  std::string svg_text = has_svg ? meshing::mesh_to_svg(mesh) : std::string();
  RunOutputs outputs;
  outputs.write_with(a.output, [&] { meshing::write_mesh(a.output, mesh, wo); });
  if (has_svg) outputs.write(a.svg, svg_text);
  const double t_write = seconds_since(t);

  if (has_report) {
    nlohmann::json r;
    r["input"] = a.input;
    r["size"] = a.size;
    r["grading"] = a.grading;
    r["nodes"] = mesh.nodes.size();
    r["elements"] = {{"quads", mesh.num_cells()}, {"boundary_edges", mesh.num_facets()}};
    r["quality"] = meshing::to_json(q);
    {
      // The face's sharpest corner bounds any quad there: the quality goal is a min scaled
      // Jacobian of 0.3, or 0.9 sin(a) with a corner of angle a under 20 degrees (0 at a cusp).
      double a_min = M_PI;
      for (const auto& v : sd.face->vertices) a_min = std::min(a_min, sd.face->interior_angle(v.id));
      const double a_deg = a_min * 180.0 / M_PI;
      const double goal = a_deg < 20.0 ? 0.9 * std::sin(a_min) : 0.3;
      r["quality"]["sharpest_corner_degrees"] = a_deg;
      r["quality"]["goal_min_scaled_jacobian"] = goal;
      r["quality"]["goal_met"] = q.min_scaled_jacobian >= goal && q.non_positive == 0;
    }
    r["kernels"] = {{"count", sd.kernels.size()},
                    {"mapped", qst.kernels_mapped},
                    {"midpoint", qst.kernels_midpoint},
                    {"cuts",
                     {{"branch", sst.branch_cuts}, {"reflex", sst.reflex_cuts}, {"constriction", sst.constriction_cuts},
                      {"end", sst.end_cuts}, {"turning", sst.turning_cuts}, {"repair", sst.repair_cuts},
                      {"cores", sst.cores}}}};
    r["intervals"] = {{"cost", qst.interval_cost}, {"optimal", qst.interval_optimal}};
    r["seconds"] = {{"read", t_read},
                    {"medial", t_medial},
                    {"subdivide", t_subdivide},
                    {"mesh", t_mesh},
                    {"intervals", qst.seconds_intervals},
                    {"kernels", qst.seconds_kernels},
                    {"smoothing", qst.seconds_smoothing},
                    {"quality", t_quality},
                    {"write", t_write},
                    {"total", seconds_since(start)}};
    outputs.write(a.report, r.dump(2));
  }
  if (!a.quiet) {
    std::ostringstream m;
    m.precision(3);
    m << mesh.num_cells() << " quads in " << sd.kernels.size() << " kernels, min scaled Jacobian "
      << q.min_scaled_jacobian << ", mean " << q.mean_scaled_jacobian << ", "
      << q.irregular_interior_nodes.value_or(0) << " irregular interior nodes; wrote " << a.output;
    print_progress(m.str());
  }
}

}  // namespace

void register_quad(CLI::App& app) {
  auto args = std::make_shared<QuadArgs>();
  CLI::App* sub = app.add_subcommand("quad", "Mesh a planar face with quads, kernel by kernel from its medial axis");
  sub->add_option("FACE", args->input, "Input face: a .json face file, or a CAD file with --face")->required();
  sub->add_option("--size", args->size, "Target element size (edge length)")->required();
  sub->add_option("-o,--output", args->output, "Mesh file: .msh (Gmsh), .vtu (VTK) or .inp (Abaqus/CalculiX)")->required();
  args->svg_opt = sub->add_option("--svg", args->svg, "Also write an SVG picture of the mesh");
  args->report_opt = sub->add_option("--report", args->report, "Write a JSON report (counts, quality, kernels, seconds)");
  sub->add_option("--msh-version", args->msh_version, "Gmsh format version for .msh output: 4.1 (default) or 2.2");
  sub->add_flag("--grading", args->grading, "Grade the size by the medial radius (4 elements across thin parts)");
  sub->add_flag("--force", args->force, "Mesh even if more than 20 million elements are expected");
  args->face_opt = sub->add_option("--face", args->face_tag, "Surface tag of the planar face in a CAD file");
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { run_quad(*args); });
}

}  // namespace medmesh::cli
