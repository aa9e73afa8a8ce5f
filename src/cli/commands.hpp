// The subcommands of the `medmesh` command and the helpers they share. Only src/cli prints or
// exits: library code throws the typed errors of core/errors.hpp and main.cpp maps them to
// exit codes (0 ok, 1 internal, 2 usage, 3 bad input).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "geometry/face.hpp"
#include "medial/medial_object.hpp"
#include "medial/medial_surface_3d.hpp"

namespace CLI {
class App;
}
namespace medmesh::subdivide {
struct KernelModel;
struct ExtrudedRegion;
}
namespace medmesh::meshing {
struct Mesh;
struct KernelMeshOptions;
}

namespace medmesh::cli {

/// Adds `medmesh medial FACE ...` to `app` (cmd_medial.cpp).
void register_medial(CLI::App& app);
/// Adds `medmesh inspect FACE ...` to `app` (cmd_inspect.cpp).
void register_inspect(CLI::App& app);

/// Adds `medmesh subdivide FACE ...` to `app` (cmd_subdivide.cpp).
void register_subdivide(CLI::App& app);
/// Adds `medmesh quad FACE ...` to `app` (cmd_quad.cpp).
void register_quad(CLI::App& app);
/// Adds `medmesh mesh SOLID ...` to `app` (cmd_mesh.cpp).
void register_mesh(CLI::App& app);

/// One extruded region of a decomposition report, as the reports of `subdivide` and `mesh` give it
/// (cmd_subdivide.cpp).
nlohmann::json region_json(const subdivide::ExtrudedRegion& r);

/// The kernels of one solid meshed conformally and assembled (meshing/kernel_mesher.hpp) with
/// `options` (its progress is replaced), with progress lines and one warning per fallback on stderr
/// unless `quiet` (cmd_mesh.cpp). `info` receives "kernels" (per kernel: id, volume, name,
/// requested and taken scheme, cells, volumes, fallback reason), "hex_share", "warnings" and
/// "seconds". This is the seam for the medial decomposition of issue 5: `medmesh mesh` calls it
/// with the KernelModel of each solid.
/// \throw as mesh_kernels.
meshing::Mesh mesh_kernel_model(const subdivide::KernelModel& model, const meshing::KernelMeshOptions& options, bool quiet,
                                nlohmann::json& info);

/// Prints "medmesh: warning: <message>" on stderr (one line).
void print_warning(const std::string& message);
/// Prints "medmesh: <message>" on stderr (one line): progress of a long step.
void print_progress(const std::string& message);
/// The output files of one run, all or nothing: each is written atomically, and if one fails the
/// ones this run wrote before it are removed, so a failed run leaves no file.
class RunOutputs {
 public:
  /// Writes `text` to `path`. \throw what write_file_atomic throws (after the undo).
  void write(const std::string& path, const std::string& text);
  /// Runs `writer`, which writes `path` itself (atomically), under the same rule.
  void write_with(const std::string& path, const std::function<void()>& writer);

 private:
  std::vector<std::string> written_;
};

/// An output path is checked before anything is computed or written: its folder must exist, and the
/// output must not be the input file (it would be overwritten).
/// \throw InputError naming the path otherwise.
void check_output_path(const std::string& path, const std::string& input);

/// Reads the input face: a JSON face file, or planar face `face_tag` of a CAD file.
/// Reading warnings are printed unless `quiet`.
/// \throw InputError for a missing file, a CAD file without a tag (the message lists the planar
///        face tags), and every reader failure.
FacePtr load_face(const std::string& path, std::optional<int> face_tag, bool quiet);

/// True when `path` is to be read as solids (STL always; STEP/BREP/IGES unless a planar face is
/// chosen with --face).
/// \throw UsageError for an STL with --face.
bool is_solid_input(const std::string& path, bool has_face_tag);

/// The medial objects of every solid of a file, computed one by one.
struct SolidRun {
  std::vector<MedialObject> medial;          ///< one per solid, in the file's order; each keeps its solid
  std::vector<MedialSurfaceStats> stats;
  std::vector<double> seconds_medial;        ///< wall time of each compute_medial_surface
  double seconds_read = 0;
};
struct SolidRunOptions {
  double feature_angle = 30;  ///< STL patches (degrees)
  double sample_step = 0;     ///< 0 = 1% of each solid's diagonal
  bool quiet = false;
  bool force = false;         ///< run even where the samples would pass kMaxMedialSamples
};
/// The most boundary samples run_solids takes on one solid without `force` (estimated_boundary_samples;
/// about 6 GB at 3 kB a sample).
constexpr double kMaxMedialSamples = 2e6;
/// The help of --force in the commands that take a --sample-step for solids.
constexpr const char* kForceSamplesHelp =
    "Run even if --sample-step would take more than 2 million boundary samples on a solid (about 6 GB), or write "
    "more than 20 million medial edge samples of a face";
/// The most medial edge samples `medial FACE` writes at a --sample-step without --force (about 1 GB of
/// JSON at 50 bytes a sample).
constexpr double kMaxEdgeSamples = 2e7;
/// A count for a message: the integer up to 10^12, then "1.2e+15" (an estimate past the range of
/// an integer type, such as the samples at a step of 1e-9, is still a number).
std::string count_text(double n);
/// "1, 2, 3" for a message: the first `most` tags, then ", ... (N in all)" if there are more.
std::string tag_list(const std::vector<int>& tags, std::size_t most = 12);

/// Refuses (InputError naming `path`, the solid and the count) a `sample_step` at which the medial
/// surface of `solid` would take more than kMaxMedialSamples boundary samples, unless `force`.
void check_sample_count(const std::string& path, const Solid& solid, double sample_step, bool force);

/// Reads the solids of `path` and computes their medial surfaces (validated), with progress lines
/// on stderr unless quiet ("solid ID: <stage> ..." when the file has several).
/// \throw InputError for bad input (a CAD file without solids but with planar faces gets a hint
///        to --face), or a --sample-step that would take more than kMaxMedialSamples boundary
///        samples on a solid (unless `force`; checked for every solid before the first run).
/// \throw InternalError if this build has no 3D pipeline or the computation fails.
SolidRun run_solids(const std::string& path, const SolidRunOptions& options);

/// A progress callback for compute_medial_axis_2d: prints "medmesh: <stage> ..." on stderr once
/// per stage that has been running for over a second; an empty function when `quiet`.
std::function<void(const std::string&, double)> progress_printer(bool quiet);

}  // namespace medmesh::cli
