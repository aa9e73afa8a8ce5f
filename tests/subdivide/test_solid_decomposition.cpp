// The medial decomposition of solids into kernels (issue 5, items 1-2; subdivide/solid_decomposition.hpp)
// on parts generated with Gmsh's OCC API and on the shared models: the invariants of a KernelModel
// (volumes sum to the solid's, every input face is covered by the kernel faces mapped to it, every
// cut face is shared by exactly two kernels) and the regions isolated on each part.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include "core/errors.hpp"
#include "io/solid_reader.hpp"
#include "medial/medial_surface_3d.hpp"
#include "subdivide/occ_cuts.hpp"
#include "subdivide/solid_decomposition.hpp"
#include "support/test_solids.hpp"

namespace {

using namespace medmesh;
using namespace medmesh::subdivide;
namespace fs = std::filesystem;

Solid read_one(const std::string& path) {
  std::vector<Solid> s = read_solids(path);
  EXPECT_EQ(s.size(), 1u);
  return std::move(s.front());
}

// The planar face of `s` all of whose boundary nodes have coordinate `axis` equal to `value`;
// -1 if none or several.
int face_on_plane(const Solid& s, int axis, double value) {
  std::map<int, bool> all_on;
  for (std::size_t t = 0; t < s.boundary.triangles.size(); ++t) {
    const int f = s.boundary.triangle_face[t];
    bool on = true;
    for (int v : s.boundary.triangles[t]) {
      const Vec3& p = s.boundary.nodes[v];
      const double c = axis == 0 ? p.x : axis == 1 ? p.y : p.z;
      on = on && std::abs(c - value) < 1e-9;
    }
    auto it = all_on.find(f);
    all_on[f] = (it == all_on.end() ? true : it->second) && on;
  }
  int found = -1;
  for (const auto& [f, on] : all_on)
    if (on) {
      if (found >= 0) return -1;
      found = f;
    }
  return found;
}

// The invariants every KernelModel must satisfy; returns the kernels read back.
std::vector<Solid> check_model(const Solid& solid, const KernelModel& km) {
  EXPECT_FALSE(km.kernels.empty());
  EXPECT_EQ(km.solid_id, solid.id);
  EXPECT_NEAR(km.solid_volume, solid.volume, 1e-12 * solid.volume);
  double sum = 0;
  for (const auto& k : km.kernels) {
    EXPECT_GT(k.volume_value, 0);
    sum += k.volume_value;
  }
  EXPECT_NEAR(sum, solid.volume, 1e-6 * solid.volume);
  std::vector<Solid> ks = read_solids(km.brep_path);
  EXPECT_EQ(ks.size(), km.kernels.size());
  std::map<int, int> uses;                // kernel face -> number of kernels it bounds
  std::map<int, double> area;             // kernel face -> area
  for (std::size_t i = 0; i < ks.size() && i < km.kernels.size(); ++i) {
    EXPECT_EQ(ks[i].id, km.kernels[i].volume);
    EXPECT_NEAR(ks[i].volume, km.kernels[i].volume_value, 1e-9 * solid.volume);
    for (const SolidFace& f : ks[i].faces) {
      ++uses[f.id];
      area[f.id] = f.area;
    }
  }
  std::map<int, double> covered;  // input face -> area of the kernel faces on it
  for (const auto& [f, n] : uses) {
    auto it = km.original_face.find(f);
    if (it == km.original_face.end()) {
      EXPECT_EQ(n, 2) << "cut face " << f << " bounds " << n << " kernels";
    } else {
      EXPECT_EQ(n, 1) << "face " << f << " on input face " << it->second << " bounds " << n << " kernels";
      covered[it->second] += area[f];
    }
  }
  for (const SolidFace& f : solid.faces) EXPECT_NEAR(covered[f.id], f.area, 1e-6 * f.area) << "input face " << f.id;
  return ks;
}

double hex_share(const KernelModel& km) {
  double hex = 0, all = 0;
  for (const auto& k : km.kernels) {
    all += k.volume_value;
    if (k.scheme != KernelScheme::Tet) hex += k.volume_value;
  }
  return hex / all;
}

bool has_sweep_between(const KernelModel& km, int a, int b) {
  for (const auto& k : km.kernels)
    if (k.scheme == KernelScheme::Sweep &&
        ((k.source_face == a && k.target_face == b) || (k.source_face == b && k.target_face == a)))
      return true;
  return false;
}

struct Cleanup {
  std::string path;
  ~Cleanup() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

TEST(SolidDecomposition, PlateIsOneSweepKernelWithoutCuts) {
  const Solid s = read_one(test::box_step(4, 3, 0.5));
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_TRUE(rep.whole_sweep);
  EXPECT_EQ(rep.cuts_planned, 0);
  ASSERT_EQ(km.kernels.size(), 1u);
  EXPECT_EQ(km.kernels[0].scheme, KernelScheme::Sweep);
  EXPECT_EQ(km.kernels[0].name, "kernel 1 (sweep)");
  EXPECT_EQ(km.original_face.size(), 6u);
  EXPECT_TRUE(rep.fallback_reason.empty());
}

TEST(SolidDecomposition, UncutSolidNeedsNoBrepWhenTheCallerMeshesItItself) {
  // A box 4 x 3 x 2 with edges rounded by 0.3: no sweep, no thin region, nothing to cut. By default
  // the model is the whole solid as one tet kernel with its BREP (for `subdivide`); with
  // whole_when_uncut false there is no kernel and no file (`mesh` gives the solid tets itself).
  const Solid s = read_one(test::rounded_box_step(4, 3, 2, 0.3));
  DecompositionReport rep;
  const KernelModel whole = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{whole.brep_path};
  EXPECT_EQ(rep.cuts_planned, 0);
  EXPECT_FALSE(rep.whole_sweep);
  ASSERT_EQ(whole.kernels.size(), 1u);
  EXPECT_EQ(whole.kernels[0].scheme, KernelScheme::Tet);
  EXPECT_TRUE(fs::exists(whole.brep_path));
  check_model(s, whole);

  DecompositionOptions o;
  o.whole_when_uncut = false;
  DecompositionReport rep2;
  const KernelModel none = decompose_solid(s, o, &rep2);
  Cleanup c2{none.brep_path};
  EXPECT_EQ(rep2.cuts_planned, 0);
  EXPECT_TRUE(none.kernels.empty());
  EXPECT_FALSE(fs::exists(none.brep_path));
  EXPECT_TRUE(rep2.fallback_reason.empty());
  EXPECT_EQ(rep2.regions.size(), rep.regions.size());
}

// i18o_s22 at `mesh`'s medial step for its size (diagonal / 25), read and its medial surface computed
// once for the tests below.
class I18oAtMeshStep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path p = fs::path(MEDMESH_SHARED_DIR) / "models" / "i18o_s22.step";
    if (!fs::exists(p)) return;
    solid_ = std::make_shared<const Solid>(read_one(p.string()));
    MedialSurfaceOptions mo;
    mo.sample_step = 0.02 * solid_->diagonal();
    medial_ = std::make_shared<const MedialObject>(compute_medial_surface(solid_, mo));
  }
  static void TearDownTestSuite() { medial_.reset(), solid_.reset(); }
  void SetUp() override {
    if (!solid_) GTEST_SKIP() << "no shared model i18o_s22.step";
  }
  DecompositionOptions options() const {
    DecompositionOptions o;
    o.sample_step = 0.02 * solid_->diagonal();
    return o;
  }
  static inline std::shared_ptr<const Solid> solid_;
  static inline std::shared_ptr<const MedialObject> medial_;
};

TEST_F(I18oAtMeshStep, CutsThatSplitNothingLeaveNoKernelWhenTheCallerMeshesItItself) {
  // Its cuts not trimmed: thin regions are found and cuts planned, but each cut runs on past its
  // region and is dropped, and the fragment leaves the solid in one piece. By default the model is
  // that piece (read back, one tet kernel); with whole_when_uncut false it is not read back: no
  // kernel, no file, and the report says why (the rest of the report as before).
  const Solid& s = *solid_;
  DecompositionOptions o = options();
  o.trim_cuts = false;
  DecompositionReport rep;
  const KernelModel whole = decompose_solid(s, *medial_, o, &rep);
  Cleanup c{whole.brep_path};
  ASSERT_GT(rep.cuts_planned, 0);
  EXPECT_EQ(rep.cuts_applied, 0);
  ASSERT_EQ(whole.kernels.size(), 1u);
  EXPECT_EQ(whole.kernels[0].scheme, KernelScheme::Tet);
  EXPECT_NEAR(whole.kernels[0].volume_value, s.volume, 1e-6 * s.volume);

  o.whole_when_uncut = false;
  DecompositionReport rep2;
  const KernelModel none = decompose_solid(s, *medial_, o, &rep2);
  Cleanup c2{none.brep_path};
  EXPECT_TRUE(none.kernels.empty());
  EXPECT_FALSE(fs::exists(none.brep_path));
  EXPECT_EQ(rep2.fallback_reason, "the planned cuts split nothing");
  EXPECT_EQ(rep2.cuts_planned, rep.cuts_planned);
  EXPECT_EQ(rep2.cuts_applied, 0);
  EXPECT_EQ(rep2.regions.size(), rep.regions.size());
  EXPECT_EQ(rep2.junction_caps, 0);
}

TEST_F(I18oAtMeshStep, CutsRunningPastTheirRegionAreTrimmedToIt) {
  // With trim_cuts (the default): the three cuts round the wall between faces 3 and 21 (planes
  // z = 55, z = 66, y = -42 across x in [0, 12]) each run on into the flange at y < -48, where they
  // are slits; their pieces between the others split the wall's box off, and it is a sweep.
  const Solid& s = *solid_;
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, *medial_, options(), &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_EQ(rep.cuts_planned, 3);
  EXPECT_EQ(rep.cuts_applied, 3);
  EXPECT_EQ(rep.cuts_trimmed, 3);
  ASSERT_EQ(km.kernels.size(), 2u);
  const SolidKernel* sweep = nullptr;
  for (const auto& k : km.kernels)
    if (k.scheme == KernelScheme::Sweep) sweep = &k;
  ASSERT_NE(sweep, nullptr);
  EXPECT_NEAR(sweep->volume_value, 12.0 * 42 * 11, 1e-6 * 12 * 42 * 11);  // x 0..12, y -42..0, z 55..66
  EXPECT_LE(rep.volume_error, 1e-6);
}

TEST(SolidDecomposition, PlateWithBossHasItsThinRegionIsolated) {
  const Solid s = read_one(test::thin_plate_with_boss_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_FALSE(rep.whole_sweep);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  const int bottom = face_on_plane(s, 2, 0), top = face_on_plane(s, 2, 0.5);
  ASSERT_GE(bottom, 0);
  ASSERT_GE(top, 0);
  bool thin = false;
  for (const auto& r : rep.regions)
    if (std::set<int>{r.face_a, r.face_b} == std::set<int>{bottom, top}) {
      thin = r.thin;
      EXPECT_GT(r.cuts, 0);
      EXPECT_NEAR(r.thickness, 0.5, 1e-9);
    }
  EXPECT_TRUE(thin);
  EXPECT_GE(km.kernels.size(), 2u);
  EXPECT_GE(rep.cuts_applied, 1);
  ASSERT_TRUE(has_sweep_between(km, bottom, top));
  // The plate kernel (the largest) lies around the boss: its volume is the plate's less a disc
  // around the boss; the rest is the boss and its foot, capped where the boss meets the plate, so
  // both pieces are sweeps too.
  const double plate = 8 * 6 * 0.5, boss = M_PI * 1.5;
  const SolidKernel* largest = nullptr;
  for (const auto& k : km.kernels)
    if (!largest || k.volume_value > largest->volume_value) largest = &k;
  ASSERT_TRUE(largest);
  EXPECT_EQ(largest->scheme, KernelScheme::Sweep);
  EXPECT_LT(largest->volume_value, plate - M_PI * 0.5);
  EXPECT_GT(largest->volume_value, 0.5 * plate);
  EXPECT_GE(largest->medial_face, 0);
  double rest = 0;
  for (const auto& k : km.kernels)
    if (&k != largest) rest += k.volume_value;
  EXPECT_GT(rest, boss);  // the boss and its foot
  EXPECT_EQ(rep.junction_caps, 1);
  EXPECT_EQ(km.kernels.size(), 3u);
  // The rim round the boss is offset into a circle: the cut is a cylinder (not a spline surface),
  // of radius between the boss's (1) and the boss's plus the plate's thickness.
  int cylinders = 0;
  for (const Solid& k : read_solids(km.brep_path))
    for (const SolidFace& f : k.faces)
      if (f.kind == SurfaceKind::Cylinder && !km.original_face.count(f.id)) {
        ++cylinders;
        double r = 0;
        for (std::size_t t = 0; t < k.boundary.triangles.size(); ++t)
          if (k.boundary.triangle_face[t] == f.id) {
            const Vec3 p = k.boundary.nodes[static_cast<std::size_t>(k.boundary.triangles[t][0])];
            r = std::hypot(p.x - 4, p.y - 3);
          }
        EXPECT_GT(r, 1.0 + 1e-3);
        EXPECT_LT(r, 1.5 + 1e-3);
      }
  EXPECT_GE(cylinders, 1);
  for (const auto& k : km.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
}

// A cap over the loop where a tube meets a plate (the disc of the tube's outer circle) lies partly on
// the plate's own face inside the tube. That piece is the solid's boundary, with one volume on one
// side as a slit has: the cap must still count as splitting the solid, not be dropped.
TEST(OccCuts, CapPartlyOnTheBoundaryIsAppliedNotDropped) {
  const std::string step = test::tube_between_plates_step();
  const Solid s = read_one(step);
  CutSheet cap;
  cap.cap_curves = {{6, 0, 2}};  // the circle of radius 6 at z = 2
  const std::string out = (fs::temp_directory_path() / "medmesh_cap_on_boundary.brep").string();
  Cleanup c{out};
  const FragmentResult fr = fragment_solid(step, s.id, {cap}, out);
  EXPECT_TRUE(fr.dropped_cuts.empty());
  ASSERT_EQ(fr.applied_cuts, std::vector<int>{0});
  EXPECT_EQ(fr.volumes, 2);  // the lower plate, and the tube with the upper plate
  const std::vector<Solid> pieces = read_solids(out);
  ASSERT_EQ(pieces.size(), 2u);
  const double lower = 40 * 40 * 2;
  EXPECT_NEAR(std::min(pieces[0].volume, pieces[1].volume), lower, 1e-6 * lower);
  EXPECT_NEAR(pieces[0].volume + pieces[1].volume, s.volume, 1e-6 * s.volume);
  // The disc of the inner circle lies on the plate's face alone: it splits nothing.
  CutSheet inner;
  inner.cap_curves = {{5, 0, 2}};
  const FragmentResult none = fragment_solid(step, s.id, {inner}, out);
  EXPECT_TRUE(none.applied_cuts.empty());
  EXPECT_TRUE(none.dropped_cuts.empty());
  EXPECT_EQ(none.volumes, 1);
}

// An L bracket (legs 0.5 thick: the base x in [0, 4], z in [0, 0.5]; the upright x in [0, 0.5] up to
// z = 3; 2 wide in y). Cut b, the plane z = 1.5 across the upright, splits its top off; cut a, the
// plane y = 1 across the upright from z = 0.25 up, splits that top in two, but below b it is a slit
// (the body joins round its lower edge). Trimmed, a keeps its upper piece: 3 volumes; not trimmed,
// a is dropped: 2.
TEST(OccCuts, CutRunningPastItsRegionKeepsThePiecesThatSplit) {
  const std::string step = test::l_bracket_step(4, 3, 0.5, 2);
  const Solid s = read_one(step);
  CutSheet a, b;
  a.straight = true;
  a.directrix = {{-0.25, 1, 0.25}, {-0.25, 1, 3.5}};
  a.extrusion = {1, 0, 0};
  b.straight = true;
  b.directrix = {{-0.25, -0.5, 1.5}, {-0.25, 2.5, 1.5}};
  b.extrusion = {1, 0, 0};
  const std::string out = (fs::temp_directory_path() / ("medmesh_trim_" + std::to_string(::getpid()) + ".brep")).string();
  Cleanup c{out};
  const FragmentResult fr = fragment_solid(step, s.id, {a, b}, out);
  EXPECT_EQ(fr.volumes, 3);
  EXPECT_EQ(fr.applied_cuts, (std::vector<int>{0, 1}));
  EXPECT_EQ(fr.trimmed_cuts, std::vector<int>{0});
  EXPECT_TRUE(fr.dropped_cuts.empty());
  std::vector<double> v;
  for (const Solid& k : read_solids(out)) v.push_back(k.volume);
  std::sort(v.begin(), v.end());
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(v[0], 0.75, 1e-6);  // the two halves of the top, 0.5 x 1 x 1.5
  EXPECT_NEAR(v[1], 0.75, 1e-6);
  EXPECT_NEAR(v[0] + v[1] + v[2], s.volume, 1e-6 * s.volume);

  const FragmentResult whole = fragment_solid(step, s.id, {a, b}, out, 30, false);
  EXPECT_EQ(whole.volumes, 2);
  EXPECT_EQ(whole.applied_cuts, std::vector<int>{1});
  EXPECT_EQ(whole.dropped_cuts, std::vector<int>{0});
  EXPECT_TRUE(whole.trimmed_cuts.empty());
}

// Further fragments of the same file load its solid from a BREP written by the first one: the
// same results; a file rewritten under the same path is read again; the BREP is replaced, not
// piled up in the temporary directory.
TEST(OccCuts, RepeatedFragmentsOfAFileFollowItsContent) {
  const fs::path file = fs::temp_directory_path() / ("medmesh_fragment_again_" + std::to_string(::getpid()) + ".step");
  Cleanup c_file{file.string()};
  const std::string out = (fs::temp_directory_path() / ("medmesh_fragment_again_" + std::to_string(::getpid()) + ".brep")).string();
  Cleanup c_out{out};
  CutSheet across;  // the plane x = 3 over the box's section
  across.directrix = {{3, -1, -1}, {3, 5, -1}};
  across.straight = true;
  across.extrusion = {0, 0, 3};
  auto occ_files = [] {
    int n = 0;
    const std::string prefix = "medmesh-occ-" + std::to_string(::getpid()) + "-";
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      n += e.path().filename().string().rfind(prefix, 0) == 0;
    return n;
  };
  fs::copy_file(test::box_step(4, 3, 1), file, fs::copy_options::overwrite_existing);
  const FragmentResult first = fragment_solid(file.string(), 1, {across}, out);
  EXPECT_EQ(first.volumes, 2);
  EXPECT_EQ(first.applied_cuts, std::vector<int>{0});
  std::vector<Solid> pieces = read_solids(out);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_NEAR(std::min(pieces[0].volume, pieces[1].volume), 3.0, 1e-9);
  for (int again = 0; again < 2; ++again) {
    const FragmentResult fr = fragment_solid(file.string(), 1, {across}, out);
    EXPECT_EQ(fr.volumes, 2);
    EXPECT_EQ(fr.applied_cuts, first.applied_cuts);
    pieces = read_solids(out);
    ASSERT_EQ(pieces.size(), 2u);
    EXPECT_NEAR(std::min(pieces[0].volume, pieces[1].volume), 3.0, 1e-9);
  }
  EXPECT_LE(occ_files(), 1);
  // The same path, now a box 2 long: the plane x = 3 misses it.
  fs::copy_file(test::box_step(2, 3, 1), file, fs::copy_options::overwrite_existing);
  const FragmentResult shorter = fragment_solid(file.string(), 1, {across}, out);
  EXPECT_EQ(shorter.volumes, 1);
  EXPECT_TRUE(shorter.applied_cuts.empty());
  pieces = read_solids(out);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_NEAR(pieces[0].volume, 6.0, 1e-9);
  EXPECT_LE(occ_files(), 1);
}

// A fragment past its time limit throws TimeLimitError and writes no file; a decomposition whose
// first fragment runs out of time keeps the solid whole, says why, and tries no more.
TEST(OccCuts, FragmentPastItsTimeLimitIsATimeLimitError) {
  const std::string step = test::thin_plate_with_boss_step();
  const Solid s = read_one(step);
  CutSheet across;
  across.directrix = {{-100, 0.5, -100}, {100, 0.5, -100}};
  across.straight = true;
  across.extrusion = {0, 0, 200};
  const std::string out = (fs::temp_directory_path() / ("medmesh_time_limit_" + std::to_string(::getpid()) + ".brep")).string();
  Cleanup c{out};
  EXPECT_THROW(fragment_solid(step, s.id, {across}, out, 1e-4), TimeLimitError);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THROW(fragment_solid(step, s.id, {across}, out, 0), InvalidArgument);
  EXPECT_NO_THROW(fragment_solid(step, s.id, {across}, out, 60));
  EXPECT_TRUE(fs::exists(out));

  const MedialObject medial = compute_medial_surface(std::make_shared<Solid>(s));
  DecompositionOptions quick;
  quick.fragment_time_limit = 1e-4;
  DecompositionReport rep;
  const KernelModel km = decompose_solid(s, medial, quick, &rep);
  Cleanup c_km{km.brep_path};
  EXPECT_GT(rep.cuts_planned, 0);
  EXPECT_EQ(rep.cuts_applied, 0);
  EXPECT_NE(rep.fallback_reason.find("did not finish in"), std::string::npos) << rep.fallback_reason;
  ASSERT_EQ(km.kernels.size(), 1u);  // whole (whole_when_uncut): no cut
  EXPECT_EQ(km.kernels[0].scheme, KernelScheme::Tet);
  quick.fragment_time_limit = 0;
  EXPECT_THROW(decompose_solid(s, medial, quick, &rep), InvalidArgument);
}

// The tube's feet on both plates are capped on the plates' faces: every kernel is a sweep (the
// junctions were tet kernels while each cap counted as a slit).
TEST(SolidDecomposition, TubeBetweenPlatesHasItsFeetCapped) {
  const Solid s = read_one(test::tube_between_plates_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  EXPECT_EQ(rep.junction_caps, 2);  // one per plate: the tube's outer circle
  for (const auto& k : km.kernels) EXPECT_NE(k.scheme, KernelScheme::Tet) << k.name;
  EXPECT_DOUBLE_EQ(hex_share(km), 1.0);
}

// The feet cuts of an open tray's four walls (one radius above the floor) lie in one plane and
// overlap at the corners; their union is a ring, merged into one section with a hole (cut one by
// one they left strips 0.1 wide on the walls' feet). The floor's rim is a closed loop whose cap lies
// on the floor itself: the section across the walls at the floor's plane (its piece over the floor
// on the boundary) cuts them from the floor's frame instead. Every kernel is then a sweep.
TEST(SolidDecomposition, OpenTrayIsCutIntoSweeps) {
  const Solid s = read_one(test::open_box_tray_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  const std::vector<Solid> ks = check_model(s, km);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  EXPECT_NE(std::find(rep.notes.begin(), rep.notes.end(), "4 coplanar cuts merged into 1 section"), rep.notes.end());
  EXPECT_GE(rep.junction_caps, 1);
  for (const auto& k : km.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
  EXPECT_DOUBLE_EQ(hex_share(km), 1.0);
  // The walls' kernel (the one reaching the rim, z = 20) has one face in the plane of its bottom.
  const Solid* walls = nullptr;
  for (const Solid& k : ks)
    for (const Vec3& p : k.boundary.nodes)
      if (p.z > 20 - 1e-9) walls = &k;
  ASSERT_TRUE(walls);
  double bottom = INFINITY;
  for (const Vec3& p : walls->boundary.nodes) bottom = std::min(bottom, p.z);
  int at_bottom = 0;
  for (const SolidFace& f : walls->faces) {
    bool on = true;
    for (std::size_t t = 0; t < walls->boundary.triangles.size(); ++t)
      if (walls->boundary.triangle_face[t] == f.id)
        for (int v : walls->boundary.triangles[t]) on = on && std::abs(walls->boundary.nodes[v].z - bottom) < 1e-9;
    at_bottom += on;
  }
  EXPECT_EQ(at_bottom, 1);
}

TEST(SolidDecomposition, TJunctionWithShortUprightIsCutIntoSweeps) {
  const Solid s = read_one(test::short_web_t_junction_step());
  DecompositionReport rep;
  DecompositionOptions o;
  o.thin_ratio = 0;  // every extruded region
  KernelModel km = decompose_solid(s, o, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_FALSE(rep.whole_sweep);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  const int w0 = face_on_plane(s, 0, 2.8), w1 = face_on_plane(s, 0, 3.2);
  const int bottom = face_on_plane(s, 2, 0), top = face_on_plane(s, 2, 0.6);
  ASSERT_GE(w0, 0);
  ASSERT_GE(w1, 0);
  ASSERT_GE(bottom, 0);
  ASSERT_GE(top, 0);
  EXPECT_TRUE(has_sweep_between(km, w0, w1)) << "the upright is not isolated";
  EXPECT_TRUE(has_sweep_between(km, bottom, top)) << "the base is not isolated";
  EXPECT_GE(km.kernels.size(), 3u);
  EXPECT_GT(hex_share(km), 0.5);
}

TEST(SolidDecomposition, LOfTwoThicknessesIsCutIntoSweeps) {
  const Solid s = read_one(test::two_thickness_l_step());
  DecompositionReport rep;
  DecompositionOptions o;
  o.thin_ratio = 0;
  KernelModel km = decompose_solid(s, o, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  const int u0 = face_on_plane(s, 0, 0), u1 = face_on_plane(s, 0, 1);
  const int bottom = face_on_plane(s, 2, 0), top = face_on_plane(s, 2, 0.5);
  ASSERT_GE(u1, 0);
  ASSERT_GE(bottom, 0);
  ASSERT_GE(top, 0);
  (void)u0;  // x = 0 holds the upright's outer wall and the base's end: one face
  EXPECT_TRUE(has_sweep_between(km, bottom, top)) << "the base is not isolated";
  EXPECT_GE(km.kernels.size(), 2u);
  EXPECT_GT(hex_share(km), 0.5);
}

// The corner block of the L (the base's end with the upright's foot on it) has no closed rim on
// the base's top: the upright's outer walls run on into the base's. It is capped by the solid's
// section in the top's plane instead, and every kernel is a sweep.
TEST(SolidDecomposition, LCornerIsCappedByASection) {
  const Solid s = read_one(test::two_thickness_l_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_GE(rep.junction_caps, 1);
  EXPECT_NEAR(hex_share(km), 1.0, 1e-9);
  for (const auto& k : km.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
  // Without caps the corner block stays for tets.
  DecompositionOptions o;
  o.junction_caps = false;
  DecompositionReport rep2;
  KernelModel km2 = decompose_solid(s, o, &rep2);
  Cleanup c2{km2.brep_path};
  check_model(s, km2);
  EXPECT_EQ(rep2.junction_caps, 0);
  EXPECT_LT(hex_share(km2), 0.95);
}

// The cut faces of the kernels (on no input face) that lie in the plane z = `z`: id -> area.
std::map<int, double> cut_faces_at_z(const KernelModel& km, double z) {
  std::map<int, double> out;
  for (const Solid& k : read_solids(km.brep_path)) {
    std::map<int, bool> on;
    for (std::size_t t = 0; t < k.boundary.triangles.size(); ++t) {
      bool all = true;
      for (int v : k.boundary.triangles[t]) all = all && std::abs(k.boundary.nodes[static_cast<std::size_t>(v)].z - z) < 1e-9;
      const int f = k.boundary.triangle_face[t];
      on[f] = (on.count(f) ? on[f] : true) && all;
    }
    for (const SolidFace& f : k.faces)
      if (on[f.id] && !km.original_face.count(f.id)) out[f.id] = f.area;
  }
  return out;
}

// Two ribs crossing on a plate: each rib's foot is cut one radius above the plate (z = 0.75), the
// cut running on through the crossing and a little wider than its rib. Merged into one face, the
// feet's cut is the ribs' whole section there (no strips 0.025 wide imprinted by the other rib's
// cut). With junction caps (the default) the crossing is capped on the plate, and the feet cut is
// then left out: the ribs above the cap are one sweep. Every kernel is a sweep.
TEST(SolidDecomposition, CrossingRibsFeetCutIsOneFaceAndEveryKernelSweeps) {
  const auto s = std::make_shared<const Solid>(read_one(test::crossing_ribs_step(0.5)));
  const MedialObject medial = compute_medial_surface(s);
  DecompositionOptions no_caps;
  no_caps.junction_caps = false;
  DecompositionReport rep;
  KernelModel km = decompose_solid(*s, medial, no_caps, &rep);
  Cleanup c{km.brep_path};
  check_model(*s, km);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  EXPECT_GE(rep.merged_cuts, 2);
  EXPECT_EQ(rep.snapped_cuts, 0);
  const std::map<int, double> feet = cut_faces_at_z(km, 0.75);
  ASSERT_EQ(feet.size(), 1u);
  EXPECT_NEAR(feet.begin()->second, 2 * 5 * 0.5 - 0.5 * 0.5, 1e-6);  // the ribs' section
  // Each rib's cut on its own: the other rib's cut edges are imprinted on it, pieces 0.025 wide.
  DecompositionOptions apart = no_caps;
  apart.merge_coplanar_cuts = false;
  DecompositionReport rep2;
  KernelModel km2 = decompose_solid(*s, medial, apart, &rep2);
  Cleanup c2{km2.brep_path};
  check_model(*s, km2);
  EXPECT_EQ(rep2.merged_cuts, 0);
  EXPECT_GT(cut_faces_at_z(km2, 0.75).size(), 1u);
  // Capped: the plate round the crossing, the crossing's plug in the plate and the ribs on it.
  DecompositionReport rep3;
  KernelModel km3 = decompose_solid(*s, medial, DecompositionOptions{}, &rep3);
  Cleanup c3{km3.brep_path};
  check_model(*s, km3);
  EXPECT_GE(rep3.junction_caps, 1);
  EXPECT_TRUE(cut_faces_at_z(km3, 0.75).empty());
  const std::map<int, double> cap = cut_faces_at_z(km3, 0.5);
  ASSERT_EQ(cap.size(), 1u);
  EXPECT_NEAR(cap.begin()->second, 2 * 5 * 0.5 - 0.5 * 0.5, 1e-6);  // the ribs' footprint
  EXPECT_EQ(km3.kernels.size(), 3u);
  for (const auto& k : km3.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
  EXPECT_NEAR(hex_share(km3), 1.0, 1e-12);
}

// Crossing ribs of thickness 0.5 and 0.8: their feet cuts are at z = 0.75 and 0.9, each crossing
// the other rib; the thinner rib's cut is moved onto the thicker one's plane and merged with it.
TEST(SolidDecomposition, CrossingRibsOfTwoThicknessesShareOneFeetCut) {
  const auto s = std::make_shared<const Solid>(read_one(test::crossing_ribs_step(0.8)));
  const MedialObject medial = compute_medial_surface(s);
  DecompositionOptions no_caps;
  no_caps.junction_caps = false;
  DecompositionReport rep;
  KernelModel km = decompose_solid(*s, medial, no_caps, &rep);
  Cleanup c{km.brep_path};
  check_model(*s, km);
  EXPECT_GE(rep.snapped_cuts, 1);
  EXPECT_GE(rep.merged_cuts, 2);
  EXPECT_TRUE(cut_faces_at_z(km, 0.75).empty());
  const std::map<int, double> feet = cut_faces_at_z(km, 0.9);
  ASSERT_EQ(feet.size(), 1u);
  EXPECT_NEAR(feet.begin()->second, 5 * 0.5 + 5 * 0.8 - 0.5 * 0.8, 1e-6);
  DecompositionReport rep2;
  KernelModel km2 = decompose_solid(*s, medial, DecompositionOptions{}, &rep2);
  Cleanup c2{km2.brep_path};
  check_model(*s, km2);
  for (const auto& k : km2.kernels) EXPECT_EQ(k.scheme, KernelScheme::Sweep) << k.name;
  EXPECT_NEAR(hex_share(km2), 1.0, 1e-12);
}

TEST(SolidDecomposition, RibbedPlateWithHoleHasItsPlateIsolatedAroundBossesAndRib) {
  const Solid s = read_one(test::ribbed_plate_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  check_model(s, km);
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  const int bottom = face_on_plane(s, 2, 0), top = face_on_plane(s, 2, 0.6);
  ASSERT_GE(bottom, 0);
  ASSERT_GE(top, 0);
  ASSERT_TRUE(has_sweep_between(km, bottom, top));
  // The plate kernel keeps the through hole (an end: no cut around it) and leaves the bosses and
  // the rib with their feet: less than the plate's volume without hole, more than half of it.
  // (The largest such kernel: the plugs under the bosses and the rib are sweeps between those
  // planes too, once capped.)
  const double plate = 12 * 8 * 0.6 - M_PI * 0.25 * 0.6;
  const SolidKernel* largest = nullptr;
  for (const auto& k : km.kernels)
    if (k.source_face >= 0 && std::set<int>{k.source_face, k.target_face} == std::set<int>{bottom, top} &&
        (!largest || k.volume_value > largest->volume_value))
      largest = &k;
  ASSERT_TRUE(largest);
  EXPECT_LT(largest->volume_value, plate - 2 * M_PI * 0.64 * 0.6);
  EXPECT_GT(largest->volume_value, 0.5 * plate);
}

// OpenCASCADE's volume integration is off by up to 1e-4 on B-spline faces: this bracket's kernels
// sum 9.4e-5 below its own figure for the solid, and the cuts were refused at 1e-5 (all tets).
// Against the exact volume the kernels are 2.3e-5 off; the cuts now hold, and both plates sweep
// (their B-spline faces recognised as planes).
TEST(SolidDecomposition, HoleInAnLBracketDoesNotStopItsCuts) {
  const Solid s = read_one(test::l_bracket_with_hole_step());
  DecompositionReport rep;
  KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
  Cleanup c{km.brep_path};
  EXPECT_TRUE(rep.fallback_reason.empty()) << rep.fallback_reason;
  EXPECT_GT(rep.cuts_applied, 0);
  double sum = 0;
  for (const auto& k : km.kernels) sum += k.volume_value;
  const double exact = 21000 - 80 * M_PI;
  EXPECT_NEAR(sum, exact, 1e-4 * exact);
  EXPECT_NEAR(hex_share(km), 1.0, 1e-9);
}

TEST(SolidDecomposition, StlIsRefusedAsInputError) {
  Solid s = read_one(test::box_step(4, 3, 0.5));
  s.source = "part.stl";
  EXPECT_THROW(decompose_solid(s), InputError);
}

// Shared models: a subset here (the smallest), all of them in scripts/decompose_models.sh.
TEST(SolidDecomposition, SharedModelsDecomposeWithVolumesSumming) {
  const fs::path dir = fs::path(MEDMESH_SHARED_DIR) / "models";
  if (!fs::exists(dir)) GTEST_SKIP() << "no shared models";
  for (const char* name : {"s11o_cube_cyl.step", "i10o_simp.step"}) {
    const fs::path p = dir / name;
    if (!fs::exists(p)) continue;
    const auto t0 = std::chrono::steady_clock::now();
    for (const Solid& s : read_solids(p.string())) {
      DecompositionReport rep;
      KernelModel km = decompose_solid(s, DecompositionOptions{}, &rep);
      Cleanup c{km.brep_path};
      check_model(s, km);
      EXPECT_LE(rep.volume_error, 1e-6) << name;
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 60) << name;
  }
}

}  // namespace

namespace medmesh::subdivide {
namespace {

TEST(SolidDecomposition, SheetTaperWeighsTheRadiusByArea) {
  // A wall's sheet: a 10 x 10 grid of radius 1, and along one side a strip 0.1 wide of 4 rows of
  // nodes as dense again per row, where the radius rises to 2 (a rim, where one touch leaves its
  // face). More than half of the nodes, 1% of the area: the node percentiles give 0.5, the area ones 1.
  MedialFace f;
  auto node = [&](double x, double y, double r) {
    f.points.push_back({{x, y, 0}, r});
    return static_cast<int>(f.points.size() - 1);
  };
  std::vector<std::vector<int>> rows;
  for (int j = 0; j <= 10; ++j) {
    rows.emplace_back();
    for (int i = 0; i <= 10; ++i) rows.back().push_back(node(i, j, 1));
  }
  for (int j = 1; j <= 4; ++j) {  // the strip 10 < y <= 10.1
    rows.emplace_back();
    for (int i = 0; i <= 40; ++i) rows.back().push_back(node(i * 0.25, 10 + 0.025 * j, 2));
  }
  auto quad = [&](int a, int b, int c, int d) { f.triangles.push_back({a, b, c}), f.triangles.push_back({a, c, d}); };
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) quad(rows[j][i], rows[j][i + 1], rows[j + 1][i + 1], rows[j + 1][i]);
  for (int i = 0; i < 40; ++i)  // the last grid row to the first strip row: a fan per grid edge
    f.triangles.push_back({rows[10][i / 4], rows[11][i + 1], rows[11][i]});
  for (int i = 0; i < 10; ++i) f.triangles.push_back({rows[10][i], rows[10][i + 1], rows[11][4 * i + 4]});
  for (int j = 11; j < 14; ++j)
    for (int i = 0; i < 40; ++i) quad(rows[j][i], rows[j][i + 1], rows[j + 1][i + 1], rows[j + 1][i]);
  std::vector<double> r;
  for (const auto& p : f.points) r.push_back(p.r);
  std::sort(r.begin(), r.end());
  const double by_nodes = r[static_cast<std::size_t>(0.05 * (r.size() - 1))] / r[static_cast<std::size_t>(0.95 * (r.size() - 1))];
  EXPECT_DOUBLE_EQ(by_nodes, 0.5);
  EXPECT_DOUBLE_EQ(sheet_taper(f), 1.0);
  // A wedge's sheet, its radius growing across it: the same both ways, far below 1.
  for (auto& p : f.points) p.r = 1 + p.p.y;
  EXPECT_LT(sheet_taper(f), 0.2);
  EXPECT_EQ(sheet_taper(MedialFace{}), 0.0);
}

TEST(SolidDecomposition, ThinRegionPrefilterIsALowerBoundOfTheAspect) {
  // A thin plate with a boss can have a thin region; a cube and a box 4 x 3 x 2 cannot at the
  // default thin ratio (0.25): (t / 2) / sqrt(A) is 0.5 and >= 1 / sqrt(12) for their face pairs.
  // Whatever the prefilter says "no" to, decompose_solid leaves whole.
  // A tube of wall 0.2 has no close planar pair but coaxial cylinders ((t / 2) / sqrt(A) = 0.1 /
  // sqrt(2 pi 0.8 10) = 0.014), also with a slanted axis; a thick-walled short one does not (wall
  // 0.9: 0.45 / sqrt(2 pi 0.1 1) = 0.57).
  for (const auto& [path, expected] : {std::pair{test::thin_plate_with_boss_step(), true},
                                       std::pair{test::box_step(1, 1, 1), false},
                                       std::pair{test::box_step(4, 3, 2), false},
                                       std::pair{test::tube_step(1, 0.8, 10), true},
                                       std::pair{test::tube_step(1, 0.8, 10, 0.5, -2, 1, 2, 3), true},
                                       std::pair{test::tube_step(1, 0.1, 1), false}}) {
    auto solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u);
    EXPECT_EQ(may_have_thin_regions(solids[0]), expected) << path;
    DecompositionOptions every;
    every.thin_ratio = 0;
    EXPECT_TRUE(may_have_thin_regions(solids[0], every)) << path;
    if (!expected) {
      DecompositionReport rep;
      const KernelModel km = decompose_solid(solids[0], {}, &rep);
      EXPECT_EQ(km.kernels.size(), 1u) << path;
      std::error_code ec;
      std::filesystem::remove(km.brep_path, ec);
    }
  }
}

// The thinnest wall among the prefilter's pairs: the box 4 x 3 x 1's two large faces (1; its other
// pairs fail the bound), the tube's wall (0.2, no planar pair), nothing in a cube at the default
// ratio, and its side (1) when every pair counts (thin_ratio 0); finite exactly where the prefilter
// says yes.
TEST(SolidDecomposition, ThinnestCandidateWallIsThatOfTheThinPairs) {
  DecompositionOptions every;
  every.thin_ratio = 0;
  for (const auto& [path, wall, every_wall] :
       {std::tuple{test::box_step(4, 3, 1), 1.0, 1.0}, std::tuple{test::tube_step(1, 0.8, 10), 0.2, 0.2},
        std::tuple{test::box_step(1, 1, 1), double(INFINITY), 1.0}, std::tuple{test::box_step(4, 3, 2), double(INFINITY), 2.0}}) {
    auto solids = read_solids(path);
    ASSERT_EQ(solids.size(), 1u);
    const double t = thinnest_candidate_wall(solids[0]);
    if (std::isfinite(wall)) EXPECT_NEAR(t, wall, 1e-6) << path;
    else EXPECT_EQ(t, INFINITY) << path;
    EXPECT_EQ(std::isfinite(t), may_have_thin_regions(solids[0])) << path;
    EXPECT_NEAR(thinnest_candidate_wall(solids[0], every), every_wall, 1e-6) << path;
  }
}

}  // namespace
}  // namespace medmesh::subdivide
