#include "core/sim/obj_loader.h"

#include <string>

#include "core/sim/head_model.h"
#include "gtest/gtest.h"

namespace headtrack::sim {
namespace {

const char kScanPath[] = HEADTRACK_SHARED_DIR "/data/head-scan/lee-perry-smith-bust.obj";

TEST(SimObjLoader, ParsesTrianglesQuadsAndSlashedIndices) {
  auto mesh = ParseObj("# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                       "f 1/1/1 2/2/2 3/3/3 4/4/4\nvn 0 0 1\nf -1 -2 -3\n",
                       "quad.obj");
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(mesh->vertices.size(), 4u);
  ASSERT_EQ(mesh->triangles.size(), 3u);
  EXPECT_EQ(mesh->triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(mesh->triangles[2], (std::array<int, 3>{3, 2, 1}));
}

TEST(SimObjLoader, RejectsAnOutOfRangeIndexNamingTheFileAndLine) {
  auto mesh = ParseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n", "bad.obj");
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(mesh.status().message().find("bad.obj:4"), std::string::npos) << mesh.status();
}

TEST(SimObjLoader, RejectsMalformedVerticesFacesAndEmptyFiles) {
  EXPECT_EQ(ParseObj("v 0 zero 0\n", "a.obj").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseObj("v 0 0 0\nv 1 0 0\nf 1 2\n", "b.obj").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "c.obj").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseObj("v 0 0 0\n", "d.obj").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(SimObjLoader, RejectsVerticesThatAreNotFiniteOrLieBeyondAKilometre) {
  const std::string faces = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_TRUE(ParseObj(faces, "ok.obj").ok());
  for (const char* v : {"nan", "inf", "-1e30", "1001"}) {
    const auto m = ParseObj(std::string("v 0 ") + v + " 0\n" + faces, "bad.obj");
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << v;
    EXPECT_NE(m.status().message().find("bad.obj"), std::string::npos) << m.status();
  }
}

TEST(SimObjLoader, ReportsNotFoundForAMissingFile) {
  EXPECT_EQ(LoadObj("/nonexistent/dir/head.obj").status().code(), absl::StatusCode::kNotFound);
}

TEST(SimObjLoader, LoadsTheSharedHeadScanAndCutsItBelowTheChin) {
  auto scan = LoadObj(kScanPath);
  if (!scan.ok() && scan.status().code() == absl::StatusCode::kNotFound) {
    GTEST_SKIP() << "shared head scan not present at " << kScanPath;
  }
  ASSERT_TRUE(scan.ok()) << scan.status();
  EXPECT_EQ(scan->vertices.size(), 8838u);
  EXPECT_EQ(scan->triangles.size(), 17672u);
  auto head = HeadModelFromScan(*scan, ScanCutOptions(), 1.0, 0.5);
  ASSERT_TRUE(head.ok()) << head.status();
  EXPECT_LT(head->mesh.triangles.size(), scan->triangles.size());
  const Bounds3 b = ComputeBounds(head->mesh);
  // Chin to crown ~0.19-0.2 m, breadth ~0.16 m (no shoulders left), centred on the origin.
  EXPECT_NEAR(b.max.y() - b.min.y(), 0.195, 0.02);
  EXPECT_LT(b.max.x() - b.min.x(), 0.19);
  EXPECT_NEAR(b.center().norm(), 0.0, 1e-4);
}

}  // namespace
}  // namespace headtrack::sim
