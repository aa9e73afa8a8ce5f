// The 2D medial axis is the same, bit for bit, whatever the number of OpenMP threads: the parallel
// refinement loops (node discs, edge geometry, vertex defining entities and touching points,
// primary flags) each write only their own item, so the thread count must not change any result.
#include <gtest/gtest.h>
#include <omp.h>

#include <memory>
#include <string>

#include "core/errors.hpp"
#include "geometry/face_validation.hpp"
#include "medial/medial_axis_2d.hpp"
#include "support/test_faces.hpp"

using namespace medmesh;
namespace tf = medmesh::testing;

namespace {

// Restores the OpenMP thread count on scope exit (a failed assertion returns early).
class ThreadCount {
 public:
  ThreadCount() : saved_(omp_get_max_threads()) {}
  ~ThreadCount() { omp_set_num_threads(saved_); }
  void set(int n) const { omp_set_num_threads(n); }

 private:
  int saved_;
};

MedialObject medial_with_threads(const FacePtr& face, int threads) {
  ThreadCount tc;
  tc.set(threads);
  return compute_medial_axis_2d(face);
}

// Exact (==) comparison of everything compute_medial_axis_2d produces.
void expect_identical(const MedialObject& a, const MedialObject& b, const std::string& what) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size()) << what;
  ASSERT_EQ(a.edges.size(), b.edges.size()) << what;
  EXPECT_EQ(a.tolerance, b.tolerance) << what;
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    const MedialVertex& u = a.vertices[i];
    const MedialVertex& v = b.vertices[i];
    ASSERT_EQ(u.point, v.point) << what << ": vertex " << i;
    ASSERT_EQ(u.radius, v.radius) << what << ": vertex " << i;
    ASSERT_EQ(u.defining, v.defining) << what << ": vertex " << i;
    ASSERT_EQ(u.edges, v.edges) << what << ": vertex " << i;
    ASSERT_EQ(u.touching.size(), v.touching.size()) << what << ": vertex " << i;
    for (std::size_t k = 0; k < u.touching.size(); ++k) {
      ASSERT_EQ(u.touching[k].entity, v.touching[k].entity) << what << ": vertex " << i;
      ASSERT_EQ(u.touching[k].point, v.touching[k].point) << what << ": vertex " << i;
      ASSERT_EQ(u.touching[k].parameter, v.touching[k].parameter) << what << ": vertex " << i;
    }
  }
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    const MedialEdge& e = a.edges[i];
    const MedialEdge& f = b.edges[i];
    ASSERT_EQ(e.v0, f.v0) << what << ": edge " << i;
    ASSERT_EQ(e.v1, f.v1) << what << ": edge " << i;
    ASSERT_EQ(e.primary, f.primary) << what << ": edge " << i;
    ASSERT_EQ(e.kind, f.kind) << what << ": edge " << i;
    ASSERT_EQ(e.defining, f.defining) << what << ": edge " << i;
    ASSERT_EQ(e.geometry.size(), f.geometry.size()) << what << ": edge " << i;
    for (std::size_t k = 0; k < e.geometry.size(); ++k) {
      ASSERT_EQ(e.geometry[k].p, f.geometry[k].p) << what << ": edge " << i << " sample " << k;
      ASSERT_EQ(e.geometry[k].r, f.geometry[k].r) << what << ": edge " << i << " sample " << k;
    }
  }
}

void check_face(Face f, const std::string& what) {
  auto face = std::make_shared<const Face>(std::move(f));
  MedialObject one = medial_with_threads(face, 1);
  ASSERT_FALSE(one.edges.empty()) << what;
  for (int threads : {2, 3}) {
    MedialObject many = medial_with_threads(face, threads);
    expect_identical(one, many, what + ", " + std::to_string(threads) + " threads against 1");
    if (::testing::Test::HasFatalFailure()) return;
  }
}

}  // namespace

// Large enough that every parallel loop is cut into many chunks (schedule(dynamic, 256..4096)).
TEST(MedialAxis2DThreads, StarPolygonSameOnOneTwoAndThreeThreads) {
  check_face(tf::star_polygon(30000, 7), "star polygon of 30000 segments");
}

// Arcs, holes and parabolic/conic edges exercise the other branches of the parallel loops.
TEST(MedialAxis2DThreads, RandomFacesWithArcsSameOnOneTwoAndThreeThreads) {
  int checked = 0;
  for (std::uint32_t seed = 201; seed <= 215; ++seed) {
    Face f = tf::random_face(seed, 3, true);
    try {
      validate_face(f);
    } catch (const InputError&) {
      continue;  // the generator made an invalid face: skip it
    }
    check_face(std::move(f), "random face with arcs " + std::to_string(seed));
    if (HasFatalFailure()) return;
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

TEST(MedialAxis2DThreads, AnnulusAndHolesSameOnOneTwoAndThreeThreads) {
  check_face(tf::annulus(1.0, 3.0, 24), "annulus");
  if (HasFatalFailure()) return;
  check_face(tf::rectangle_with_holes(12, 4, 3, 1), "rectangle with holes");
}
