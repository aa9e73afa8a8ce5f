// The medial axis of every planar face of the real parts in ../shared/models: invariants that any
// correct medial axis has, on faces this project was not written against.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <set>

#include "io/cad_face.hpp"
#include "medial/medial_axis_2d.hpp"
#include "support/medial_checks.hpp"
#include "toolkit/toolkit.hpp"

using namespace medmesh;

using medmesh::testing::count_components;

TEST(MedialCadFaces, EveryPlanarFaceOfTheSharedModels) {
  const std::filesystem::path dir = std::filesystem::path(MEDMESH_SHARED_DIR) / "models";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  int faces = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".step") continue;
    const std::string file = entry.path().string();
    for (int tag : planar_face_tags(file)) {
      const std::string what = entry.path().filename().string() + " face " + std::to_string(tag);
      auto face = std::make_shared<const Face>(read_cad_face(file, tag));
      MedialObject mo = compute_medial_axis_2d(face);
      ASSERT_NO_THROW(mo.validate()) << what;
      ++faces;
      const double diag = face->diagonal();
      EXPECT_EQ(count_components(mo), 1) << what;
      const int holes = static_cast<int>(face->loops.size()) - 1;
      EXPECT_EQ(static_cast<int>(mo.edges.size()) - static_cast<int>(mo.vertices.size()) + 1, holes) << what;
      for (std::size_t vi = 0; vi < mo.vertices.size(); ++vi) {
        const MedialVertex& v = mo.vertices[vi];
        EXPECT_TRUE(face->contains(v.point.xy())) << what << " vertex " << vi;
        EXPECT_NEAR(face->closest_boundary(v.point.xy()).distance, v.radius, 1e-6 * diag) << what << " vertex " << vi;
        EXPECT_FALSE(v.defining.empty()) << what << " vertex " << vi;
      }
      for (std::size_t ei = 0; ei < mo.edges.size(); ++ei)
        for (const MedialSample& s : toolkit::resample(mo, static_cast<int>(ei), 0.01 * diag)) {
          EXPECT_TRUE(face->contains(s.p.xy())) << what << " edge " << ei;
          EXPECT_NEAR(face->closest_boundary(s.p.xy()).distance, s.r, 1e-6 * diag) << what << " edge " << ei;
        }
    }
  }
  EXPECT_GT(faces, 50);
}
