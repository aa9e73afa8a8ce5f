// read_solids: CAD files go to the Gmsh module (io/cad_solid_gmsh.cpp, loaded on the first CAD
// file), STL files to the reader in io/stl_solid.cpp.
#include "io/solid_reader.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <list>
#include <mutex>

#include "core/errors.hpp"
#include "io/cad_backend.hpp"
#include "io/cad_face.hpp"
#include "io/input_file.hpp"
#include "io/stl_solid.hpp"

namespace medmesh {

namespace {
std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The solids of the last few reads, keyed by path, options and the file's bytes. The mesh
// pipeline reads the same kernels' BREP several times (the decomposition fills the kernels, plans
// the junction caps from them, the kernel mesher reads them again); each read triangulates every
// face with Gmsh, the largest cost of a decomposed part. The reader is deterministic, so a file
// whose bytes are unchanged gives the same solids: they are copied from here. A rewritten file
// (the same path with other bytes) is read again. Thread-safe.
class SolidCache {
 public:
  static SolidCache& instance() {
    static SolidCache c;
    return c;
  }
  bool find(const std::string& path, const SolidReadOptions& o, const std::string& bytes, std::vector<Solid>& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->path == path && same(it->options, o) && it->bytes == bytes) {
        entries_.splice(entries_.begin(), entries_, it);  // most recent first
        out = entries_.front().solids;
        return true;
      }
    return false;
  }
  void insert(const std::string& path, const SolidReadOptions& o, std::string bytes, const std::vector<Solid>& solids) {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.push_front({path, o, std::move(bytes), solids});
    if (entries_.size() > kEntries) entries_.pop_back();
  }

 private:
  // A few: the input (twice for tets, at two sizes), the kernels before and after a junction cap.
  static constexpr std::size_t kEntries = 4;
  struct Entry {
    std::string path;
    SolidReadOptions options;
    std::string bytes;
    std::vector<Solid> solids;
  };
  static bool same(const SolidReadOptions& a, const SolidReadOptions& b) {
    return a.feature_angle == b.feature_angle && a.mesh_size == b.mesh_size && a.absolute_mesh_size == b.absolute_mesh_size &&
           a.elements_per_circle == b.elements_per_circle && a.volume_tolerance == b.volume_tolerance &&
           a.min_elements_per_circle == b.min_elements_per_circle && a.sample_free_form == b.sample_free_form &&
           (a.mesher_processes == 1) == (b.mesher_processes == 1);  // all faces at once, or one at a time
  }
  std::mutex mutex_;
  std::list<Entry> entries_;
};

std::vector<Solid> read_uncached(const std::string& path, const SolidReadOptions& options) {
  if (lower_extension(path) == ".stl") {
    std::vector<Solid> out;
    out.push_back(read_stl_solid(path, options));
    return out;
  }
  return detail::cad_backend().read_cad_solids(path, options);
}
}  // namespace

void check_element_budget(const std::string& path, double volume, const SolidReadOptions& options) {
  if (!(options.element_size > 0) || !(options.max_elements > 0)) return;
  const double estimate = volume / (options.element_size * options.element_size * options.element_size);
  if (!(estimate > options.max_elements)) return;
  std::ostringstream m;
  m << path << ": element size " << options.element_size << " would give about " << std::setprecision(3) << estimate
    << " elements (more than " << std::fixed << std::setprecision(0) << options.max_elements << ")";
  throw ElementBudgetError(m.str(), estimate);
}

bool is_solid_file(const std::string& path) { return is_cad_file(path) || lower_extension(path) == ".stl"; }

std::vector<Solid> read_solids(const std::string& path, const SolidReadOptions& options) {
  if (!(options.feature_angle >= 0 && options.feature_angle <= 180))
    throw InvalidArgument("read_solids: feature_angle must be in [0, 180] degrees");
  if (!(options.mesh_size > 0 && options.mesh_size < 1e300))
    throw InvalidArgument("read_solids: mesh_size must be positive");
  if (!is_solid_file(path)) {
    std::string ext = lower_extension(path);
    throw InputError(path + ": unknown solid file extension " + (ext.empty() ? std::string("(none)") : "\"" + ext + "\"") +
                     " (expected .step, .stp, .brep, .brp, .igs, .iges or .stl)");
  }
  std::string bytes = read_input_file(path);  // missing, a directory, unreadable: before loading Gmsh
  std::vector<Solid> out;
  if (!SolidCache::instance().find(path, options, bytes, out)) {
    out = read_uncached(path, options);
    SolidCache::instance().insert(path, options, std::move(bytes), out);
  }
  // STL files and solids from the cache (a CAD file's first read checked before triangulating).
  double volume = 0;
  for (const Solid& s : out) volume += s.volume;
  check_element_budget(path, volume, options);
  return out;
}

}  // namespace medmesh
