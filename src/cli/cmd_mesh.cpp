// `medmesh mesh SOLID --size H -o out.msh [--vtu out.vtu] [--inp out.inp] [--kernels kernels.step]
//  [--report report.json] [--layers N] [--scheme auto|tet] [--thin-ratio R] [--sample-step S]
//  [--msh-version 4.1|2.2] [--force] [--quiet]`
//
// Every solid of the file is meshed on its own. With --scheme auto: a sweepable solid
// (subdivide/sweep_recognition.hpp) is swept all-hex (meshing/sweep_mesher.hpp); else a logical
// cube is mapped (meshing/mapped_hex_mesher.hpp); else its medial surface cuts it into kernels
// (subdivide/solid_decomposition.hpp: thin extruded regions cut out) that are meshed conformally
// (meshing/kernel_mesher.hpp: sweeps, mapped, tets with pyramids on the hex quads); a solid that
// stays one kernel, and any solid whose hex meshing fails (with a warning naming it), goes to tets
// (meshing/tet_mesher.hpp). A file whose solids share faces (fragmented volumes, e.g. a part
// already cut into kernels) is meshed as the kernels of one part through mesh_kernel_model.
// All outputs are written at the end, all or nothing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "core/temp_files.hpp"
#include "io/solid_reader.hpp"
#include "meshing/kernel_mesher.hpp"
#include "medial/medial_surface_3d.hpp"
#include "meshing/mapped_hex_mesher.hpp"
#include "meshing/mesh_writers.hpp"
#include "meshing/quality.hpp"
#include "meshing/sweep_mesher.hpp"
#include "subdivide/mapped_recognition.hpp"
#include "subdivide/occ_cuts.hpp"
#include "subdivide/solid_decomposition.hpp"
#include "subdivide/sweep_recognition.hpp"
#include "meshing/tet_mesher.hpp"

namespace medmesh::cli {
namespace {

// Removes a temporary file (the kernels' BREP) when the scope ends.
struct RemovedOnExit {
  std::string path;
  ~RemovedOnExit() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove(path, ec);
  }
};

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }
using nlohmann::json;
using meshing::CellType;

struct MeshArgs {
  std::string input, output, vtu, inp, report, kernels, scheme = "auto";
  double size = 0;
  double thin_ratio = 0.25, sample_step = 0;
  // Curved faces of the tets (meshing::KernelMeshOptions): at most this many elements per circle,
  // and the volume budget's chords.
  double per_circle = meshing::KernelMeshOptions{}.elements_per_circle;
  double volume_tolerance = meshing::KernelMeshOptions{}.volume_tolerance;
  int layers = 0;
  double msh_version = 4.1;
  bool force = false, quiet = false;
  CLI::Option* vtu_opt = nullptr;
  CLI::Option* inp_opt = nullptr;
  CLI::Option* report_opt = nullptr;
  CLI::Option* kernels_opt = nullptr;
};

constexpr double kMaxElements = 20e6;

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Quality of the cells of one type: min/mean/histogram of the scaled Jacobian (tets also the
// smallest dihedral angle).
json quality_by_type(const meshing::Mesh& m, const std::vector<double>& sj) {
  json out = json::object();
  for (CellType t : {CellType::Hex8, CellType::Prism6, CellType::Pyramid5, CellType::Tet4}) {
    std::size_t n = 0, bad = 0;
    double lo = 1e300, sum = 0, min_dihedral = 1e300;
    std::vector<std::size_t> hist(10, 0);
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      if (m.cell_types[c] != t) continue;
      const double q = sj[c];
      ++n;
      lo = std::min(lo, q);
      sum += q;
      bad += !(q > 0);
      const int bin = std::clamp(static_cast<int>(std::floor((q + 1) / 0.2)), 0, 9);
      ++hist[static_cast<std::size_t>(bin)];
      if (t == CellType::Tet4) {
        const auto ids = m.cell(c);
        std::array<Vec3, 4> p{};
        for (int k = 0; k < 4; ++k) p[static_cast<std::size_t>(k)] = m.nodes[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])];
        min_dihedral = std::min(min_dihedral, meshing::tet_min_dihedral_angle(p));
      }
    }
    if (n == 0) continue;
    json q = {{"cells", n},
              {"min_scaled_jacobian", lo},
              {"mean_scaled_jacobian", sum / static_cast<double>(n)},
              {"non_positive", bad},
              {"histogram", {{"lo", -1.0}, {"hi", 1.0}, {"counts", hist}}}};
    if (t == CellType::Tet4) q["min_dihedral_degrees"] = min_dihedral * 180.0 / M_PI;
    out[std::string(meshing::to_string(t))] = q;
  }
  return out;
}

json cell_counts(const meshing::Mesh& m) {
  std::map<std::string, std::size_t> n;
  for (CellType t : m.cell_types) ++n[std::string(meshing::to_string(t))];
  json out = json::object();
  for (const auto& [k, v] : n) out[k] = v;
  return out;
}

// Appends `part` to `all`, its nodes renumbered, its kernels shifted by all.num_kernels().
void append(meshing::Mesh& all, const meshing::Mesh& part, const std::string& kernel_name, meshing::MeshScheme scheme) {
  const int node0 = static_cast<int>(all.nodes.size());
  const int kernel0 = static_cast<int>(all.kernel_names.size());
  all.nodes.insert(all.nodes.end(), part.nodes.begin(), part.nodes.end());
  std::vector<int> ids;
  for (std::size_t c = 0; c < part.num_cells(); ++c) {
    ids.clear();
    for (int v : part.cell(c)) ids.push_back(v + node0);
    all.add_cell(part.cell_types[c], ids, kernel0 + part.cell_kernel[c]);
  }
  for (std::size_t f = 0; f < part.num_facets(); ++f) {
    ids.clear();
    for (int v : part.facet(f)) ids.push_back(v + node0);
    all.add_facet(part.facet_types[f], ids, part.facet_entity[f]);
  }
  const int kernels = std::max(1, part.num_kernels());
  for (int k = 0; k < kernels; ++k) {
    if (kernels > 1 && static_cast<std::size_t>(k) < part.kernel_schemes.size()) {
      // The kernels of a decomposed solid: named after the solid, their index and the scheme taken.
      all.kernel_names.push_back(kernel_name + "_kernel_" + std::to_string(k) + "_" +
                                 std::string(meshing::to_string(part.scheme_of_kernel(k))));
      all.kernel_schemes.push_back(part.scheme_of_kernel(k));
      continue;
    }
    all.kernel_names.push_back(kernels == 1 ? kernel_name : kernel_name + "_" + std::to_string(k));
    all.kernel_schemes.push_back(scheme);
  }
}

class MeshRun {
 public:
  explicit MeshRun(const MeshArgs& a) : a_(a) {}

  void run() {
    const auto start = clock_type::now();
    check_arguments();
    auto t = clock_type::now();
    if (!is_solid_file(a_.input))
      throw InputError("mesh: " + a_.input + " is not a solid file (expected .step, .stp, .brep, .brp, .igs, .iges or .stl)");
    try {
      solids_ = read_solids(a_.input, tet_read_options());  // refuses a size past kMaxElements
    } catch (const ElementBudgetError& e) {
      std::ostringstream m;
      m << "mesh: --size " << a_.size << " would give about " << count_text(e.estimate)
        << " hexes (more than 20 million); use a larger size, or --force";
      throw InputError(m.str());
    }
    // The default step (1% of the diagonal) is checked where mesh takes a larger one (medial_step):
    // it takes more samples.
    for (const Solid& s : solids_) check_sample_count(a_.input, s, a_.sample_step, a_.force);
    const double t_read = seconds_since(t);
    if (a_.kernels_opt->count() && lower_ext(a_.input) == ".stl")
      throw InputError("mesh: " + a_.input + ": --kernels needs a CAD solid (STEP, BREP or IGES); an STL has no BREP to cut");
    if (!a_.quiet)
      print_progress("read " + std::to_string(solids_.size()) + " solid" + (solids_.size() == 1 ? "" : "s") + " from " +
                     a_.input + " (" + std::to_string(t_read).substr(0, 4) + " s)");

    t = clock_type::now();
    meshing::Mesh all;
    all.dimension = 3;
    json solids = json::array();
    const bool conformal = shares_faces();
    if (conformal) {
      // The solids are the kernels of one part, fragmented so that they share faces: one
      // conformal mesh (one node on each shared node, no facet on a shared face).
      if (!a_.quiet)
        print_progress("the solids of " + a_.input + " share faces: meshing them as the kernels of one part, conformally");
      json info;
      const subdivide::KernelModel km = kernel_model();
      if (a_.kernels_opt->count()) {
        // The input's solids are the kernels: named in the input as it is.
        std::vector<std::pair<int, std::string>> names;
        for (const auto& k : km.kernels) names.push_back({k.volume, k.name});
        kernels_step_ = subdivide::named_step_text(a_.input, names);
      }
      all = mesh_kernel_model(km, kernel_options(a_.scheme == "auto"), a_.quiet, info);
      solids.push_back(info);
    }
    for (std::size_t i = 0; i < solids_.size() && !conformal; ++i) {
      json info;
      meshing::MeshScheme scheme = meshing::MeshScheme::Unspecified;
      meshing::Mesh part = mesh_solid(i, info, scheme);
      const bool decomposed = part.num_kernels() > 1;  // cut into kernels: info["kernels"] is set
      const std::string name = "solid_" + std::to_string(solids_[i].id) +
                               (decomposed ? "" : "_" + std::string(meshing::to_string(scheme)));
      if (!decomposed)
        info["kernels"] = json::array({{{"id", all.kernel_names.size()}, {"name", name},
                                        {"scheme", meshing::to_string(scheme)}}});
      if (!decomposed && a_.kernels_opt->count()) keep_whole_kernel(solids_[i], std::string(meshing::to_string(scheme)));
      summarise(part, solids_[i], info);
      append(all, part, name, scheme);
      solids.push_back(info);
    }
    const double t_mesh = seconds_since(t);

    t = clock_type::now();
    const meshing::QualityReport q = meshing::quality_report(all);
    if (q.non_positive > 0 || !q.conformity.conforming())
      throw InternalError("mesh: the mesh of " + a_.input + " has " + std::to_string(q.non_positive) +
                          " inverted or degenerate cells or is not conformal");
    const double t_quality = seconds_since(t);

    t = clock_type::now();
    meshing::MeshWriteOptions wo;
    wo.msh_version = a_.msh_version;
    RunOutputs outputs;
    outputs.write_with(a_.output, [&] { meshing::write_mesh(a_.output, all, wo); });
    if (a_.vtu_opt->count()) outputs.write_with(a_.vtu, [&] { meshing::write_vtu(a_.vtu, all, wo); });
    if (a_.inp_opt->count()) outputs.write_with(a_.inp, [&] { meshing::write_inp(a_.inp, all, wo); });
    if (a_.kernels_opt->count()) {
      // One solid not cut: the input is its one kernel, named with the scheme it took.
      if (kernels_step_.empty() && kernel_files_.breps.empty())
        kernels_step_ = subdivide::named_step_text(
            a_.input, {{solids_.front().id, "kernel 0 (" + solids.front().value("scheme", std::string("tet")) + ")"}});
      if (kernels_step_.empty()) kernels_step_ = subdivide::named_step_text(kernel_files_.breps, kernel_files_.names);
      outputs.write(a_.kernels, kernels_step_);
    }
    const double t_write = seconds_since(t);

    double hex_volume = 0, cell_volume = 0, cad_volume = 0;
    for (std::size_t c = 0; c < all.num_cells(); ++c) {
      const double v = meshing::signed_cell_volume(all, c);
      cell_volume += v;
      if (all.cell_types[c] == CellType::Hex8) hex_volume += v;
    }
    for (const Solid& s : solids_) cad_volume += s.volume;
    if (a_.report_opt->count()) {
      json r;
      r["input"] = a_.input;
      r["size"] = a_.size;
      r["scheme"] = a_.scheme;
      r["layers"] = a_.layers;
      {
        const meshing::KernelMeshOptions k = kernel_options(false);
        r["curved_faces"] = {{"per_circle", k.elements_per_circle},
                             {"min_per_circle", k.min_elements_per_circle},
                             {"volume_tolerance", k.volume_tolerance}};
      }
      r["solids"] = solids;
      r["nodes"] = all.nodes.size();
      r["cells"] = cell_counts(all);
      r["boundary_facets"] = all.num_facets();
      r["quality"] = quality_by_type(all, q.scaled_jacobian);
      r["conformity"] = meshing::to_json(q)["conformity"];
      r["volume"] = {{"cad", cad_volume},
                     {"mesh", cell_volume},
                     {"relative_error", (cell_volume - cad_volume) / cad_volume},
                     {"hex_share", cell_volume > 0 ? hex_volume / cell_volume : 0.0}};
      r["seconds"] = {{"read", t_read}, {"mesh", t_mesh}, {"quality", t_quality}, {"write", t_write},
                      {"total", seconds_since(start)}};
      outputs.write(a_.report, r.dump(2));
    }
    if (!a_.quiet) {
      std::ostringstream m;
      m.precision(3);
      m << all.num_cells() << " cells (" << cell_counts(all).dump() << ") in " << solids_.size() << " solid"
        << (solids_.size() == 1 ? "" : "s") << ", " << 100 * (cell_volume > 0 ? hex_volume / cell_volume : 0)
        << "% hex by volume, min scaled Jacobian " << q.min_scaled_jacobian << ", volume error "
        << 100 * (cell_volume - cad_volume) / cad_volume << "%; wrote " << a_.output;
      print_progress(m.str());
    }
  }

 private:
  void check_arguments() {
    if (!(a_.size > 0) || !std::isfinite(a_.size))
      throw InputError("mesh: --size must be a positive number (got " + std::to_string(a_.size) + ")");
    if (a_.scheme != "auto" && a_.scheme != "tet") throw UsageError("mesh: --scheme must be auto or tet");
    if (a_.layers < 0) throw UsageError("mesh: --layers must be >= 1 (or 0: from the size)");
    // Every sweep has at least one hex per layer.
    if (a_.layers > kMaxElements && !a_.force)
      throw UsageError("mesh: --layers " + std::to_string(a_.layers) +
                       " would give every sweep at least that many hexes (more than 20 million); use fewer layers, or --force");
    if (a_.msh_version != 4.1 && a_.msh_version != 2.2) throw UsageError("mesh: --msh-version must be 4.1 or 2.2");
    const std::string ext = lower_ext(a_.output);
    if (ext != ".msh" && ext != ".vtu" && ext != ".inp")
      throw UsageError("mesh: the output file must end in .msh, .vtu or .inp (got '" + a_.output + "')");
    if (a_.vtu_opt->count() && lower_ext(a_.vtu) != ".vtu")
      throw UsageError("mesh: --vtu must name a .vtu file (got '" + a_.vtu + "')");
    if (a_.inp_opt->count() && lower_ext(a_.inp) != ".inp")
      throw UsageError("mesh: --inp must name a .inp file (got '" + a_.inp + "')");
    check_output_path(a_.output, a_.input);
    if (a_.vtu_opt->count()) check_output_path(a_.vtu, a_.input);
    if (a_.inp_opt->count()) check_output_path(a_.inp, a_.input);
    if (a_.report_opt->count()) check_output_path(a_.report, a_.input);
    if (a_.kernels_opt->count()) {
      const std::string ke = lower_ext(a_.kernels);
      if (ke != ".step" && ke != ".stp") throw UsageError("mesh: --kernels must name a .step or .stp file (got '" + a_.kernels + "')");
      check_output_path(a_.kernels, a_.input);
    }
    if (!(a_.thin_ratio >= 0) || !std::isfinite(a_.thin_ratio)) throw UsageError("mesh: --thin-ratio must be >= 0");
    if (!(a_.sample_step >= 0) || !std::isfinite(a_.sample_step)) throw UsageError("mesh: --sample-step must be > 0");
    if (!(a_.per_circle >= 3) || !std::isfinite(a_.per_circle)) throw UsageError("mesh: --per-circle must be at least 3");
    if (!(a_.volume_tolerance >= 0 && a_.volume_tolerance < 1))
      throw UsageError("mesh: --volume-tolerance must be in [0, 1) (a share of the volume: 0.004 is 0.4%)");
  }

  // True when two solids of the file have a face in common (a fragmented multi-volume file).
  bool shares_faces() const {
    std::set<int> seen;
    for (const Solid& s : solids_)
      for (const SolidFace& f : s.faces)
        if (!seen.insert(f.id).second) return true;
    return false;
  }

  // The solids of a fragmented file as kernels: sweep where recognised, else mapped where a logical
  // cube, else tet; each face of one solid its own original face.
  subdivide::KernelModel kernel_model() const {
    subdivide::KernelModel m;
    m.brep_path = a_.input;
    std::map<int, int> uses;
    for (const Solid& s : solids_)
      for (const SolidFace& f : s.faces) ++uses[f.id];
    for (const Solid& s : solids_) {
      subdivide::SolidKernel k;
      k.volume = s.id;
      k.volume_value = s.volume;
      k.scheme = a_.scheme != "auto"                        ? subdivide::KernelScheme::Tet
                 : subdivide::recognise_sweep(s).sweepable      ? subdivide::KernelScheme::Sweep
                 : subdivide::recognise_mapped(s).mappable     ? subdivide::KernelScheme::Mapped
                                                                : subdivide::KernelScheme::Tet;
      k.name = "solid_" + std::to_string(s.id) + "_" + subdivide::to_string(k.scheme);
      m.kernels.push_back(k);
      m.solid_volume += s.volume;
      for (const SolidFace& f : s.faces)
        if (uses[f.id] == 1) m.original_face[f.id] = f.id;
    }
    return m;
  }

  std::string solid_name(std::size_t i) const {
    return "solid " + std::to_string(i + 1) + "/" + std::to_string(solids_.size()) + " (volume " +
           std::to_string(solids_[i].id) + ")";
  }

  // The whole solid's tets, meshed on another thread while the medial
  // decomposition runs: the solid often stays whole (nothing to cut out, OpenCASCADE cannot cut
  // it, only tet kernels), and its tets, from the same boundary triangles, are then ready.
  // Withdrawn (TetGen stopped) before kernels are meshed instead, so that one TetGen runs at a time.
  struct TetsAhead {
    std::atomic<bool> cancel{false};
    std::future<meshing::Mesh> job;
    json info = json::object();  // mesh_tets' "tets" entry
    double seconds = 0;          // the job's own wall time
    // Runs mesh(&cancel, info) on its own thread; nothing starts on one core or where no thread
    // can be made (the end then meshes the tets itself).
    template <class F>
    void start(F mesh) {
      if (std::thread::hardware_concurrency() < 2) return;
      try {
        // At normal priority: once the end waits for it, a lower one would let other processes of
        // a busy machine starve it (i15o_s8 at the idle policy beside a build: 11-37 s in four runs,
        // 1.4-1.6 s at normal priority), and an unprivileged process cannot raise it again. Beside the medial surface's
        // threads it costs that step 0.03-0.07 s at most (the idle policy saved 0.02 s of it).
        job = std::async(std::launch::async, [this, mesh] {
          auto t0 = clock_type::now();
          meshing::Mesh m = mesh(&cancel, info);
          seconds = seconds_since(t0);
          return m;
        });
      } catch (const std::system_error&) {
      }
    }
    void withdraw() {
      if (!job.valid()) return;
      cancel = true;
      try {
        job.get();
      } catch (...) {  // Cancelled, or a failure nobody asks for any more
      }
    }
    ~TetsAhead() { withdraw(); }
  };

  // Seam (issue 5): with the medial decomposition, a solid cut into several kernels goes to
  // mesh_kernel_model(decompose_solid(...), kernel_options(...), a_.quiet, info).
  meshing::Mesh mesh_solid(std::size_t i, json& info, meshing::MeshScheme& scheme) {
    const Solid& s = solids_[i];
    TetsAhead ahead;
    info["id"] = s.id;
    info["cad_volume"] = s.volume;
    json seconds = json::object();
    if (a_.scheme == "auto") {
      auto t = clock_type::now();
      const subdivide::SweepRecognition rec = subdivide::recognise_sweep(s);
      seconds["recognise"] = seconds_since(t);
      info["sweepable"] = rec.sweepable;
      if (rec.sweepable) {
        const auto& sw = rec.sweep;
        info["sweep"] = {{"source_face", sw.source_face},
                         {"target_face", sw.target_face},
                         {"direction", {sw.direction.x, sw.direction.y, sw.direction.z}},
                         {"height", sw.height},
                         {"linking_faces", sw.linking_faces}};
        if (sw.rotational)
          info["sweep"]["rotation"] = {{"axis_point", {sw.axis_point.x, sw.axis_point.y, sw.axis_point.z}},
                                       {"axis", {sw.axis.x, sw.axis.y, sw.axis.z}},
                                       {"angle_degrees", sw.angle * 180 / M_PI}};
        meshing::SweepMeshOptions o;
        o.size = a_.size;
        o.layers = a_.layers;
        o.max_hexes = a_.force ? 0 : kMaxElements;
        meshing::SweepMeshStats st;
        if (!a_.quiet)
          print_progress(solid_name(i) + ": sweepable from face " + std::to_string(sw.source_face) + " to face " +
                         std::to_string(sw.target_face) + (sw.rotational ? " (a rotation)" : "") +
                         "; meshing the source face and sweeping");
        try {
          meshing::Mesh m = meshing::sweep_mesh(s, sw, o, &st);
          info["sweep"]["layers"] = st.layers;
          info["sweep"]["source_quads"] = st.source_quads;
          info["sweep"]["source_kernels"] = st.source_kernels;
          seconds["read_source"] = st.seconds_read;
          seconds["source_quads"] = st.seconds_source;
          seconds["extrude"] = st.seconds_extrude;
          info["seconds"] = seconds;
          info["scheme"] = "sweep";
          scheme = meshing::MeshScheme::Sweep;
          return m;
        } catch (const UsageError&) {
          throw;
        } catch (const Error& e) {
          const std::string w = solid_name(i) + ": the sweep failed (" + e.what() + "); meshing it with tets";
          if (!a_.quiet) print_warning(w);
          info["fallback"] = w;
        }
      } else {
        info["not_sweepable"] = rec.reason;
        if (!a_.quiet) print_progress(solid_name(i) + ": not sweepable (" + rec.reason + ")");
      }
      if (!rec.sweepable) {
        // Whether a thin region may be cut out (a cheap bound, asked once): plates go to the
        // medial decomposition, other solids may be cut at the levels of a prism.
        subdivide::DecompositionOptions thin_o;
        thin_o.thin_ratio = a_.thin_ratio;
        // The thinnest candidate wall also bounds the medial step (medial_step): asked once, it
        // answers may_have_thin_regions too (finite exactly where that says yes, at thin_ratio > 0).
        const bool stl = lower_ext(s.source) == ".stl";
        const double wall = stl ? INFINITY : subdivide::thinnest_candidate_wall(s, thin_o);
        const bool thin_possible = !stl && (!(a_.thin_ratio > 0) || std::isfinite(wall));
        if (std::optional<meshing::Mesh> m = mesh_mapped(i, info, seconds)) {
          scheme = meshing::MeshScheme::Mapped;
          return std::move(*m);
        }
        if (std::optional<meshing::Mesh> m = mesh_at_seams(i, thin_possible, info, seconds)) {
          scheme = meshing::MeshScheme::Unspecified;  // several sweeps
          return std::move(*m);
        }
        if (std::optional<meshing::Mesh> m = mesh_decomposed(i, thin_possible, wall, info, seconds, ahead)) {
          scheme = meshing::MeshScheme::Unspecified;  // several kernels, each with its scheme
          return std::move(*m);
        }
      }
    }
    if (!a_.quiet) print_progress(solid_name(i) + ": meshing it with tets");
    auto t = clock_type::now();
    meshing::Mesh m;
    if (ahead.job.valid()) {
      m = ahead.job.get();
      info["tets"] = ahead.info["tets"];
      seconds["tets"] = ahead.seconds;
      seconds["tets_waited"] = seconds_since(t);
    } else {
      m = mesh_tets(i, info);
      seconds["tets"] = seconds_since(t);
    }
    info["seconds"] = seconds;
    info["scheme"] = "tet";
    scheme = meshing::MeshScheme::Tet;
    return m;
  }

  // The whole solid as one logical cube (transfinite interpolation), if it is one.
  std::optional<meshing::Mesh> mesh_mapped(std::size_t i, json& info, json& seconds) {
    const Solid& s = solids_[i];
    auto t = clock_type::now();
    const subdivide::MappedRecognition rec = subdivide::recognise_mapped(s);
    info["mappable"] = rec.mappable;
    if (!rec.mappable) {
      info["not_mappable"] = rec.reason;
      return std::nullopt;
    }
    if (!a_.quiet) print_progress(solid_name(i) + ": a logical cube; mapped hexes");
    meshing::MappedHexOptions o;
    o.size = a_.size;
    o.volume_tolerance = a_.volume_tolerance;
    try {
      meshing::MappedHexStats st;
      meshing::Mesh m = meshing::mapped_hex_mesh(s, rec.spec, o, &st);
      info["mapped"] = {{"intervals", st.intervals}, {"faces", rec.spec.faces}};
      seconds["mapped"] = seconds_since(t);
      info["seconds"] = seconds;
      info["scheme"] = "mapped";
      return m;
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      const std::string w = solid_name(i) + ": mapped meshing failed (" + e.what() + ")";
      if (!a_.quiet) print_warning(w);
      info["fallback"] = w;
      return std::nullopt;
    }
  }

  // The medial surface's step for the decomposition: --sample-step, else the larger of its default
  // (1% of the diagonal) and half the element size, but at most twice the thinnest candidate wall
  // (thinnest_candidate_wall). The cuts are placed on medial edges refined onto the exact
  // bisectors, and a medial face finer than the elements only costs time (the sampling still
  // follows the local feature size down to a quarter of the step); a wall much thinner than that
  // quarter (a plate 0.3% of the diagonal thick at size diag / 15, sampled 2.8 thicknesses apart)
  // loses its sheet. At size diag / 25 the medial surface takes 0.4-0.6 of the time on the shared
  // models, with the same kernels (README).
  // `wall`: thinnest_candidate_wall of the solid.
  double medial_step(const Solid& s, double wall) const {
    if (a_.sample_step > 0) return a_.sample_step;
    return std::max(default_sample_step(s), std::min(0.5 * a_.size, 2 * wall));
  }

  // The medial decomposition (subdivide/solid_decomposition.hpp): the solid's medial surface, its
  // thin extruded regions cut out, the kernels meshed conformally (mesh_kernel_model). Nothing when
  // the solid stays one kernel (then it gets tets) or is not from a CAD file.
  // `thin_possible`: may_have_thin_regions of the solid, `wall` its thinnest_candidate_wall (mesh_solid
  // asks once). With the medial surface, the solid's tets start in `ahead` (withdrawn if kernels come out).
  std::optional<meshing::Mesh> mesh_decomposed(std::size_t i, bool thin_possible, double wall, json& info, json& seconds,
                                               TetsAhead& ahead) {
    const Solid& s = solids_[i];
    if (lower_ext(s.source) == ".stl") return std::nullopt;
    subdivide::DecompositionOptions o;
    o.thin_ratio = a_.thin_ratio;
    o.sample_step = medial_step(s, wall);
    o.whole_when_uncut = false;  // an uncut solid gets tets from solids_ (mesh_tets), not from a BREP of itself
    if (!thin_possible) {
      // No pair of planar parallel faces close enough for a thin region: the medial surface would
      // find nothing to cut out.
      if (!a_.quiet) print_progress(solid_name(i) + ": no thin extruded region possible (no close planar parallel faces)");
      info["decomposition"] = {{"kernels", 1}, {"skipped", "no planar parallel faces within --thin-ratio"}};
      return std::nullopt;
    }
    if (!a_.quiet) print_progress(solid_name(i) + ": computing the medial surface and cutting it into kernels");
    ahead.start([this, i](const std::atomic<bool>* cancel, json& tets_info) { return mesh_tets(i, tets_info, cancel); });
    auto t = clock_type::now();
    subdivide::DecompositionReport rep;
    subdivide::KernelModel km;
    try {
      MedialSurfaceOptions mo;
      mo.sample_step = o.sample_step;
      const MedialObject medial = compute_medial_surface(std::make_shared<Solid>(s), mo);
      seconds["medial"] = seconds_since(t);
      t = clock_type::now();
      km = subdivide::decompose_solid(s, medial, o, &rep);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      const std::string w = solid_name(i) + ": the medial decomposition failed (" + e.what() + ")";
      if (!a_.quiet) print_warning(w);
      info["fallback"] = w;
      return std::nullopt;
    }
    seconds["decomposition"] = seconds_since(t);
    const RemovedOnExit cleanup{km.brep_path};
    int thin = 0;
    for (const auto& r : rep.regions) thin += r.thin ? 1 : 0;
    info["decomposition"] = {{"kernels", km.kernels.size()},       {"thin_regions", thin},
                             {"cuts_applied", rep.cuts_applied},   {"cuts_planned", rep.cuts_planned}, {"cuts_trimmed", rep.cuts_trimmed},
                             {"junction_caps", rep.junction_caps}, {"volume_error", rep.volume_error},   {"fallback_reason", rep.fallback_reason},
                             {"notes", rep.notes},                 {"sample_step", o.sample_step}};
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& r : rep.regions) regions.push_back(region_json(r));
    info["decomposition"]["regions"] = regions;
    if (km.kernels.size() < 2) {
      // Thin regions found but not cut out: a warning with the reason (the part loses its hexes).
      if (!a_.quiet && thin > 0 && !rep.fallback_reason.empty())
        print_warning(solid_name(i) + ": " + std::to_string(thin) + " thin extruded region" + (thin == 1 ? "" : "s") +
                      " found but not cut out (" + rep.fallback_reason + ")");
      else if (!a_.quiet)
        print_progress(solid_name(i) + ": no thin extruded region to cut out" +
                       (rep.fallback_reason.empty() ? std::string() : " (" + rep.fallback_reason + ")"));
      info["seconds"] = seconds;
      return std::nullopt;
    }
    std::size_t hex_kernels = 0;
    for (const auto& k : km.kernels) hex_kernels += k.scheme != subdivide::KernelScheme::Tet;
    if (hex_kernels == 0) {
      // Only tet kernels: the cuts would only add faces to mesh; the whole solid gets tets.
      if (!a_.quiet) print_progress(solid_name(i) + ": " + std::to_string(km.kernels.size()) + " kernels, none of them a sweep");
      info["seconds"] = seconds;
      return std::nullopt;
    }
    ahead.withdraw();
    if (!a_.quiet)
      print_progress(solid_name(i) + ": " + std::to_string(km.kernels.size()) + " kernels; meshing them conformally");
    return mesh_model(km, info, seconds);
  }

  // A chain of sweeps (a pipe run) cut at its smooth planar seams (decompose_at_seams), the sweeps
  // meshed conformally; nothing when the solid is no such chain.
  // `thin_possible`: may_have_thin_regions of the solid; plates keep the medial decomposition (no levels).
  std::optional<meshing::Mesh> mesh_at_seams(std::size_t i, bool thin_possible, json& info, json& seconds) {
    const Solid& s = solids_[i];
    if (lower_ext(s.source) == ".stl") return std::nullopt;
    auto t = clock_type::now();
    subdivide::DecompositionReport rep;
    subdivide::KernelModel km;
    try {
      subdivide::DecompositionOptions o;
      o.thin_ratio = a_.thin_ratio;
      o.levels = !thin_possible;
      km = subdivide::decompose_at_seams(s, o, &rep);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      const std::string w = solid_name(i) + ": cutting at the seams failed (" + e.what() + ")";
      if (!a_.quiet) print_warning(w);
      info["fallback"] = w;
      return std::nullopt;
    }
    seconds["seams"] = seconds_since(t);
    info["seams"] = {{"sections", rep.cuts_planned}, {"kernels", km.kernels.size()}};
    if (km.kernels.empty()) {
      info["seams"]["not_split"] = rep.fallback_reason;
      return std::nullopt;
    }
    const RemovedOnExit cleanup{km.brep_path};
    if (!a_.quiet)
      print_progress(solid_name(i) + ": a chain of " + std::to_string(km.kernels.size()) + " sweeps cut at " +
                     std::to_string(rep.cuts_applied) + " seam sections; meshing them conformally");
    return mesh_model(km, info, seconds);
  }

  // The kernels of `km` meshed conformally (mesh_kernel_model), written to --kernels if asked.
  meshing::Mesh mesh_model(const subdivide::KernelModel& km, json& info, json& seconds) {
    if (a_.kernels_opt->count()) {
      // The kernels' BREP is the caller's temporary file: a copy of it waits for the STEP file.
      const std::string copy = kernel_files_.fresh_path(km.solid_id);
      std::filesystem::copy_file(km.brep_path, copy, std::filesystem::copy_options::overwrite_existing);
      std::vector<std::pair<int, std::string>> names;
      for (const auto& k : km.kernels) names.push_back({k.volume, kernel_prefix(km.solid_id) + k.name});
      kernel_files_.add(km.solid_id, copy, std::move(names));
    }
    auto t = clock_type::now();
    json kinfo;
    meshing::Mesh m = mesh_kernel_model(km, kernel_options(true), a_.quiet, kinfo);
    for (auto it = kinfo.begin(); it != kinfo.end(); ++it) {
      if (it.key() == "seconds") {
        for (auto st = it->begin(); st != it->end(); ++st) seconds["kernels_" + st.key()] = *st;
      } else {
        info[it.key()] = *it;
      }
    }
    seconds["kernels"] = seconds_since(t);
    info["seconds"] = seconds;
    info["scheme"] = "kernels";
    return m;
  }

  // `cancel`: TetMeshOptions::cancel.
  meshing::Mesh mesh_tets(std::size_t i, json& info, const std::atomic<bool>* cancel = nullptr) {
    // The tets take the solid's boundary triangles as they are: solids_ was read with triangles
    // of the target size (tet_read_options).
    meshing::TetMeshOptions to;
    to.cancel = cancel;
    meshing::TetMeshStats ts;
    meshing::Mesh m = meshing::mesh_solid_tets(solids_[i], a_.size, to, &ts);
    info["tets"] = {{"min_dihedral_degrees", ts.min_dihedral_degrees}, {"tetgen_seconds", ts.tetgen_seconds}};
    return m;
  }

  // The solids are read once, with triangles of the target size and the tets' chords on holes and
  // fillets (volume within 0.5%, issue 5, item 10, as for tet kernels): a solid meshed with tets
  // takes them as they are, and recognition and the medial surface work from them as from any
  // triangulation (the medial samples are snapped onto the CAD faces).
  SolidReadOptions tet_read_options() const {
    SolidReadOptions ro;
    ro.absolute_mesh_size = a_.size;
    const meshing::KernelMeshOptions k = kernel_options(false);  // the tet kernels' chords
    ro.elements_per_circle = k.elements_per_circle;
    ro.min_elements_per_circle = k.min_elements_per_circle;
    ro.volume_tolerance = k.volume_tolerance;
    // A tiny size is refused from the CAD volume before the boundary is triangulated at it.
    ro.element_size = a_.size;
    ro.max_elements = a_.force ? 0 : kMaxElements;
    return ro;
  }

  // The kernel mesher's options from the arguments (hex: sweeps and mapped kernels allowed).
  meshing::KernelMeshOptions kernel_options(bool hex) const {
    meshing::KernelMeshOptions o;
    o.size = a_.size;
    o.layers = a_.layers;
    o.max_hexes_per_sweep = a_.force ? 0 : kMaxElements;
    o.hex = hex;
    o.elements_per_circle = a_.per_circle;
    o.min_elements_per_circle = std::min(o.min_elements_per_circle, a_.per_circle);
    o.volume_tolerance = a_.volume_tolerance;
    return o;
  }

  static void summarise(const meshing::Mesh& part, const Solid& s, json& info) {
    double v = 0, hex = 0;
    for (std::size_t c = 0; c < part.num_cells(); ++c) {
      const double cv = meshing::signed_cell_volume(part, c);
      v += cv;
      if (part.cell_types[c] == CellType::Hex8) hex += cv;
    }
    std::vector<double> sj(part.num_cells());
    for (std::size_t c = 0; c < part.num_cells(); ++c) sj[c] = meshing::cell_scaled_jacobian(part, c);
    info["nodes"] = part.nodes.size();
    info["cells"] = cell_counts(part);
    info["mesh_volume"] = v;
    info["volume_relative_error"] = (v - s.volume) / s.volume;
    info["hex_share"] = v > 0 ? hex / v : 0.0;
    info["quality"] = quality_by_type(part, sj);
  }

  // --kernels of a file with several solids: each kernel's name starts with its solid's volume tag.
  std::string kernel_prefix(int solid_id) const {
    return solids_.size() > 1 ? "solid " + std::to_string(solid_id) + " " : std::string();
  }

  // --kernels: a solid meshed whole is one kernel. Alone in the file, the input itself is written
  // (run); among several, the solid is written alone to a BREP file of its own, its one volume
  // named with the scheme it took.
  void keep_whole_kernel(const Solid& s, const std::string& scheme) {
    if (solids_.size() == 1 || kernel_files_.solids.count(s.id)) return;
    const std::string path = kernel_files_.fresh_path(s.id);
    subdivide::fragment_solid(s.source, s.id, {}, path);
    kernel_files_.add(s.id, path, {{1, kernel_prefix(s.id) + "kernel 0 (" + scheme + ")"}});
  }

  // The kernels' BREP files of the solids meshed so far (for --kernels), removed with the run.
  struct KernelFiles {
    std::vector<std::string> breps;
    std::vector<std::vector<std::pair<int, std::string>>> names;
    std::string fresh_path(int solid_id) const {
      return temp_file_path("kernels-solid-" + std::to_string(solid_id) + "-" + std::to_string(breps.size()) + ".brep");
    }
    std::set<int> solids;  // whose kernels are in
    void add(int solid_id, const std::string& path, std::vector<std::pair<int, std::string>> n) {
      solids.insert(solid_id);
      breps.push_back(path);
      names.push_back(std::move(n));
    }
    KernelFiles() = default;
    KernelFiles(const KernelFiles&) = delete;
    KernelFiles& operator=(const KernelFiles&) = delete;
    ~KernelFiles() {
      std::error_code ec;
      for (const auto& p : breps) std::filesystem::remove(p, ec);
    }
  };

  const MeshArgs& a_;
  std::vector<Solid> solids_;
  std::string kernels_step_;  // --kernels: the STEP text of the kernels, when made in one piece
  KernelFiles kernel_files_;  // --kernels: the kernels of each solid, made into one STEP file at the end
};

}  // namespace

meshing::Mesh mesh_kernel_model(const subdivide::KernelModel& model, const meshing::KernelMeshOptions& options, bool quiet,
                                json& info) {
  meshing::KernelMeshOptions o = options;
  if (!quiet)
    o.progress = [](const std::string& line) {
      if (line.rfind("warning: ", 0) == 0)
        print_warning(line.substr(9));
      else
        print_progress(line);
    };
  meshing::KernelMeshReport r;
  meshing::Mesh m = meshing::mesh_kernels(model, o, &r);
  json kernels = json::array();
  for (std::size_t k = 0; k < r.kernels.size(); ++k) {
    const auto& o = r.kernels[k];
    json j = {{"id", k},
              {"volume", o.volume},
              {"name", o.name},
              {"requested", subdivide::to_string(o.requested)},
              {"scheme", meshing::to_string(o.scheme)},
              {"cells", o.cells},
              {"cad_volume", o.cad_volume},
              {"mesh_volume", o.mesh_volume}};
    if (!o.fallback.empty()) j["fallback"] = o.fallback;
    kernels.push_back(j);
  }
  info["kernels"] = kernels;
  info["hex_share"] = r.hex_share;
  info["warnings"] = r.warnings;
  info["interval_assignment"] = {{"assigned", r.intervals_assigned}, {"notes", r.interval_notes},
                                 {"seconds", r.seconds_intervals}};
  info["seconds"] = {{"hex", r.seconds_hex}, {"surfaces", r.seconds_surface}, {"tets", r.seconds_tet}};
  return m;
}

void register_mesh(CLI::App& app) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* sub = app.add_subcommand(
      "mesh", "Mesh the solids of a CAD/STL file: a sweepable solid all-hex by sweeping, a logical cube by mapping, any "
      "other cut into kernels from its medial surface (thin extruded regions swept, the rest tets), conformally");
  sub->add_option("SOLID", args->input, "Input solid: .step/.stp, .brep/.brp, .igs/.iges or .stl")->required();
  sub->add_option("--size", args->size, "Target element size (edge length)")->required();
  sub->add_option("-o,--output", args->output, "Mesh file: .msh (Gmsh), .vtu (VTK) or .inp (Abaqus/CalculiX)")->required();
  args->vtu_opt = sub->add_option("--vtu", args->vtu, "Also write a VTK .vtu file (cell data kernel, scheme, scaled_jacobian)");
  args->inp_opt = sub->add_option("--inp", args->inp, "Also write an Abaqus/CalculiX .inp file");
  args->report_opt = sub->add_option("--report", args->report, "Write a JSON report (schemes, counts, quality, volumes, seconds)");
  sub->add_option("--layers", args->layers, "Layers of a sweep (default: height / size, rounded)");
  args->kernels_opt = sub->add_option("--kernels", args->kernels,
                                      "Also write the kernels as solids of a STEP file, each named with its scheme");
  sub->add_option("--thin-ratio", args->thin_ratio,
                  "Medial decomposition: a region is thin when its medial face's radius / sqrt(area) is below this "
                  "(default 0.25; 0 = every extruded region)");
  sub->add_option("--sample-step", args->sample_step,
                  "Medial decomposition: medial surface sample step (default: the larger of 1% of the bounding-box diagonal "
                  "and half of --size)");
  sub->add_option("--scheme", args->scheme, "auto (sweep, mapped or kernels where possible, else tets; default) or tet");
  sub->add_option("--per-circle", args->per_circle,
                  "Tets: at most N elements per full circle on curved faces (holes, fillets; default 26)");
  sub->add_option("--volume-tolerance", args->volume_tolerance,
                  "Tets: curved faces get the coarsest chords (down to 8 per circle) that keep the volume within this "
                  "share of the CAD volume (default 0.004; 0: --per-circle everywhere). A mapped solid gets more "
                  "intervals along its curved edges until its hexes keep the volume within it (0: from --size only)");
  sub->add_option("--msh-version", args->msh_version, "Gmsh format version for .msh output: 4.1 (default) or 2.2");
  sub->add_flag("--force", args->force,
                "Mesh even if more than 20 million elements are expected, or --sample-step would take more than 2 "
                "million boundary samples (about 6 GB)");
  sub->add_flag("-q,--quiet", args->quiet, "No warnings or progress on stderr");
  sub->callback([args] { MeshRun(*args).run(); });
}

}  // namespace medmesh::cli
