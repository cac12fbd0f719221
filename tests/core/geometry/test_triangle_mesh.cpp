// Tests for core/geometry/triangle_mesh: loading (welded, in the file's frame), placing (scale,
// rotate, translate, mirroring keeps the outward orientation), and the errors of both.

#include "core/geometry/triangle_mesh.h"

#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;

// The message of the std::runtime_error `f` throws ("" and a failure if none).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return "";
}

class TriangleMeshTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteBoxStl(path("box.stl"), Vec3(0, 0, 0), Vec3(1, 2, 3)); }
  std::string path(const std::string& name) const { return (dir_.path() / name).string(); }

  testing::TempDir dir_{"tetherplan_mesh_"};
};

TEST_F(TriangleMeshTest, LoadsWeldedInItsOwnFrame) {
  const TriangleMesh mesh = LoadTriangleMesh(path("box.stl"));
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_TRUE(IsClosed(mesh));
  EXPECT_NEAR(SignedVolume(mesh), 6.0, 1e-12);
}

TEST_F(TriangleMeshTest, TransformScalesRotatesTranslatesAndKeepsOrientation) {
  const TriangleMesh file = LoadTriangleMesh(path("box.stl"));
  const Eigen::Matrix3d rotation = RotationFromRollPitchYaw(0.1, -0.2, 0.7);
  const Vec3 scale(2, -0.5, 3), translation(10, -20, 30);
  const TriangleMesh placed = TransformMesh(file, scale, rotation, translation);
  ASSERT_EQ(placed.vertices.size(), file.vertices.size());
  for (size_t i = 0; i < file.vertices.size(); ++i) {
    EXPECT_TRUE(placed.vertices[i].isApprox(
        rotation * file.vertices[i].cwiseProduct(scale) + translation, 1e-14));
  }
  // The mirrored box is still outward-oriented: volume 6 · |2 · −0.5 · 3|.
  EXPECT_TRUE(IsClosed(placed));
  EXPECT_NEAR(SignedVolume(placed), 18.0, 1e-9);
}

TEST_F(TriangleMeshTest, TransformThatOverflowsIsAnError) {
  const TriangleMesh file = LoadTriangleMesh(path("box.stl"));
  const std::string message = ErrorOf([&] {
    TransformMesh(file, Vec3::Constant(1e308), Eigen::Matrix3d::Identity(), Vec3::Zero());
  });
  EXPECT_NE(message.find("not finite"), std::string::npos) << message;
}

TEST_F(TriangleMeshTest, UnreadableFilesSayWhy) {
  std::filesystem::create_directories(path("dir"));
  ::mkfifo(path("fifo").c_str(), 0600);
  std::ofstream(path("garbage.stl")) << "solid x\nthis is not an STL\n";
  testing::WriteBinaryStl(path("empty.stl"), {});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {path("absent.stl"), "does not exist"},
      {path("dir"), "is a directory"},
      {path("fifo"), "is not a regular file (a FIFO)"},
      {"/dev/zero", "is not a regular file (a character device)"},
      {path("garbage.stl"), "cannot be read"},
      {path("empty.stl"), "no facets"},
  };
  for (const auto& [file, words] : cases) {
    const std::string message = ErrorOf([&] { LoadTriangleMesh(file); });
    EXPECT_NE(message.find("mesh '" + file + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace tetherplan
