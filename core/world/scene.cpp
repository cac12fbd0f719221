#include "core/world/scene.h"

#include "core/geometry/body_triangle_sat.h"
#include "core/geometry/coplanar_merge.h"
#include "core/geometry/point_in_mesh.h"
#include "core/world/obstacle_bvh.h"
#include "core/world/triangle_bvh.h"

#include <fcl/fcl.h>
#include <fcl/narrowphase/detail/gjk_solver_libccd.h>
#include <fcl/narrowphase/detail/traversal/collision/mesh_shape_collision_traversal_node.h>
#include <fcl/narrowphase/detail/traversal/collision_node.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <map>
#include <string>
#include <system_error>

namespace tetherplan {

struct Scene::Collision {
  std::vector<TriangleMesh> meshes;  // world frame, scenario order
  std::vector<bool> closed;
  std::vector<ObstacleReport> reports;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> obstacles;
  std::unique_ptr<fcl::CollisionObject<double>> object;
  std::unique_ptr<TriangleBvh> triangles;  // Checker::kSat's candidate search
  std::vector<PointInMesh> closed_obstacles;
};

// The body lives in its own frame — origin at the formation centre, x along the heading — and
// is placed by the collision object's transform. FCL's Convex copies nothing at query time, so
// its vertex buffer is rewritten in place for each state; this keeps FCL's cached neighbour
// graph (topology only, which never changes) and interior point (the origin, which is always
// strictly inside the body because it lies between the two UAV spheres) valid.
struct CollisionScratch::Impl {
  explicit Impl(const BodyBuilder& body) : sat(body) {}

  std::shared_ptr<std::vector<fcl::Vector3<double>>> vertices;
  std::shared_ptr<fcl::Convex<double>> convex;
  std::unique_ptr<fcl::CollisionObject<double>> object;
  fcl::CollisionRequest<double> request;
  fcl::CollisionResult<double> result;
  fcl::detail::GJKSolver_libccd<double> libccd;  // Checker::kFcl
  BodyTriangleSat sat;                           // Checker::kSat: the state's body
};

namespace {

// The body's box in the body frame: the bounds of its vertices, which BodyBuilder::Vertices
// writes in the body frame as K on the +y face and the same K (x, z) at −y, so the first K and
// the two faces' y give them.
void BodyBox(const std::vector<fcl::Vector3<double>>& vertices_body, Eigen::Vector3d* lo,
             Eigen::Vector3d* hi) {
  const std::size_t k_count = vertices_body.size() / 2;
  double x_lo = vertices_body[0].x(), x_hi = x_lo, z_lo = vertices_body[0].z(), z_hi = z_lo;
  for (std::size_t k = 1; k < k_count; ++k) {
    const double x = vertices_body[k].x(), z = vertices_body[k].z();
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
    z_lo = std::min(z_lo, z);
    z_hi = std::max(z_hi, z);
  }
  *lo = Eigen::Vector3d(x_lo, vertices_body[k_count].y(), z_lo);
  *hi = Eigen::Vector3d(x_hi, vertices_body[0].y(), z_hi);
}

// The body's OBB and RSS from its box in the body frame (x along the heading, y across the
// formation plane, z up), placed by `pose`. FCL would fit them numerically (a covariance
// eigen-decomposition and an allocation per query, a fifth of a check); the prism's own axes
// give a box at least as tight for this shape.
void BodyBoundingVolume(const std::vector<fcl::Vector3<double>>& vertices_body,
                        const fcl::Transform3<double>& pose, fcl::OBBRSS<double>* bv) {
  Eigen::Vector3d lo, hi;
  BodyBox(vertices_body, &lo, &hi);
  const Eigen::Matrix3d& rotation = pose.linear();
  bv->obb.axis = rotation;
  bv->obb.To = pose * (0.5 * (lo + hi));
  bv->obb.extent = 0.5 * (hi - lo);
  // RSS: the rectangle through the middle of the thin (y) direction, swept by half the
  // thickness; FCL wants the longer rectangle side first.
  const Eigen::Vector3d size = hi - lo;
  const int first = size.x() >= size.z() ? 0 : 2, second = 2 - first;
  bv->rss.axis.col(0) = rotation.col(first);
  bv->rss.axis.col(1) = rotation.col(second);
  bv->rss.axis.col(2) = rotation.col(first).cross(rotation.col(second));
  Eigen::Vector3d corner = lo;
  corner.y() = 0.5 * (lo.y() + hi.y());
  bv->rss.To = pose * corner;
  bv->rss.l[0] = size[first];
  bv->rss.l[1] = size[second];
  bv->rss.r = 0.5 * size.y();
}

// Whether the body (`convex`, its `vertices` in the body frame, placed by `pose`) touches an
// obstacle triangle: what fcl::collide(body, obstacles) runs for a Convex against a
// BVHModel<OBBRSS>, with the body's bounding volume supplied instead of fitted and `solver` as
// the narrowphase.
template <typename Solver>
bool TouchesObstacles(const fcl::BVHModel<fcl::OBBRSS<double>>& obstacles,
                      const fcl::Transform3<double>& obstacles_pose,
                      const fcl::Convex<double>& convex,
                      const std::vector<fcl::Vector3<double>>& vertices,
                      const fcl::Transform3<double>& pose, const Solver& solver,
                      const fcl::CollisionRequest<double>& request,
                      fcl::CollisionResult<double>* result) {
  fcl::detail::MeshShapeCollisionTraversalNodeOBBRSS<fcl::Convex<double>, Solver> node;
  node.model1 = &obstacles;
  node.tf1 = obstacles_pose;
  node.model2 = &convex;
  node.tf2 = pose;
  node.nsolver = &solver;
  BodyBoundingVolume(vertices, pose, &node.model2_bv);
  node.vertices = obstacles.vertices;
  node.tri_indices = obstacles.tri_indices;
  node.request = request;
  result->clear();
  node.result = result;
  node.cost_density = obstacles.cost_density * convex.cost_density;
  fcl::detail::collide(&node);
  return result->isCollision();
}

// Whether the body (`vertices` in the body frame, placed by `pose`, given to `sat`) touches an
// obstacle triangle: the triangles whose boxes overlap the body's box, each decided by the SAT.
bool SatTouchesObstacles(const TriangleBvh& triangles,
                         const std::vector<fcl::Vector3<double>>& vertices,
                         const fcl::Transform3<double>& pose, const BodyTriangleSat& sat) {
  Eigen::Vector3d lo, hi;
  BodyBox(vertices, &lo, &hi);
  HeadingBox box;
  box.centre = pose * (0.5 * (lo + hi));
  box.cos_yaw = pose.linear()(0, 0);
  box.sin_yaw = pose.linear()(1, 0);
  box.half = 0.5 * (hi - lo);
  const Eigen::Matrix3d to_body = pose.linear().transpose();
  const Eigen::Vector3d& origin = pose.translation();
  return triangles.AnyOf(box, [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
    return sat.Intersects(to_body * (a - origin), to_body * (b - origin), to_body * (c - origin));
  });
}

// Where the body frame (centre, x along the heading) sits in the world.
fcl::Transform3<double> BodyPose(const FormationState& state) {
  fcl::Transform3<double> pose = fcl::Transform3<double>::Identity();
  pose.linear() = Eigen::AngleAxisd(state[kYaw], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = state.head<3>();
  return pose;
}

}  // namespace

CollisionScratch::CollisionScratch(const Scene& scene)
    : impl_(std::make_unique<Impl>(scene.body())) {
  const BodyBuilder& body = scene.body();
  impl_->vertices = std::make_shared<std::vector<fcl::Vector3<double>>>(body.vertex_count());
  // FCL takes the mean of the construction-time vertices as the interior point: build from a
  // body centred on the origin so that point is the origin.
  FormationState reference = FormationState::Zero();
  reference[kDistance] =
      0.5 * (scene.scenario().limits.distance_min_m + scene.scenario().limits.distance_max_m);
  body.Vertices(reference, impl_->vertices->data());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : *impl_->vertices) mean += v;
  mean /= impl_->vertices->size();
  for (auto& v : *impl_->vertices) v -= mean;
  impl_->convex = std::make_shared<fcl::Convex<double>>(impl_->vertices, body.triangle_count(),
                                                        scene.body_faces_);
  impl_->object = std::make_unique<fcl::CollisionObject<double>>(impl_->convex);
  impl_->request.num_max_contacts = 1;
  impl_->request.enable_contact = false;
  impl_->libccd.collision_tolerance = impl_->request.gjk_tolerance;
}

CollisionScratch::~CollisionScratch() = default;

namespace {

// Fails with "scenario '<file>': key 'obstacles[i].mesh': <problem>" (kInvalid).
[[noreturn]] void FailObstacle(const Scenario& scenario, size_t i, const std::string& problem) {
  throw ScenarioError(
      ScenarioError::Kind::kInvalid,
      ScenarioKeys(scenario.source_path).Name("obstacles[" + std::to_string(i) + "].mesh") + ": " +
          problem);
}

// A mesh file as loaded (in its own frame, welded) and what loading did.
struct MeshFileEntry {
  TriangleMesh mesh;
  MeshLoadReport report;
};

// The mesh file of obstacle i, read once per scene: `files` keeps every file read so far by its
// resolved path.
const MeshFileEntry& MeshFile(const Scenario& scenario, size_t i, const LoadLimits& limits,
                              std::map<std::string, MeshFileEntry>* files) {
  const std::string& path = scenario.obstacles[i].mesh_path;
  std::error_code error;
  std::string resolved = std::filesystem::weakly_canonical(path, error).string();
  if (error) resolved = path;
  const auto found = files->find(resolved);
  if (found != files->end()) return found->second;
  const std::uintmax_t bytes = std::filesystem::file_size(path, error);
  if (!error && bytes > limits.max_mesh_file_bytes) {
    FailObstacle(scenario, i,
                 "mesh '" + path + "': is larger than " +
                     std::to_string(limits.max_mesh_file_bytes) +
                     " bytes (LoadLimits::max_mesh_file_bytes)");
  }
  try {
    MeshFileEntry entry;
    entry.mesh = LoadTriangleMesh(path, &entry.report);
    return files->emplace(resolved, std::move(entry)).first->second;
  } catch (const std::runtime_error& e) {
    FailObstacle(scenario, i, e.what());
  }
}

// The mesh of obstacle i placed in the world, checked finite and within the coordinate range.
TriangleMesh PlacedMesh(const Scenario& scenario, size_t i, const TriangleMesh& file) {
  const ObstacleSpec& spec = scenario.obstacles[i];
  const std::string name = "mesh '" + spec.mesh_path + "'";
  TriangleMesh mesh;
  try {
    mesh = TransformMesh(
        file, spec.scale,
        RotationFromRollPitchYaw(spec.rpy_rad.x(), spec.rpy_rad.y(), spec.rpy_rad.z()),
        spec.position_m);
  } catch (const std::runtime_error& e) {
    FailObstacle(scenario, i, name + ": " + e.what());
  }
  double reach = 0;
  for (const Eigen::Vector3d& v : mesh.vertices) reach = std::max(reach, v.cwiseAbs().maxCoeff());
  if (reach > scenario_range::kMaxCoordinateM) {
    FailObstacle(scenario, i,
                 name + " placed by its scale, rpy_deg and position reaches a coordinate of " +
                     FormatValue(reach) + " m, beyond the range [" +
                     FormatValue(-scenario_range::kMaxCoordinateM) + ", " +
                     FormatValue(scenario_range::kMaxCoordinateM) + "] m");
  }
  return mesh;
}

// Places obstacle i into `collision`, sanitised: its degenerate triangles (IsDegenerate) are
// dropped once placed, since a scale can flatten what the file drew well. Whether it is closed
// is decided before, and its inside test keeps them: a zero-area sliver between two triangles
// still closes the surface, and it never crosses the inside test's ray. Its collision geometry,
// appended to `checked`, is the sanitised mesh with its flat regions merged
// (MergeCoplanarTriangles): the same surface in fewer triangles, so that a check costs what the
// shape costs, not its tessellation. The inside test takes the merged mesh only when that is
// smaller and still closed (a T-junction opens it); otherwise the placed one, as before.
void AddObstacle(const Scenario& scenario, size_t i, const MeshFileEntry& file,
                 Scene::Collision* collision, std::vector<TriangleMesh>* checked) {
  TriangleMesh mesh = PlacedMesh(scenario, i, file.mesh);
  const bool closed = IsClosed(mesh);
  const TriangleMesh placed = closed ? mesh : TriangleMesh{};
  ObstacleReport report;
  report.triangles_read = file.report.triangles_read;
  report.vertices_welded = file.report.vertices_welded;
  report.triangles_dropped = DropDegenerateTriangles(&mesh);
  if (mesh.triangles.empty()) {
    FailObstacle(scenario, i,
                 "mesh '" + scenario.obstacles[i].mesh_path + "': all its " +
                     std::to_string(report.triangles_dropped) +
                     " triangles are degenerate once placed by its scale, rpy_deg and position "
                     "(thinner than " +
                     FormatValue(kDegenerateTriangleRatio) + " of their longest edge)");
  }
  TriangleMesh merged = MergeCoplanarTriangles(mesh);
  report.collision_triangles = merged.triangles.size();
  if (closed) {
    const bool smaller = merged.triangles.size() < mesh.triangles.size();
    collision->closed_obstacles.emplace_back(smaller && IsClosed(merged) ? merged : placed);
  }
  checked->push_back(std::move(merged));
  collision->closed.push_back(closed);
  collision->reports.push_back(report);
  collision->meshes.push_back(std::move(mesh));
}

// Every obstacle mesh of `scenario` in the world frame, in one BVH.
std::shared_ptr<const Scene::Collision> LoadObstacles(const Scenario& scenario,
                                                      const LoadLimits& limits) {
  auto collision = std::make_shared<Scene::Collision>();
  std::vector<TriangleMesh> checked;  // the collision geometry, freed once in the BVH
  {
    std::map<std::string, MeshFileEntry> files;  // freed before the BVH is built
    std::size_t triangles = 0;
    for (size_t i = 0; i < scenario.obstacles.size(); ++i) {
      const MeshFileEntry& file = MeshFile(scenario, i, limits, &files);
      triangles += file.mesh.triangles.size();
      if (triangles > limits.max_scene_triangles) {
        FailObstacle(scenario, i,
                     "mesh '" + scenario.obstacles[i].mesh_path + "' brings the scene to " +
                         std::to_string(triangles) + " triangles, more than " +
                         std::to_string(limits.max_scene_triangles) +
                         " (LoadLimits::max_scene_triangles)");
      }
      AddObstacle(scenario, i, file, collision.get(), &checked);
    }
  }
  if (!collision->meshes.empty()) {
    // Both checkers search the merged triangles: a check costs what the shape costs.
    collision->obstacles = BuildObstacleBvh(checked);
    collision->object = std::make_unique<fcl::CollisionObject<double>>(collision->obstacles);
    if (scenario.checker == Checker::kSat) {
      collision->triangles = std::make_unique<TriangleBvh>(checked);
    }
  }
  return collision;
}

// Validates before anything is built from the scenario, so that a bad value is reported with
// its key rather than by whatever it breaks first.
Scenario ValidatedScenario(Scenario scenario, const LoadLimits& limits) {
  ValidateScenario(scenario, limits);
  return scenario;
}

}  // namespace

Scene::Scene(Scenario scenario, const LoadLimits& limits)
    : Scene(Validated{}, ValidatedScenario(std::move(scenario), limits), nullptr, limits) {}

Scene::Scene(Validated, Scenario scenario, std::shared_ptr<const Collision> collision,
             const LoadLimits& limits)
    : scenario_(std::move(scenario)),
      body_(scenario_.body, scenario_.rope_length_m),
      collision_(collision ? std::move(collision) : LoadObstacles(scenario_, limits)) {
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * body_.triangle_count());
  for (const Eigen::Vector3i& t : body_.triangles()) {
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  }
  body_faces_ = std::move(faces);
}

Scene::~Scene() = default;

std::shared_ptr<const Scene> Scene::Load(const std::string& path, const LoadLimits& limits) {
  // LoadScenario validated every key: do not validate again.
  return std::shared_ptr<const Scene>(
      new Scene(Validated{}, LoadScenario(path, limits), nullptr, limits));
}

std::shared_ptr<const Scene> Scene::Load(const std::string& path, const LoadLimits& limits,
                                         const std::vector<ScenarioOverride>& overrides,
                                         std::optional<Checker> checker) {
  Scenario scenario = LoadScenario(path, limits, overrides);
  if (checker) scenario.checker = *checker;  // one of the enum's values: nothing to validate
  return std::shared_ptr<const Scene>(new Scene(Validated{}, std::move(scenario), nullptr, limits));
}

std::shared_ptr<const Scene> Scene::Load(const std::string& path, const LoadLimits& limits,
                                         Checker checker) {
  return Load(path, limits, {}, checker);
}

std::shared_ptr<const Scene> Scene::WithMargin(double margin_m) const {
  // The body builder validates the grown margins; nothing else changed.
  return std::shared_ptr<const Scene>(
      new Scene(Validated{}, WithTrackingMargin(scenario_, margin_m), collision_));
}

const std::vector<TriangleMesh>& Scene::obstacle_meshes() const { return collision_->meshes; }

bool Scene::obstacle_is_closed(int i) const { return collision_->closed[i]; }

const ObstacleReport& Scene::obstacle_report(int i) const { return collision_->reports[i]; }

StateRule Scene::Check(const FormationState& state, CollisionScratch* scratch) const {
  return CheckWithMargin(state, 0.0, scratch);
}

StateRule Scene::CheckRules(const FormationState& state) const {
  if (!state.allFinite()) return StateRule::kNonFinite;
  if ((state.head<3>().array() < scenario_.bounds_min_m.array()).any() ||
      (state.head<3>().array() > scenario_.bounds_max_m.array()).any()) {
    return StateRule::kOutOfBounds;
  }
  switch (CheckLimits(scenario_.limits, state)) {
    case LimitViolation::kNone:
      break;
    case LimitViolation::kNonFinite:
      return StateRule::kNonFinite;
    case LimitViolation::kDistanceBelowMin:
      return StateRule::kDistanceBelowMin;
    case LimitViolation::kDistanceAboveMax:
      return StateRule::kDistanceAboveMax;
    case LimitViolation::kThetaBelowMin:
      return StateRule::kThetaBelowMin;
    case LimitViolation::kThetaAboveMax:
      return StateRule::kThetaAboveMax;
  }
  if (!(state[kDistance] < scenario_.rope_length_m)) return StateRule::kTautRope;
  return StateRule::kValid;
}

StateRule Scene::CheckWithMargin(const FormationState& state, double margin_m,
                                 CollisionScratch* scratch) const {
  ++scratch->checks_;
  if (!(margin_m >= 0) || !std::isfinite(margin_m)) return StateRule::kNonFinite;
  if (const StateRule rule = CheckRules(state); rule != StateRule::kValid) return rule;
  if (!collision_->object) return StateRule::kValid;

  CollisionScratch::Impl& s = *scratch->impl_;
  FormationState local = state;
  local.head<4>().setZero();  // centre and yaw go into the transform
  const CatenaryError error = body_.Vertices(local, s.vertices->data(), margin_m);
  if (error == CatenaryError::kTaut) return StateRule::kTautRope;
  if (error != CatenaryError::kOk) return StateRule::kNonFinite;
  const fcl::Transform3<double> pose = BodyPose(state);
  bool touching;
  if (scenario_.checker == Checker::kSat) {
    s.sat.SetBody(s.vertices->data(), state[kTheta]);
    touching = SatTouchesObstacles(*collision_->triangles, *s.vertices, pose, s.sat);
  } else {
    touching = TouchesObstacles(*collision_->obstacles, collision_->object->getTransform(),
                                *s.convex, *s.vertices, pose, s.libccd, s.request, &s.result);
  }
  if (touching) return StateRule::kCollision;
  // No surface contact: the body is wholly inside or wholly outside each closed obstacle, and
  // its centre (strictly inside the body) tells which.
  for (const PointInMesh& closed : collision_->closed_obstacles) {
    if (closed.Contains(state.head<3>())) return StateRule::kInsideObstacle;
  }
  return StateRule::kValid;
}

StateRule Scene::Check(const FormationState& state) const {
  CollisionScratch scratch(*this);
  return Check(state, &scratch);
}

StateRule Scene::CheckUavs(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                           CollisionScratch* scratch, FormationState* state) const {
  if (!p1_world.allFinite() || !p2_world.allFinite()) return StateRule::kNonFinite;
  if ((p1_world - p2_world).norm() <= kCoincidentUavsM) return StateRule::kDistanceBelowMin;
  const FormationState composed = Compose(p1_world, p2_world);
  if (state != nullptr) *state = composed;
  return Check(composed, scratch);
}

double Scene::Clearance(const FormationState& state, CollisionScratch* scratch) const {
  if (!state.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  if (!collision_->object) return std::numeric_limits<double>::infinity();
  // The same body, frame and pose as Check.
  CollisionScratch::Impl& s = *scratch->impl_;
  FormationState local = state;
  local.head<4>().setZero();
  if (body_.Vertices(local, s.vertices->data()) != CatenaryError::kOk) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  s.convex->computeLocalAABB();
  s.object->setTransform(BodyPose(state));
  s.object->computeAABB();
  fcl::DistanceRequest<double> request;
  fcl::DistanceResult<double> result;
  // Obstacles (BVH) first: FCL's table holds mesh-versus-convex distances.
  fcl::distance(collision_->object.get(), s.object.get(), request, result);
  const double distance = result.min_distance;
  if (!(distance > 0)) return std::min(0.0, distance);
  for (const PointInMesh& closed : collision_->closed_obstacles) {
    if (closed.Contains(state.head<3>())) return -distance;
  }
  return distance;
}

}  // namespace tetherplan

// ---- The flown rope (execution monitor): the rope's links and the UAV spheres against the
// obstacle BVH ----
namespace tetherplan {
namespace {

// fcl::distance of `shape` at `pose` against the obstacles.
double ShapeDistance(const fcl::CollisionObject<double>& obstacles,
                     const std::shared_ptr<fcl::CollisionGeometry<double>>& shape,
                     const fcl::Transform3<double>& pose) {
  const fcl::CollisionObject<double> object(shape, pose);
  fcl::DistanceResult<double> result;
  fcl::distance(&obstacles, &object, fcl::DistanceRequest<double>(), result);
  return result.min_distance;
}

}  // namespace

Scene::RopeClearanceResult Scene::RopeClearance(const std::vector<Eigen::Vector3d>& nodes_world,
                                                double rope_radius_m) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : nodes_world) {
    if (!p.allFinite()) return {kNaN, kNaN};
  }
  if (nodes_world.size() < 2 || !(rope_radius_m >= 0)) return {kNaN, kNaN};
  if (!collision_->object) return {kInf, kInf};
  const fcl::CollisionObject<double>& obstacles = *collision_->object;
  // Not touching, a connected rope (or a UAV sphere) lies inside a closed obstacle when one of
  // its points does.
  const auto signed_clearance = [&](double distance,
                                    std::initializer_list<Eigen::Vector3d> points) {
    if (!(distance > 0)) return std::min(0.0, distance);
    for (const PointInMesh& closed : collision_->closed_obstacles) {
      for (const Eigen::Vector3d& p : points) {
        if (closed.Contains(p)) return -distance;
      }
    }
    return distance;
  };
  // The links as one BVH of degenerate triangles (a, b, b), the UAV centres as another of
  // points (p, p, p): each is one mesh-versus-mesh query with FCL's analytic triangle distances
  // and RSS bounds, far cheaper than GJK queries per capsule or sphere. A capsule's clearance
  // is its segment's minus the radius, a sphere's its centre's minus uav_radius.
  const auto distance_of = [&](const std::vector<Eigen::Vector3d>& points, bool as_segments) {
    const int count = static_cast<int>(points.size()) - (as_segments ? 1 : 0);
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
    model->beginModel(count, 2 * count);
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector3d& b = points[as_segments ? k + 1 : k];
      model->addTriangle(points[k], b, b);
    }
    model->endModel();
    return ShapeDistance(obstacles, model, fcl::Transform3<double>::Identity());
  };
  const double links_m = distance_of(nodes_world, true) - rope_radius_m;
  const double uavs_m =
      distance_of({nodes_world.front(), nodes_world.back()}, false) - scenario_.body.uav_radius_m;
  return {signed_clearance(links_m, {nodes_world.front()}),
          signed_clearance(uavs_m, {nodes_world.front(), nodes_world.back()})};
}

}  // namespace tetherplan
