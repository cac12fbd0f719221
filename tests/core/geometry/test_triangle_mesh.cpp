// Tests for core/geometry/triangle_mesh: loading (welded by position, in the file's frame, a
// Collada file's declared unit and up axis honoured), sanitising (degenerate triangles),
// placing (scale, rotate, translate, mirroring keeps the outward orientation), closedness, and
// the errors of loading and placing.

#include "core/geometry/triangle_mesh.h"

#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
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

// The box [0, 1] x [0, 2] x [0, 3] (file units) as 8 corners and 12 outward triangles.
const std::vector<Vec3> kBoxCorners = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {1, 2, 0},
                                       {0, 0, 3}, {1, 0, 3}, {0, 2, 3}, {1, 2, 3}};
const std::vector<Eigen::Vector3i> kBoxTriangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},
                                                    {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                                    {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};

// A Collada file of that box with the given <up_axis> and <unit meter>.
std::string BoxCollada(const std::string& up_axis, const std::string& meter) {
  std::ostringstream positions, indices;
  for (const Vec3& v : kBoxCorners) positions << v.x() << ' ' << v.y() << ' ' << v.z() << ' ';
  for (const Eigen::Vector3i& t : kBoxTriangles)
    indices << t[0] << ' ' << t[1] << ' ' << t[2] << ' ';
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter=")" +
         meter + R"("/><up_axis>)" + up_axis + R"(</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="24">)" +
         positions.str() + R"(</float_array>
      <technique_common><accessor source="#pa" count="8" stride="3"><param name="X" type="float"/>
        <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common>
    </source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>)" +
         indices.str() + R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

// The same box as an OBJ whose faces each have their own four corners and texture coordinates,
// as exporters write along texture seams.
std::string BoxObj() {
  std::ostringstream obj;
  obj << "vt 0 0\nvt 1 0\nvt 1 1\n";
  int next = 1;
  for (size_t t = 0; t < kBoxTriangles.size(); ++t) {
    for (int j = 0; j < 3; ++j) {
      const Vec3& v = kBoxCorners[kBoxTriangles[t][j]];
      obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    obj << "f " << next << "/1 " << next + 1 << "/2 " << next + 2 << "/3\n";
    next += 3;
  }
  return obj.str();
}

void ExpectBounds(const TriangleMesh& mesh, const Vec3& lo, const Vec3& hi, double tolerance) {
  Vec3 min = mesh.vertices.front(), max = mesh.vertices.front();
  for (const Vec3& v : mesh.vertices) {
    min = min.cwiseMin(v);
    max = max.cwiseMax(v);
  }
  EXPECT_LE((min - lo).cwiseAbs().maxCoeff(), tolerance) << min.transpose();
  EXPECT_LE((max - hi).cwiseAbs().maxCoeff(), tolerance) << max.transpose();
}

TEST_F(TriangleMeshTest, LoadsWeldedInItsOwnFrame) {
  MeshLoadReport report;
  const TriangleMesh mesh = LoadTriangleMesh(path("box.stl"), &report);
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_TRUE(IsClosed(mesh));
  EXPECT_NEAR(SignedVolume(mesh), 6.0, 1e-12);
  EXPECT_EQ(report.triangles_read, 12u);
  EXPECT_EQ(report.vertices_welded, 36u - 8u);  // an STL repeats each corner per facet
}

TEST_F(TriangleMeshTest, WeldsByPositionWhateverTheOtherAttributes) {
  std::ofstream(path("seams.obj")) << BoxObj();
  MeshLoadReport report;
  const TriangleMesh mesh = LoadTriangleMesh(path("seams.obj"), &report);
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(report.vertices_welded, 28u);
  EXPECT_TRUE(IsClosed(mesh));
  EXPECT_NEAR(SignedVolume(mesh), 6.0, 1e-12);
  ExpectBounds(mesh, Vec3(0, 0, 0), Vec3(1, 2, 3), 0);  // an OBJ is not turned: as stored
}

// Collada declares its unit and up axis; the mesh loads as drawn in tetherplan's Z-up metres.
TEST_F(TriangleMeshTest, ColladaHonoursTheDeclaredUnitAndUpAxis) {
  struct Case {
    std::string up, meter;
    double unit;
    Vec3 lo, hi;  // the box in the world, m
  };
  const std::vector<Case> cases = {
      {"Z_UP", "1", 1, Vec3(0, 0, 0), Vec3(1, 2, 3)},  // unchanged
      {"Z_UP", "0.01", 0.01, Vec3(0, 0, 0), Vec3(0.01, 0.02, 0.03)},
      // Drawn with +Y up: its height (2 along y) stands along +Z; x stays, z goes to -y.
      {"Y_UP", "1", 1, Vec3(0, -3, 0), Vec3(1, 0, 2)},
      {"Y_UP", "0.01", 0.01, Vec3(0, -0.03, 0), Vec3(0.01, 0, 0.02)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.up + " " + c.meter);
    const std::string file = path("box_" + c.up + "_" + c.meter + ".dae");
    std::ofstream(file) << BoxCollada(c.up, c.meter);
    MeshLoadReport report;
    const TriangleMesh mesh = LoadTriangleMesh(file, &report);
    EXPECT_EQ(mesh.triangles.size(), 12u);
    EXPECT_EQ(mesh.vertices.size(), 8u);
    EXPECT_TRUE(IsClosed(mesh));
    // Exact in metres; the centimetre scale is assimp's float 0.01f.
    ExpectBounds(mesh, c.lo, c.hi, c.unit == 1 ? 0 : 1e-9);
    // Turned, not mirrored: still outward, volume 6 unit³.
    EXPECT_NEAR(SignedVolume(mesh), 6 * std::pow(c.unit, 3), 1e-12);
  }
}

TEST_F(TriangleMeshTest, StlLoadsAsStored) {
  testing::WriteBoxStl(path("offset.stl"), Vec3(-1, 2, 0.5), Vec3(0.25, 4, 3));
  ExpectBounds(LoadTriangleMesh(path("offset.stl")), Vec3(-1, 2, 0.5), Vec3(0.25, 4, 3), 0);
}

TEST(DegenerateTriangle, IsRelativeToTheLongestEdge) {
  const Vec3 a(0, 0, 0), b(1, 0, 0);
  EXPECT_TRUE(IsDegenerate(a, b, Vec3(0.5, 0, 0)));  // collinear
  EXPECT_TRUE(IsDegenerate(a, a, b));                // a repeated corner
  EXPECT_TRUE(IsDegenerate(a, a, a));
  EXPECT_TRUE(IsDegenerate(a, b, Vec3(0.5, 0.5e-10, 0)));  // height 0.5e-10 of the edge
  EXPECT_FALSE(IsDegenerate(a, b, Vec3(0.5, 2e-10, 0)));
  EXPECT_TRUE(IsDegenerate(a, b, Vec3(0.5, std::nan(""), 0)));
  // The same shapes at any size (placed in proportion, so that rounding scales too).
  for (double scale : {1e-6, 1e-3, 1e3, 1e4}) {
    const Vec3 at = scale * Vec3(0.25, -0.5, 0.125);
    EXPECT_TRUE(IsDegenerate(at + scale * a, at + scale * b, at + scale * Vec3(0.5, 1e-11, 0)));
    EXPECT_FALSE(IsDegenerate(at + scale * a, at + scale * b, at + scale * Vec3(0.5, 1e-6, 0)));
  }
  // A needle (two long edges, one short) is judged by its longest edge too.
  EXPECT_FALSE(IsDegenerate(a, Vec3(1, 1e-6, 0), Vec3(1, -1e-6, 0)));
  EXPECT_TRUE(IsDegenerate(a, Vec3(1, 1e-11, 0), Vec3(1, -1e-11, 0)));
}

TEST(DegenerateTriangle, DropKeepsTheOrderAndTheUsedVertices) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {1, 1, 0}, {5, 5, 5}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}, {1, 4, 2}, {2, 2, 4}};  // 2nd collinear, 4th repeated
  EXPECT_EQ(DropDegenerateTriangles(&mesh), 2u);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  // Vertices 3 (only in the collinear one) and 5 (in none) go; the rest keep their order.
  const std::vector<Vec3> vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_EQ(mesh.vertices, vertices);
  EXPECT_EQ(mesh.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], Eigen::Vector3i(1, 3, 2));
  EXPECT_EQ(DropDegenerateTriangles(&mesh), 0u);
}

TEST(Closedness, EveryEdgeTwiceInOppositeDirections) {
  TriangleMesh box;
  box.vertices = kBoxCorners;
  box.triangles = kBoxTriangles;
  EXPECT_TRUE(IsClosed(box));
  TriangleMesh open = box;
  open.triangles.pop_back();
  EXPECT_FALSE(IsClosed(open));
  TriangleMesh flipped = box;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  EXPECT_FALSE(IsClosed(flipped));
  TriangleMesh doubled = box;
  doubled.triangles.push_back(box.triangles[0]);
  EXPECT_FALSE(IsClosed(doubled));
  TriangleMesh two_boxes = box;  // two closed shells sharing nothing: closed
  for (const Eigen::Vector3i& t : box.triangles) two_boxes.triangles.push_back(t.array() + 8);
  two_boxes.vertices.insert(two_boxes.vertices.end(), box.vertices.begin(), box.vertices.end());
  EXPECT_TRUE(IsClosed(two_boxes));
  TriangleMesh repeated = box;  // a triangle with a repeated corner bounds nothing
  repeated.triangles.push_back({0, 0, 7});
  EXPECT_TRUE(IsClosed(repeated));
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
