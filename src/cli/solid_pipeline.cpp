// The 3D pipeline of the commands: read the solids of a file, compute their medial surfaces.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "cli/commands.hpp"
#include "core/errors.hpp"
#include "io/cad_face.hpp"
#include "io/solid_reader.hpp"

namespace medmesh::cli {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

bool is_solid_input(const std::string& path, bool has_face_tag) {
  const std::string ext = lower_extension(path);
  if (ext == ".stl" && has_face_tag)
    throw UsageError("--face chooses a planar face of a CAD file; " + path + " is an STL, read as a solid");
  if (ext == ".stl") return true;
  return !has_face_tag && is_cad_file(path);
}

std::string tag_list(const std::vector<int>& tags, std::size_t most) {
  std::ostringstream m;
  for (std::size_t i = 0; i < tags.size() && i < most; ++i) m << (i ? ", " : "") << tags[i];
  if (tags.size() > most) m << ", ... (" << tags.size() << " in all)";
  return m.str();
}

std::string count_text(double n) {
  if (std::isfinite(n) && std::fabs(n) < 1e12) return std::to_string(static_cast<long long>(n));
  std::ostringstream s;
  s << std::setprecision(2) << n;
  return s.str();
}

void check_sample_count(const std::string& path, const Solid& solid, double sample_step, bool force) {
  // A small step grows the run as its inverse square: refused before any run, as `mesh` refuses a
  // size that would make too many elements.
  const double n = estimated_boundary_samples(solid, sample_step);
  if (n <= kMaxMedialSamples || force) return;
  std::ostringstream m;
  m << path << ": ";
  if (sample_step > 0) m << "--sample-step " << sample_step;
  else m << "the default --sample-step (1% of the diagonal, " << default_sample_step(solid) << ")";
  m << " would take about " << count_text(n)
    << " boundary samples on solid " << solid.id << " (more than " << static_cast<long long>(kMaxMedialSamples)
    << ", about " << count_text(std::ceil(n * 3e3 / 1e9)) << " GB); use a larger step, or --force";
  throw InputError(m.str());
}

SolidRun run_solids(const std::string& path, const SolidRunOptions& options) {
  SolidRun run;
  const auto start = std::chrono::steady_clock::now();
  SolidReadOptions ro;
  ro.feature_angle = options.feature_angle;
  std::vector<Solid> solids;
  try {
    solids = read_solids(path, ro);
  } catch (const NoSolidError& e) {
    // A CAD file of planar faces but no solid: say how to get the medial axis of a face.
    std::vector<int> tags;
    if (is_cad_file(path)) {
      try {
        tags = planar_face_tags(path);
      } catch (...) {
      }
    }
    if (tags.empty()) throw;
    std::ostringstream m;
    m << e.what() << "; for the medial axis of a planar face choose it with --face TAG (planar faces: "
      << tag_list(tags) << ")";
    throw InputError(m.str());
  }
  if (solids.empty()) throw InputError(path + ": no solid in the file");
  run.seconds_read = seconds_since(start);
  for (const Solid& s : solids) check_sample_count(path, s, options.sample_step, options.force);
  for (std::size_t i = 0; i < solids.size(); ++i) {
    auto solid = std::make_shared<const Solid>(std::move(solids[i]));
    MedialSurfaceOptions mo;
    mo.sample_step = options.sample_step;
    auto printer = progress_printer(options.quiet);
    if (printer && solids.size() > 1) {
      const std::string prefix = "solid " + std::to_string(solid->id) + " (" + std::to_string(i + 1) + " of " +
                                 std::to_string(solids.size()) + "): ";
      mo.progress = [printer, prefix](const std::string& stage, double f) { printer(prefix + stage, f); };
    } else {
      mo.progress = printer;
    }
    MedialSurfaceStats stats;
    const auto t = std::chrono::steady_clock::now();
    MedialObject medial = compute_medial_surface(solid, mo, &stats);
    if (mo.progress) mo.progress("done", 1.0);  // closes the last stage's line if it ran long
    run.seconds_medial.push_back(seconds_since(t));
    if (!medial.solid) medial.solid = solid;
    medial.validate();
    run.medial.push_back(std::move(medial));
    run.stats.push_back(stats);
  }
  return run;
}

}  // namespace medmesh::cli
