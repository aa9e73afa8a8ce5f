// The Gmsh module medmesh_occ: cut faces built with Gmsh's OpenCASCADE API and applied with
// occ::fragment (see occ_cuts.hpp), and the STEP export of the kernels. Loaded by occ_cuts.cpp.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gmsh.h>

#include "core/errors.hpp"
#include "io/gmsh_session.hpp"
#include "subdivide/occ_backend.hpp"

namespace medmesh::subdivide {
namespace {

using namespace medmesh::gmsh_io;

int g_models = 0;

// A named model of its own for each step, removed afterwards, so that the models of the solid
// reader (made current again on demand) are left alone.
class ScratchModel {
 public:
  ScratchModel() {
    ensure_gmsh();
    gmsh::model::add("medmesh-occ-" + std::to_string(++g_models));
  }
  ~ScratchModel() {
    try {
      gmsh::model::remove();
    } catch (...) {
    }
  }
  ScratchModel(const ScratchModel&) = delete;
  ScratchModel& operator=(const ScratchModel&) = delete;
};

void import_quietly(const std::string& path) {
  gmsh::vectorpair out;
  QuietTerminal quiet;
  gmsh::model::occ::importShapes(path, out, false);
  gmsh::model::occ::synchronize();
}

std::vector<int> upward(int dim, int tag) {
  std::vector<int> up, down;
  gmsh::model::getAdjacencies(dim, tag, up, down);
  return up;
}

// Removes the faces, curves and points that bound nothing of higher dimension (the pieces of the
// cut faces outside the solid). Faces embedded in a volume are kept by OCC; the caller checks.
void remove_free_entities() {
  for (int dim = 2; dim >= 0; --dim) {
    gmsh::vectorpair ents, free;
    gmsh::model::getEntities(ents, dim);
    for (const auto& e : ents)
      if (upward(dim, e.second).empty()) free.push_back(e);
    if (!free.empty()) {
      gmsh::model::occ::remove(free, false);
      gmsh::model::occ::synchronize();
    }
  }
}

int add_point(const Vec3& p) { return gmsh::model::occ::addPoint(p.x, p.y, p.z); }

// The cut face of one sheet: its directrix as a line or spline, extruded.
gmsh::vectorpair build_cut(const CutSheet& c) {
  int curve = -1;
  if (c.straight || c.directrix.size() == 2) {
    curve = gmsh::model::occ::addLine(add_point(c.directrix.front()), add_point(c.directrix.back()));
  } else {
    std::vector<int> pts;
    for (const Vec3& p : c.directrix) pts.push_back(add_point(p));
    if (c.closed) pts.push_back(pts.front());  // same first and last tag: a periodic spline
    curve = gmsh::model::occ::addSpline(pts);
  }
  gmsh::vectorpair out, faces;
  gmsh::model::occ::extrude({{1, curve}}, c.extrusion.x, c.extrusion.y, c.extrusion.z, out);
  for (const auto& e : out)
    if (e.first == 2) faces.push_back(e);
  return faces;
}

void load_volume(const std::string& path, int volume) {
  import_quietly(path);
  gmsh::vectorpair vols, others;
  gmsh::model::getEntities(vols, 3);
  bool found = false;
  for (const auto& v : vols) (v.second == volume ? found = true : (others.push_back(v), false));
  if (!found) throw InputError(path + ": no volume " + std::to_string(volume));
  if (!others.empty()) {
    gmsh::model::occ::remove(others, true);
    gmsh::model::occ::synchronize();
  }
  remove_free_entities();
}

FragmentResult fragment_solid_impl(const std::string& cad_path, int volume, const std::vector<CutSheet>& cuts,
                                   const std::string& brep_out) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  check_file(cad_path);
  std::vector<int> active(cuts.size());
  for (std::size_t i = 0; i < cuts.size(); ++i) active[i] = static_cast<int>(i);
  FragmentResult result;
  std::string failure;
  // Each round drops the cuts that left a face inside a kernel; a cut that fails to build drops too.
  for (int round = 0; round < 12; ++round) {
    ScratchModel scratch;
    try {
      load_volume(cad_path, volume);
    } catch (...) {
      rethrow_as_input_error(cad_path, "cannot read the solid");
    }
    std::vector<int> dropped;
    try {
      gmsh::vectorpair tools;
      std::vector<int> tool_cut;  // cut index of each tool face
      for (int i : active) {
        gmsh::vectorpair f;
        try {
          f = build_cut(cuts[i]);
        } catch (...) {
          dropped.push_back(i);
          continue;
        }
        for (const auto& e : f) {
          tools.push_back(e);
          tool_cut.push_back(i);
        }
      }
      if (!dropped.empty()) {
        for (int i : dropped) result.dropped_cuts.push_back(i);
        std::erase_if(active, [&](int i) { return std::count(dropped.begin(), dropped.end(), i) > 0; });
        continue;
      }
      std::set<int> applied;
      if (!tools.empty()) {
        gmsh::vectorpair out;
        std::vector<gmsh::vectorpair> map;
        gmsh::model::occ::fragment({{3, volume}}, tools, out, map);
        gmsh::model::occ::synchronize();
        std::map<int, std::vector<int>> pieces;  // cut index -> face tags made from it
        for (std::size_t j = 0; j < tools.size() && j + 1 < map.size(); ++j)
          for (const auto& e : map[j + 1])
            if (e.first == 2) pieces[tool_cut[j]].push_back(e.second);
        remove_free_entities();
        gmsh::vectorpair faces;
        gmsh::model::getEntities(faces, 2);
        std::set<int> alive;
        for (const auto& f : faces) alive.insert(f.second);
        for (const auto& [cut, tags] : pieces) {
          bool inside = false, splits = false;
          for (int t : tags) {
            if (!alive.count(t)) continue;
            const std::size_t n = upward(2, t).size();
            if (n == 0 || n == 1) inside = true;  // embedded in a volume, or a slit on one side
            if (n == 2) splits = true;
          }
          if (inside) dropped.push_back(cut);
          else if (splits) applied.insert(cut);
        }
        std::sort(dropped.begin(), dropped.end());
        dropped.erase(std::unique(dropped.begin(), dropped.end()), dropped.end());
      }
      if (!dropped.empty()) {
        for (int i : dropped) result.dropped_cuts.push_back(i);
        std::erase_if(active, [&](int i) { return std::count(dropped.begin(), dropped.end(), i) > 0; });
        continue;
      }
      gmsh::vectorpair vols;
      gmsh::model::getEntities(vols, 3);
      result.volumes = static_cast<int>(vols.size());
      result.applied_cuts.assign(applied.begin(), applied.end());
      {
        QuietTerminal quiet;
        gmsh::write(brep_out);
      }
      std::sort(result.dropped_cuts.begin(), result.dropped_cuts.end());
      return result;
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      failure = one_line(e.what());
    } catch (const std::string& e) {
      failure = one_line(e);
    } catch (...) {
      failure = "unknown error";
    }
    throw InternalError("OpenCASCADE could not fragment the solid with the cuts (" + failure + ")");
  }
  throw InternalError("OpenCASCADE: the cuts kept leaving faces inside the kernels");
}

std::vector<int> write_step_impl(const std::string& brep_path, const std::string& step_out) {
  std::lock_guard<std::recursive_mutex> lock(gmsh_mutex());
  struct Centre {
    int tag;
    Vec3 c;
  };
  std::vector<Centre> centres;
  try {
    {
      ScratchModel scratch;
      import_quietly(brep_path);
      gmsh::vectorpair vols;
      gmsh::model::getEntities(vols, 3);
      for (const auto& v : vols) {
        double x, y, z;
        gmsh::model::occ::getCenterOfMass(3, v.second, x, y, z);
        centres.push_back({v.second, {x, y, z}});
      }
      QuietTerminal quiet;
      gmsh::write(step_out);
    }
    ScratchModel scratch;
    import_quietly(step_out);
    gmsh::vectorpair vols;
    gmsh::model::getEntities(vols, 3);
    std::vector<int> order(vols.size(), -1);
    for (std::size_t k = 0; k < vols.size(); ++k) {
      // OCC names the k-th product "... 1.k"; take k from the name when it is there.
      std::string name;
      gmsh::model::getEntityName(3, vols[k].second, name);
      std::size_t slot = k;
      const std::size_t dot = name.rfind('.');
      if (dot != std::string::npos) {
        try {
          slot = std::stoul(name.substr(dot + 1)) - 1;
        } catch (...) {
        }
      }
      if (slot >= order.size()) slot = k;
      double x, y, z;
      gmsh::model::occ::getCenterOfMass(3, vols[k].second, x, y, z);
      double best = INFINITY;
      for (const Centre& c : centres) {
        const double d = dist(c.c, Vec3{x, y, z});
        if (d < best) best = d, order[slot] = c.tag;
      }
    }
    return order;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InternalError("OpenCASCADE could not write the STEP file (" + one_line(e.what()) + ")");
  } catch (...) {
    throw InternalError("OpenCASCADE could not write the STEP file");
  }
}

const detail::OccBackend kBackend{&fragment_solid_impl, &write_step_impl};

}  // namespace
}  // namespace medmesh::subdivide

extern "C" __attribute__((visibility("default"))) const medmesh::subdivide::detail::OccBackend* medmesh_occ_backend() {
  return &medmesh::subdivide::kBackend;
}
