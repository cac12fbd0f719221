// Tests for core/scene: the state validity check of a scenario loaded from files written at test
// time (binary STL meshes and a YAML scenario in a temporary directory).
//
// The collision oracle is independent of FCL: an exact separating-axis test of the convex V body
// (BodyBuilder::Mesh) against every obstacle triangle — the body's face normals, the triangle's
// normal and every body edge × triangle edge — and an analytic point-in-box test for bodies that
// lie wholly inside a closed box.

#include "core/world/scene.h"

#include "core/geometry/body.h"
#include "core/world/scenario.h"
#include "tests/core/test_support.h"

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace tetherplan {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using testing::AddBox;
using testing::Facet;
using testing::kDeg;
using testing::Replace;
using testing::State;
using testing::TempDir;
using testing::WriteBinaryStl;

constexpr char kStlHeader[] = "tetherplan scene test";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// States whose exact separation or penetration is below this are "touching" and not compared.
constexpr double kTouchTol = 1e-9;

// ---------------------------------------------------------------------------------------------
// Files.

struct Box {
  Vec3 lo, hi;
  bool Contains(const Vec3& p) const {
    return (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
  }
};

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// Dyadic coordinates, so that the float STL holds them exactly.
const Box kWall{Vec3(0.5, -2, 0), Vec3(0.75, 2, 3)};                // closed, across the bounds
const Box kRoom{Vec3(-1.75, -1.75, 0.5), Vec3(-0.25, -0.25, 2.5)};  // closed, body-sized inside
// An open sheet (two triangles, not closed) at z = 2.25 over x ∈ [−1.5, 0], y ∈ [0.25, 1.75].
const double kSheetZ = 2.25;

// The base scenario; `replace` swaps one line (matched by its text) for another.
std::string BaseYaml() {
  return "name: scene_test\n"
         "rope_length: 1.2\n"
         "uav_radius: 0.08\n"
         "body:\n"
         "  horizontal_offset: 0.05\n"
         "  thickness: 0.1\n"
         "  vertical_margin: 0.03\n"
         "  directions: 24\n"
         "bounds:\n"
         "  min: [-2, -2, 0]\n"
         "  max: [2, 2, 3]\n"
         "distance: [0.3, 1.0]\n"
         "theta_deg: [-60, 60]\n"
         "obstacles:\n"
         "  - mesh: wall.stl\n"
         "  - mesh: room.stl\n"
         "  - mesh: sheet.stl\n"
         "start: [-1, 1, 1.5, 0, 0.6, 0]\n"
         "goal: [1.5, 1, 1.5, 0, 0.6, 0]\n"
         "planner:\n"
         "  algorithm: rrt\n"
         "  time_limit_s: 5\n"
         "  seed: 3\n";
}

class SceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("tetherplan_scene_");
    std::vector<Facet> wall, room, sheet;
    AddBox(kWall.lo, kWall.hi, &wall);
    AddBox(kRoom.lo, kRoom.hi, &room);
    sheet.push_back({Vec3(-1.5, 0.25, kSheetZ), Vec3(0, 0.25, kSheetZ), Vec3(0, 1.75, kSheetZ)});
    sheet.push_back({Vec3(-1.5, 0.25, kSheetZ), Vec3(0, 1.75, kSheetZ), Vec3(-1.5, 1.75, kSheetZ)});
    WriteBinaryStl(dir_->path() / "wall.stl", wall, kStlHeader);
    WriteBinaryStl(dir_->path() / "room.stl", room, kStlHeader);
    WriteBinaryStl(dir_->path() / "sheet.stl", sheet, kStlHeader);
    WriteBinaryStl(dir_->path() / "empty.stl", {}, kStlHeader);
    yaml_ = (dir_->path() / "scene.yaml").string();
    WriteText(yaml_, BaseYaml());
    holder_ = Scene::Load(yaml_);
    scene_ = holder_.get();
  }
  static void TearDownTestSuite() {
    scene_ = nullptr;
    holder_.reset();
    delete dir_;
  }

  // Writes `text` as a scenario beside the meshes and loads it, returning the error message.
  static std::string LoadError(const std::string& text, const std::string& file,
                               ScenarioError::Kind* kind = nullptr) {
    const std::string path = (dir_->path() / file).string();
    WriteText(path, text);
    try {
      Scene::Load(path);
    } catch (const ScenarioError& e) {
      if (kind) *kind = e.kind();
      return e.what();
    }
    ADD_FAILURE() << "no ScenarioError for " << file;
    return "";
  }

  static TempDir* dir_;
  static std::string yaml_;
  static std::shared_ptr<const Scene> holder_;
  static const Scene* scene_;
};
TempDir* SceneTest::dir_ = nullptr;
std::string SceneTest::yaml_;
std::shared_ptr<const Scene> SceneTest::holder_;
const Scene* SceneTest::scene_ = nullptr;

TEST_F(SceneTest, LoadsTheObstaclesAndTheirClosedness) {
  ASSERT_EQ(scene_->obstacle_meshes().size(), 3u);
  EXPECT_TRUE(scene_->obstacle_is_closed(0));
  EXPECT_TRUE(scene_->obstacle_is_closed(1));
  EXPECT_FALSE(scene_->obstacle_is_closed(2));
  EXPECT_EQ(scene_->obstacle_meshes()[0].triangles.size(), 12u);
  EXPECT_EQ(scene_->obstacle_meshes()[0].vertices.size(), 8u);  // welded
  EXPECT_EQ(scene_->scenario().name, "scene_test");
  EXPECT_EQ(scene_->scenario().start, State(-1, 1, 1.5, 0, 0.6, 0));
}

TEST_F(SceneTest, ReportsWhatLoadingWelded) {
  const ObstacleReport& wall = scene_->obstacle_report(0);
  EXPECT_EQ(wall.triangles_read, 12u);
  EXPECT_EQ(wall.triangles_dropped, 0u);
  EXPECT_EQ(wall.vertices_welded, 36u - 8u);
  EXPECT_EQ(scene_->obstacle_report(2).vertices_welded, 6u - 4u);  // the sheet
}

// The shipped meshes are clean: sanitising changes none of them.
TEST(ShippedScenes, LoseNothingToSanitising) {
  for (const std::string& name : testing::ShippedScenarios()) {
    SCOPED_TRACE(name);
    const auto scene = Scene::Load(testing::ScenarioFile(name));
    for (size_t i = 0; i < scene->obstacle_meshes().size(); ++i) {
      const ObstacleReport& report = scene->obstacle_report(static_cast<int>(i));
      EXPECT_EQ(report.triangles_dropped, 0u);
      EXPECT_EQ(report.triangles_read, scene->obstacle_meshes()[i].triangles.size());
      EXPECT_TRUE(scene->obstacle_is_closed(static_cast<int>(i)));
    }
  }
}

// Load's checker overrides the scenario's key (`--checker`); the rest of the scene is the same.
TEST(ShippedScenes, LoadWithACheckerOverridesTheKey) {
  const std::string file = testing::ScenarioFile("tunnel");
  const auto plain = Scene::Load(file);
  ASSERT_EQ(plain->scenario().checker, Checker::kSat);
  const auto fcl = Scene::Load(file, LoadLimits{}, Checker::kFcl);
  EXPECT_EQ(fcl->scenario().checker, Checker::kFcl);
  EXPECT_EQ(fcl->scenario().name, plain->scenario().name);
  CollisionScratch a(*plain), b(*fcl);
  EXPECT_EQ(fcl->Check(plain->scenario().start, &b), plain->Check(plain->scenario().start, &a));
}

TEST_F(SceneTest, EachRule) {
  CollisionScratch scratch(*scene_);
  auto check = [&](const FormationState& s) { return scene_->Check(s, &scratch); };
  EXPECT_EQ(check(State(-1, 1, 1.5, 0, 0.6, 0)), StateRule::kValid);
  EXPECT_EQ(check(State(-1, 1, 1.5, 37, 1.0, -60)), StateRule::kValid);  // on the limits
  EXPECT_EQ(check(State(kNaN, 1, 1.5, 0, 0.6, 0)), StateRule::kNonFinite);
  EXPECT_EQ(check(State(-1, 1, 1.5, kNaN, 0.6, 0)), StateRule::kNonFinite);
  EXPECT_EQ(check(State(2.25, 1, 1.5, 0, 0.6, 0)), StateRule::kOutOfBounds);
  EXPECT_EQ(check(State(-1, 1, -0.25, 0, 0.6, 0)), StateRule::kOutOfBounds);
  EXPECT_EQ(check(State(-1, 1, 1.5, 0, 0.25, 0)), StateRule::kDistanceBelowMin);
  EXPECT_EQ(check(State(-1, 1, 1.5, 0, 1.05, 0)), StateRule::kDistanceAboveMax);
  EXPECT_EQ(check(State(-1, 1, 1.5, 0, 0.6, -70)), StateRule::kThetaBelowMin);
  EXPECT_EQ(check(State(-1, 1, 1.5, 0, 0.6, 70)), StateRule::kThetaAboveMax);
  // Cheapest rule first: out of bounds wins over a bad distance.
  EXPECT_EQ(check(State(2.25, 1, 1.5, 0, 0.1, 0)), StateRule::kOutOfBounds);
  // Through the wall (the body straddles its faces), and just clear of it.
  EXPECT_EQ(check(State(0.625, 1, 1.5, 0, 0.6, 0)), StateRule::kCollision);
  EXPECT_EQ(check(State(0.0, 1, 1.5, 0, 0.6, 0)), StateRule::kValid);
  // Heading along the wall, the body's half-thickness (0.08) decides.
  EXPECT_EQ(check(State(0.5 - 0.07, 1, 1.5, 90, 0.6, 0)), StateRule::kCollision);
  EXPECT_EQ(check(State(0.5 - 0.09, 1, 1.5, 90, 0.6, 0)), StateRule::kValid);
  // Wholly inside the closed room; straddling its wall.
  EXPECT_EQ(check(State(-1, -1, 1.5, 0, 0.6, 0)), StateRule::kInsideObstacle);
  EXPECT_EQ(check(State(-1, -1, 1.5, 45, 1.0, 20)), StateRule::kInsideObstacle);
  EXPECT_EQ(check(State(-0.25, -1, 1.5, 0, 0.6, 0)), StateRule::kCollision);
  // The open sheet collides but has no inside: above and below it are free. The body reaches
  // 0.08 m above the UAVs and 0.51 m below them (sag 0.48 m + margin 0.03 m at d = 0.6 m).
  EXPECT_EQ(check(State(-1, 1, kSheetZ, 0, 0.6, 0)), StateRule::kCollision);
  EXPECT_EQ(check(State(-1, 1, kSheetZ - 0.1, 0, 0.6, 0)), StateRule::kValid);
  EXPECT_EQ(check(State(-1, 1, kSheetZ + 0.1, 0, 0.6, 0)), StateRule::kCollision);  // the rope
  EXPECT_EQ(check(State(-1, 1, kSheetZ + 0.65, 0, 0.6, 0)), StateRule::kValid);
  EXPECT_EQ(scratch.checks(), 22);
  // The allocating form agrees.
  EXPECT_EQ(scene_->Check(State(-1, -1, 1.5, 0, 0.6, 0)), StateRule::kInsideObstacle);
}

// ---------------------------------------------------------------------------------------------
// The SAT oracle.

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
};

struct ConvexBody {
  std::vector<Vec3> vertices;
  std::vector<Vec3> face_normals;  // unit
  std::vector<Vec3> edges;         // unique undirected edge directions
  Vec3 lo, hi;
};

ConvexBody MakeBody(const BodyMesh& mesh) {
  ConvexBody b;
  b.vertices = mesh.vertices_world;
  std::map<std::pair<int, int>, bool> seen;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec3 n = (b.vertices[t[1]] - b.vertices[t[0]]).cross(b.vertices[t[2]] - b.vertices[t[0]]);
    if (n.norm() > 1e-14) b.face_normals.push_back(n.normalized());
    for (int j = 0; j < 3; ++j) {
      const int u = t[j], v = t[(j + 1) % 3];
      if (seen.emplace(std::minmax(u, v), true).second)
        b.edges.push_back(b.vertices[v] - b.vertices[u]);
    }
  }
  b.lo = b.hi = b.vertices[0];
  for (const Vec3& v : b.vertices) {
    b.lo = b.lo.cwiseMin(v);
    b.hi = b.hi.cwiseMax(v);
  }
  return b;
}

// The largest signed gap between the projections onto the candidate axes: > 0 separated by that
// much, < 0 overlapping on every axis (minus the penetration depth along the best axis).
double Separation(const ConvexBody& body, const Vec3& a, const Vec3& b, const Vec3& c) {
  double best = -std::numeric_limits<double>::infinity();
  auto test = [&](Vec3 axis) {
    const double length = axis.norm();
    if (length < 1e-12) return;
    axis /= length;
    Interval p, q;
    for (const Vec3& v : body.vertices) {
      const double x = axis.dot(v);
      p.lo = std::min(p.lo, x);
      p.hi = std::max(p.hi, x);
    }
    for (const Vec3* v : {&a, &b, &c}) {
      const double x = axis.dot(*v);
      q.lo = std::min(q.lo, x);
      q.hi = std::max(q.hi, x);
    }
    best = std::max(best, std::max(q.lo - p.hi, p.lo - q.hi));
  };
  for (const Vec3& n : body.face_normals) test(n);
  test((b - a).cross(c - a));
  for (const Vec3& e : body.edges) {
    test(e.cross(b - a));
    test(e.cross(c - b));
    test(e.cross(a - c));
  }
  return best;
}

enum class Verdict { kFree, kCollision, kInside, kTouching };

// `closest`: the smallest |separation| over the triangles near the body (inf if none).
Verdict Oracle(const Scene& scene, const std::vector<Box>& closed_boxes, const FormationState& s,
               double* closest) {
  const ConvexBody body = MakeBody(scene.body().Mesh(s));
  bool touching = false;
  *closest = std::numeric_limits<double>::infinity();
  for (const TriangleMesh& mesh : scene.obstacle_meshes()) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Vec3& a = mesh.vertices[t[0]];
      const Vec3& b = mesh.vertices[t[1]];
      const Vec3& c = mesh.vertices[t[2]];
      const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
      if (((lo.array() - kTouchTol) > body.hi.array()).any() ||
          ((hi.array() + kTouchTol) < body.lo.array()).any()) {
        continue;  // the bounding boxes are apart
      }
      const double separation = Separation(body, a, b, c);
      *closest = std::min(*closest, std::abs(separation));
      if (separation < -kTouchTol) return Verdict::kCollision;
      if (separation <= kTouchTol) touching = true;
    }
  }
  if (touching) return Verdict::kTouching;
  for (const Box& box : closed_boxes) {
    if (box.Contains(s.head<3>())) return Verdict::kInside;
  }
  return Verdict::kFree;
}

TEST_F(SceneTest, CollisionVerdictAgreesWithSatOracle) {
  const std::vector<Box> closed = {kWall, kRoom};
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  CollisionScratch scratch(*scene_);
  std::map<Verdict, int> counts;
  int disagreements = 0, close_calls = 0;
  for (int i = 0; i < 2000; ++i) {
    FormationState s;
    // Half the centres near the obstacles (the room, the wall, around the sheet), half anywhere.
    const double pick = unit(rng);
    if (pick < 0.2) {
      s.head<3>() = Vec3(uniform(-2, 0), uniform(-2, 0), uniform(0.25, 2.75));
    } else if (pick < 0.35) {
      s.head<3>() = Vec3(uniform(0.0, 1.25), uniform(-2, 2), uniform(0, 3));
    } else if (pick < 0.5) {
      s.head<3>() = Vec3(uniform(-1.75, 0.25), uniform(0, 2), uniform(1.5, 3));
    } else {
      s.head<3>() = Vec3(uniform(-2, 2), uniform(-2, 2), uniform(0, 3));
    }
    s[kYaw] = uniform(-M_PI, M_PI);
    s[kDistance] = uniform(0.3, 1.0);
    s[kTheta] = uniform(-60, 60) * kDeg;
    double closest;
    const Verdict expected = Oracle(*scene_, closed, s, &closest);
    ++counts[expected];
    close_calls += closest < 0.005;
    if (expected == Verdict::kTouching) continue;
    const StateRule rule = scene_->Check(s, &scratch);
    const StateRule want = expected == Verdict::kCollision ? StateRule::kCollision
                           : expected == Verdict::kInside  ? StateRule::kInsideObstacle
                                                           : StateRule::kValid;
    if (rule != want) {
      ++disagreements;
      ADD_FAILURE() << "state " << i << " [" << s.transpose() << "]: Check says " << ToString(rule)
                    << ", the oracle " << ToString(want);
    }
  }
  EXPECT_EQ(disagreements, 0);
  // The sample exercises every verdict.
  EXPECT_GE(counts[Verdict::kCollision], 200);
  EXPECT_GE(counts[Verdict::kFree], 200);
  EXPECT_GE(counts[Verdict::kInside], 50);
  EXPECT_LE(counts[Verdict::kTouching], 2);
  // ... and enough close calls (within 5 mm of touching) to catch a body off by millimetres.
  EXPECT_GE(close_calls, 20);
}

// CheckWithMargin against fcl::distance (Scene::Clearance, FCL's own bounding volumes): a valid
// verdict at margin m must mean a clearance of at least m, and a clearance well above m (the
// grown prism reaches at most 1.42 m out, at its corners) must give a valid verdict.
TEST_F(SceneTest, CheckWithMarginCertifiesTheMarginAgainstTheDistance) {
  std::mt19937_64 rng(8080);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  CollisionScratch scratch(*scene_);
  int certified = 0, refused_far = 0, certified_close = 0;
  for (int i = 0; i < 4000; ++i) {
    FormationState s;
    s << uniform(-2, 2), uniform(-2, 2), uniform(0, 3), uniform(-M_PI, M_PI), uniform(0.3, 1.0),
        uniform(-60, 60) * kDeg;
    const StateRule plain = scene_->Check(s, &scratch);
    ASSERT_EQ(scene_->CheckWithMargin(s, 0.0, &scratch), plain) << "state " << i;
    if (plain != StateRule::kValid) continue;
    const double margin = std::pow(10.0, uniform(-3, -0.7));  // 1 mm .. 0.2 m
    const double clearance = scene_->Clearance(s, &scratch);
    const StateRule grown = scene_->CheckWithMargin(s, margin, &scratch);
    if (grown == StateRule::kValid) {
      ++certified;
      certified_close += clearance < 2 * margin;
      EXPECT_GE(clearance, margin - 1e-6) << "state " << i << ", margin " << margin;
    } else {
      EXPECT_TRUE(grown == StateRule::kCollision || grown == StateRule::kInsideObstacle);
      if (clearance > 1.5 * margin + 1e-6) {
        ++refused_far;
        ADD_FAILURE() << "state " << i << ": clearance " << clearance << " but margin " << margin
                      << " refused";
      }
    }
  }
  EXPECT_GE(certified, 500);
  EXPECT_GE(certified_close, 20);  // the bound was exercised near its edge
  EXPECT_EQ(refused_far, 0);
  EXPECT_EQ(scene_->CheckWithMargin(State(-1, 1, 1.5, 0, 0.6, 0), -0.01, &scratch),
            StateRule::kNonFinite);
  EXPECT_EQ(scene_->CheckWithMargin(State(-1, 1, 1.5, 0, 0.6, 0), kNaN, &scratch),
            StateRule::kNonFinite);
}

// ---------------------------------------------------------------------------------------------
// Scenario errors: each names the file, the key and the value.

void ExpectNames(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

TEST_F(SceneTest, MissingMeshFile) {
  ScenarioError::Kind kind;
  const std::string message =
      LoadError(Replace(BaseYaml(), "  - mesh: room.stl\n", "  - mesh: no_such_room.stl\n"),
                "missing_mesh.yaml", &kind);
  EXPECT_EQ(kind, ScenarioError::Kind::kInvalid);
  ExpectNames(message, {"missing_mesh.yaml", "obstacles[1].mesh", "no_such_room.stl"});
}

// A sheet at z = 0 and a thin upright triangle 1e-5 m high over a 1 m edge: well drawn, but
// squashed by a z scale of 1e-6 it is 1e-11 of its edge high, and is dropped once placed.
TEST_F(SceneTest, DropsTrianglesDegenerateOncePlaced) {
  std::vector<Facet> facets;
  facets.push_back({Vec3(-1.5, 0.25, 0), Vec3(0, 0.25, 0), Vec3(0, 1.75, 0)});
  facets.push_back({Vec3(-1.5, 0.25, 0), Vec3(0, 1.75, 0), Vec3(-1.5, 1.75, 0)});
  facets.push_back({Vec3(-1, 0, 0), Vec3(0, 0, 0), Vec3(-0.5, 0, 1e-5)});
  WriteBinaryStl(dir_->path() / "thin.stl", facets, kStlHeader);
  facets.erase(facets.begin(), facets.begin() + 2);
  WriteBinaryStl(dir_->path() / "thin_only.stl", facets, kStlHeader);
  const std::string placed = "  - mesh: sheet.stl\n";
  WriteText(dir_->path() / "thin.yaml",
            Replace(BaseYaml(), placed, "  - {mesh: thin.stl, scale: [1, 1, 1e-6]}\n"));
  const auto squashed = Scene::Load((dir_->path() / "thin.yaml").string());
  EXPECT_EQ(squashed->obstacle_report(2).triangles_read, 3u);
  EXPECT_EQ(squashed->obstacle_report(2).triangles_dropped, 1u);
  EXPECT_EQ(squashed->obstacle_meshes()[2].triangles.size(), 2u);
  EXPECT_EQ(squashed->obstacle_meshes()[2].vertices.size(), 4u);  // the thin one's apex is gone
  WriteText(dir_->path() / "thin_unscaled.yaml",
            Replace(BaseYaml(), placed, "  - mesh: thin.stl\n"));
  const auto unscaled = Scene::Load((dir_->path() / "thin_unscaled.yaml").string());
  EXPECT_EQ(unscaled->obstacle_report(2).triangles_dropped, 0u);
  EXPECT_EQ(unscaled->obstacle_meshes()[2].triangles.size(), 3u);

  // An obstacle left with no triangle is an error naming it.
  const std::string message =
      LoadError(Replace(BaseYaml(), placed, "  - {mesh: thin_only.stl, scale: [1, 1, 1e-6]}\n"),
                "thin_only.yaml");
  ExpectNames(message, {"thin_only.yaml", "obstacles[2].mesh", "thin_only.stl",
                        "all its 1 triangles are degenerate once placed"});
}

TEST_F(SceneTest, EmptyMesh) {
  const std::string message = LoadError(
      Replace(BaseYaml(), "  - mesh: sheet.stl\n", "  - mesh: empty.stl\n"), "empty_mesh.yaml");
  ExpectNames(message, {"empty_mesh.yaml", "obstacles[2].mesh", "empty.stl"});
}

TEST_F(SceneTest, DistanceMaxNotBelowRopeLength) {
  const std::string message =
      LoadError(Replace(BaseYaml(), "distance: [0.3, 1.0]", "distance: [0.3, 1.25]"), "taut.yaml");
  ExpectNames(message, {"taut.yaml", "'distance'", "1.25", "1.2"});
}

TEST_F(SceneTest, StartOutsideBounds) {
  const std::string message = LoadError(
      Replace(BaseYaml(), "start: [-1, 1, 1.5, 0, 0.6, 0]", "start: [-1, 7.5, 1.5, 0, 0.6, 0]"),
      "start_out.yaml");
  ExpectNames(message, {"start_out.yaml", "'start'", "7.5"});
}

TEST_F(SceneTest, UnknownKey) {
  std::string message = LoadError(BaseYaml() + "bogus_key: 1\n", "unknown_top.yaml");
  ExpectNames(message, {"unknown_top.yaml", "bogus_key"});
  message = LoadError(Replace(BaseYaml(), "  seed: 3\n", "  seed: 3\n  sead: 4\n"),
                      "unknown_nested.yaml");
  ExpectNames(message, {"unknown_nested.yaml", "planner.sead"});
}

TEST_F(SceneTest, NonNumericValue) {
  ScenarioError::Kind kind;
  std::string message =
      LoadError(Replace(BaseYaml(), "rope_length: 1.2", "rope_length: one_point_two"),
                "nan_rope.yaml", &kind);
  EXPECT_EQ(kind, ScenarioError::Kind::kInvalid);
  ExpectNames(message, {"nan_rope.yaml", "rope_length", "one_point_two"});
  message = LoadError(Replace(BaseYaml(), "  min: [-2, -2, 0]", "  min: [-2, minus_two, 0]"),
                      "nan_bounds.yaml");
  ExpectNames(message, {"nan_bounds.yaml", "bounds.min[1]", "minus_two"});
}

// WithMargin shares the loaded obstacles (no file is read again) and decides every state as a
// scene built from the grown scenario would.
TEST_F(SceneTest, WithMarginSharesTheObstaclesAndEqualsTheGrownScenario) {
  const double margin = 0.03;
  const std::shared_ptr<const Scene> grown = scene_->WithMargin(margin);
  EXPECT_EQ(&grown->obstacle_meshes(), &scene_->obstacle_meshes());
  EXPECT_DOUBLE_EQ(grown->scenario().body.uav_radius_m,
                   scene_->scenario().body.uav_radius_m + margin);
  const Scene rebuilt(WithTrackingMargin(scene_->scenario(), margin));
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  CollisionScratch shared_scratch(*grown), rebuilt_scratch(rebuilt);
  std::map<StateRule, int> counts;
  for (int i = 0; i < 1000; ++i) {
    const FormationState s =
        testing::StateRad(uniform(-2, 2), uniform(-2, 2), uniform(0, 3), uniform(-M_PI, M_PI),
                          uniform(0.3, 1.0), uniform(-1, 1));
    const StateRule rule = grown->Check(s, &shared_scratch);
    ASSERT_EQ(rule, rebuilt.Check(s, &rebuilt_scratch)) << s.transpose();
    ++counts[rule];
  }
  EXPECT_GE(counts[StateRule::kValid], 100);
  EXPECT_GE(counts[StateRule::kCollision], 100);
  EXPECT_THROW(scene_->WithMargin(-0.01), std::invalid_argument);
  EXPECT_THROW(scene_->WithMargin(std::nan("")), std::invalid_argument);
}

// An in-code scenario is validated before anything is built from it, so a bad value is named by
// its key (not by the body builder's or the mesh loader's complaint).
TEST_F(SceneTest, InCodeScenarioIsValidatedBeforeTheBody) {
  Scenario bad = scene_->scenario();
  bad.rope_length_m = -1;
  try {
    Scene scene(bad);
    ADD_FAILURE() << "accepted rope_length -1";
  } catch (const ScenarioError& e) {
    ExpectNames(e.what(), {"'rope_length'", "-1"});
  }
  bad = scene_->scenario();
  bad.limits.theta_max_rad = 2;
  try {
    Scene scene(bad);
    ADD_FAILURE() << "accepted theta max 2 rad";
  } catch (const ScenarioError& e) {
    ExpectNames(e.what(), {"'theta_deg'", "2"});
  }
}

TEST_F(SceneTest, FractionalDirectionsAreRejected) {
  const std::string message = LoadError(
      Replace(BaseYaml(), "  directions: 24\n", "  directions: 24.5\n"), "fractional.yaml");
  ExpectNames(message, {"fractional.yaml", "body.directions", "integer", "24.5"});
}

// ---------------------------------------------------------------------------------------------
// The two checkers (scenario key `checker`): BodyTriangleSat against FCL's libccd, the
// reference, on the shipped scenarios.

// States compared in all (TETHERPLAN_CHECKER_AGREEMENT_STATES overrides: the sanitized preset
// lowers it; the Release run keeps the default).
long AgreementBudget() {
  if (const char* text = std::getenv("TETHERPLAN_CHECKER_AGREEMENT_STATES")) {
    return std::max(1L, std::atol(text));
  }
  return 1'000'000;
}

// Where the checkers may differ: within this (m) of contact, as fcl::distance (or, in contact,
// the exact oracle's depth) measures it. libccd's MPR stops at CollisionRequest::gjk_tolerance
// (1e-6 m); the SAT is exact to rounding. Over the 1M states of the Release run the largest
// such gap is 7.6e-7 m.
constexpr double kCheckerTol = 2e-6;

// fcl::distance between the obstacles and the V body of `state` grown by `margin_m`, both in
// the world frame: the gap where the checkers disagree.
class GapMeter {
 public:
  explicit GapMeter(const Scene& scene) : body_(scene.body()), meshes_(&scene.obstacle_meshes()) {
    std::vector<fcl::Vector3<double>> vertices;
    std::vector<fcl::Triangle> triangles;
    for (const TriangleMesh& mesh : scene.obstacle_meshes()) {
      const int base = static_cast<int>(vertices.size());
      for (const Vec3& v : mesh.vertices) vertices.push_back(v);
      for (const Eigen::Vector3i& t : mesh.triangles)
        triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
    }
    obstacles_ = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
    obstacles_->beginModel(triangles.size(), vertices.size());
    obstacles_->addSubModel(vertices, triangles);
    obstacles_->endModel();
    faces_ = std::make_shared<std::vector<int>>();
    for (const Eigen::Vector3i& t : body_.triangles())
      faces_->insert(faces_->end(), {3, t[0], t[1], t[2]});
  }

  double Gap(const FormationState& state, double margin_m) const {
    auto vertices = std::make_shared<std::vector<fcl::Vector3<double>>>(body_.vertex_count());
    EXPECT_EQ(body_.Vertices(state, vertices->data(), margin_m), CatenaryError::kOk);
    auto convex = std::make_shared<fcl::Convex<double>>(vertices, body_.triangle_count(), faces_);
    fcl::CollisionObject<double> body(convex), obstacles(obstacles_);
    fcl::DistanceRequest<double> request;
    fcl::DistanceResult<double> result;
    fcl::distance(&obstacles, &body, request, result);
    if (result.min_distance >= 0) return result.min_distance;
    // fcl::distance says -1 on contact: the depth of the deepest triangle, by the exact
    // separating-axis oracle on the body mesh.
    BodyMesh mesh;
    mesh.vertices_world.assign(vertices->begin(), vertices->end());
    mesh.triangles = body_.triangles();
    const ConvexBody convex_body = MakeBody(mesh);
    double deepest = 0;
    for (const TriangleMesh& obstacle : *meshes_) {
      for (const Eigen::Vector3i& t : obstacle.triangles) {
        const Vec3 &a = obstacle.vertices[t[0]], &b = obstacle.vertices[t[1]],
                   &c = obstacle.vertices[t[2]];
        const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
        if ((lo.array() > convex_body.hi.array()).any() ||
            (hi.array() < convex_body.lo.array()).any()) {
          continue;
        }
        deepest = std::min(deepest, Separation(convex_body, a, b, c));
      }
    }
    return deepest;
  }

 private:
  const BodyBuilder& body_;
  const std::vector<TriangleMesh>* meshes_;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> obstacles_;
  std::shared_ptr<std::vector<int>> faces_;
};

struct AgreementStats {
  long states = 0, near_contact = 0, disagreements = 0, sat_free_fcl_collision = 0;
  double largest_disagreement_gap = 0;
  // The signed gaps (m) where the SAT says free and FCL collision, and the other way round.
  double sat_free_lo = kInf, sat_free_hi = -kInf, sat_hit_lo = kInf, sat_hit_hi = -kInf;
};

// Compares the checkers at `state` (grown by margin_m); returns the FCL verdict.
StateRule Compare(const Scene& sat, const Scene& fcl_scene, const GapMeter& meter,
                  const FormationState& state, double margin_m, CollisionScratch* sat_scratch,
                  CollisionScratch* fcl_scratch, AgreementStats* stats) {
  const StateRule want = fcl_scene.CheckWithMargin(state, margin_m, fcl_scratch);
  const StateRule got = sat.CheckWithMargin(state, margin_m, sat_scratch);
  ++stats->states;
  if (got == want) return want;
  ++stats->disagreements;
  const double gap = meter.Gap(state, margin_m);
  stats->largest_disagreement_gap = std::max(stats->largest_disagreement_gap, std::abs(gap));
  if (want == StateRule::kCollision) {
    ++stats->sat_free_fcl_collision;
    stats->sat_free_lo = std::min(stats->sat_free_lo, gap);
    stats->sat_free_hi = std::max(stats->sat_free_hi, gap);
  } else {
    stats->sat_hit_lo = std::min(stats->sat_hit_lo, gap);
    stats->sat_hit_hi = std::max(stats->sat_hit_hi, gap);
  }
  EXPECT_LE(std::abs(gap), kCheckerTol)
      << "state [" << state.transpose() << "] margin " << margin_m << ": SAT says " << ToString(got)
      << ", FCL " << ToString(want) << ", gap " << gap;
  return want;
}

// Uniform states over the scenario's bounds and limits, then states near contact: bisections
// (by FCL's verdict) of segments from a free to a colliding state, each midpoint compared,
// down to 2^-40 of the segment. Half the segments are checked with a grown body.
TEST(SceneCheckerTest, SatAgreesWithFclLibccdOnTheShippedScenarios) {
  const long budget = AgreementBudget() / static_cast<long>(testing::ShippedScenarios().size());
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  AgreementStats total;
  long measured_near = 0;
  for (const std::string& name : testing::ShippedScenarios()) {
    Scenario scenario = LoadScenario(testing::ScenarioFile(name));
    ASSERT_EQ(scenario.checker, Checker::kSat);  // the default
    const Scene sat(scenario);
    scenario.checker = Checker::kFcl;
    const Scene fcl_scene(scenario);
    const GapMeter meter(fcl_scene);
    CollisionScratch sat_scratch(sat), fcl_scratch(fcl_scene);
    const FormationLimits& limits = scenario.limits;
    auto random_state = [&] {
      FormationState s;
      for (int k = 0; k < 3; ++k)
        s[k] = uniform(scenario.bounds_min_m[k], scenario.bounds_max_m[k]);
      s[kYaw] = uniform(-M_PI, M_PI);
      s[kDistance] = uniform(limits.distance_min_m, limits.distance_max_m);
      s[kTheta] = uniform(limits.theta_min_rad, limits.theta_max_rad);
      return s;
    };
    AgreementStats stats;
    std::vector<FormationState> free_states, colliding;
    while (stats.states < budget) {
      // A third of the budget in uniform states, which also stock the segment ends.
      const bool uniform_turn =
          stats.states < budget / 3 || free_states.empty() || colliding.empty();
      if (uniform_turn) {
        const FormationState s = random_state();
        const StateRule rule =
            Compare(sat, fcl_scene, meter, s, 0, &sat_scratch, &fcl_scratch, &stats);
        if (rule == StateRule::kValid && free_states.size() < 4096) free_states.push_back(s);
        if (rule == StateRule::kCollision && colliding.size() < 4096) colliding.push_back(s);
        continue;
      }
      FormationState free_end = free_states[rng() % free_states.size()];
      FormationState hit_end = colliding[rng() % colliding.size()];
      const double margin = unit(rng) < 0.5 ? 0 : std::pow(10.0, uniform(-3, -1.3));
      if (margin > 0 &&
          fcl_scene.CheckWithMargin(free_end, margin, &fcl_scratch) != StateRule::kValid) {
        continue;  // the grown body needs a free end too
      }
      for (int depth = 0; depth < 40 && stats.states < budget; ++depth) {
        const FormationState mid = 0.5 * (free_end + hit_end);
        const StateRule rule =
            Compare(sat, fcl_scene, meter, mid, margin, &sat_scratch, &fcl_scratch, &stats);
        ++stats.near_contact;
        (rule == StateRule::kCollision ? hit_end : free_end) = mid;
        // Now and then, how near contact the bisection has come (fcl::distance).
        if (depth >= 8 && rng() % 64 == 0) {
          const double gap = std::abs(meter.Gap(mid, margin));
          measured_near += gap >= 1e-6 && gap <= 1e-3;
        }
      }
    }
    std::printf(
        "%s: %ld states (%ld near contact), %ld disagreements: SAT collision where FCL "
        "free at gaps [%.3g, %.3g] m, SAT free where FCL collision (%ld) at [%.3g, %.3g] m\n",
        name.c_str(), stats.states, stats.near_contact, stats.disagreements, stats.sat_hit_lo,
        stats.sat_hit_hi, stats.sat_free_fcl_collision, stats.sat_free_lo, stats.sat_free_hi);
    total.states += stats.states;
    total.near_contact += stats.near_contact;
    total.disagreements += stats.disagreements;
  }
  EXPECT_GE(total.states, AgreementBudget() - 5);
  EXPECT_GE(total.near_contact, total.states / 2);
  // The bisections reach states within 1e-6..1e-3 m of contact, many of them.
  std::printf("sampled near-contact states within 1e-6..1e-3 m of contact: %ld\n", measured_near);
  EXPECT_GE(measured_near, total.near_contact / 64 / 10);
}

}  // namespace
}  // namespace tetherplan
