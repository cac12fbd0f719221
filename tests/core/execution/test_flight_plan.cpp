#include "core/execution/flight_plan.h"

#include "core/planning/formation_planner.h"
#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using testing::ScenarioDir;
using testing::ScenarioFile;
using testing::ShippedScenarios;
using testing::StateRad;  // yaw and theta in radians
using testing::WriteBoxStl;

// A formation path from the planner as the brief asks: RRT, seed 1, 10 s; one per scenario.
struct Planned {
  std::shared_ptr<const Scene> scene;
  PlanResult path;
};

const Planned& PlannedPath(const std::string& name) {
  static std::map<std::string, Planned> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Planned p;
  p.scene = Scene::Load(ScenarioFile(name));
  PlanRequest request = RequestFromScenario(p.scene->scenario());
  request.algorithm = "rrt";
  request.seed = 1;
  request = testing::ClockFree(request);
  p.path = PlanFormationPath(*p.scene, request);
  std::cout << "[ planner  ] " << name << ": " << ToString(p.path.status) << ", "
            << p.path.formation.size() << " waypoints\n";
  return cache.emplace(name, std::move(p)).first->second;
}

// Independent dense re-check of the flown formation: time step `dt`, Scene::Check and the
// slack-rope rule. Returns the number of failing samples and reports the first.
int DenseFailures(const Scene& scene, const SynchronizedTrajectories& tr, double dt,
                  std::string* first) {
  CollisionScratch scratch(scene);
  const double duration = tr.uav[0].duration_s();
  const int steps = static_cast<int>(std::ceil(duration / dt));
  int failures = 0;
  for (int i = 0; i <= steps; ++i) {
    const double t = std::min(duration, i * dt);
    const Eigen::Vector3d p1 = tr.uav[0].Evaluate(t);
    const Eigen::Vector3d p2 = tr.uav[1].Evaluate(t);
    StateRule rule = StateRule::kValid;
    if ((p1 - p2).norm() >= scene.scenario().rope_length_m) {
      rule = StateRule::kTautRope;
    } else {
      rule = scene.Check(Compose(p1, p2), &scratch);
    }
    if (rule != StateRule::kValid && failures++ == 0 && first) {
      *first = "t = " + std::to_string(t) + ": " + ToString(rule);
    }
  }
  return failures;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST(ShippedScenarios, ListCoversTheScenarioDirectory) {
  std::set<std::string> on_disk;
  ASSERT_TRUE(std::filesystem::is_directory(ScenarioDir()))
      << ScenarioDir() << " is missing: run scripts/make_scenarios.py";
  for (const auto& entry : std::filesystem::directory_iterator(ScenarioDir())) {
    if (std::filesystem::exists(entry.path() / "scenario.yaml")) {
      on_disk.insert(entry.path().filename().string());
    }
  }
  const std::set<std::string> listed(ShippedScenarios().begin(), ShippedScenarios().end());
  EXPECT_EQ(on_disk, listed);
}

TEST_P(ShippedScenario, PlannedPathBecomesAValidFlight) {
  ASSERT_TRUE(std::filesystem::exists(ScenarioFile(GetParam())))
      << ScenarioFile(GetParam())
      << " is missing: generate it with scripts/make_scenarios.py (or set "
         "TETHERPLAN_SCENARIO_DIR)";
  const Planned& planned = PlannedPath(GetParam());
  const Scene& scene = *planned.scene;
  ASSERT_TRUE(planned.path.status == PlanStatus::kSolved ||
              planned.path.status == PlanStatus::kApproximate)
      << ToString(planned.path.status);
  ASSERT_GE(planned.path.formation.size(), 2u);
  if (planned.path.status != PlanStatus::kSolved) {
    std::cout << "[ note     ] " << GetParam()
              << ": the planner's path ends short of the goal (approximate)\n";
  }

  const TrajectoryLimits limits = LimitsFromScenario(scene.scenario());
  FlightPlanOptions options;
  options.compute_clearance = true;
  const FlightPlan plan = PlanFlight(scene, planned.path.formation, limits, options);
  std::cout << "[ flight   ] " << GetParam() << ": valid " << plan.valid << ", " << plan.refinements
            << " refinements, " << plan.waypoints.size() << " waypoints, " << plan.samples_checked
            << " samples, T = " << plan.trajectories.uav[0].duration_s() << " s, duration ratio "
            << plan.duration_ratio << ", min clearance " << 1e3 * plan.min_clearance_m << " mm\n";
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_GT(plan.min_clearance_m, 0);
  EXPECT_TRUE(plan.problem.empty());
  EXPECT_EQ(plan.failed_segment, -1);
  EXPECT_LE(plan.duration_ratio, FlightPlanOptions().max_duration_ratio * (1 + 1e-9));
  ASSERT_EQ(plan.trajectories.uav.size(), 2u);
  const PiecewisePolynomial& tr1 = plan.trajectories.uav[0];
  const PiecewisePolynomial& tr2 = plan.trajectories.uav[1];
  ASSERT_EQ(tr1.segment_count() + 1, static_cast<int>(plan.waypoints.size()));
  EXPECT_EQ(tr1.durations_s(), tr2.durations_s());
  // The check grid: no UAV moves more than ~1 cm between samples.
  EXPECT_LE(plan.check_step_s * limits.v_max_mps, 0.01 + 1e-12);
  EXPECT_GE(plan.samples_checked, static_cast<int>(tr1.duration_s() / plan.check_step_s));

  // Independent re-check at a quarter of the step (≤ 2.5 mm per sample).
  std::string first;
  EXPECT_EQ(DenseFailures(scene, plan.trajectories, plan.check_step_s / 4, &first), 0) << first;

  // Every waypoint is hit at its knot; the input path is kept in order.
  for (size_t k = 0; k < plan.waypoints.size(); ++k) {
    const UavPositions p = Decompose(plan.waypoints[k]);
    const double t =
        k + 1 < plan.waypoints.size() ? tr1.segment_start_times_s()[k] : tr1.duration_s();
    EXPECT_LT((tr1.Evaluate(t) - p.p1_world).norm(), 1e-6) << "waypoint " << k;
    EXPECT_LT((tr2.Evaluate(t) - p.p2_world).norm(), 1e-6) << "waypoint " << k;
    EXPECT_EQ(scene.Check(plan.waypoints[k]), StateRule::kValid) << "waypoint " << k;
  }
  size_t next = 0;
  for (const FormationState& s : planned.path.formation) {
    while (next < plan.waypoints.size() && (plan.waypoints[next] - s).norm() > 1e-12) ++next;
    EXPECT_LT(next, plan.waypoints.size()) << "input waypoint missing from the flight plan";
  }
  EXPECT_LT((plan.waypoints.front() - planned.path.formation.front()).norm(), 1e-12);
  EXPECT_LT((plan.waypoints.back() - planned.path.formation.back()).norm(), 1e-12);

  // Limits, and rest at both ends.
  double v_peak = 0, a_peak = 0;
  for (const PiecewisePolynomial* tr : {&tr1, &tr2}) {
    for (double t = 0; t <= tr->duration_s(); t += 0.002) {
      v_peak = std::max(v_peak, tr->Evaluate(t, 1).norm());
      a_peak = std::max(a_peak, tr->Evaluate(t, 2).norm());
    }
    EXPECT_LT(tr->Evaluate(0, 1).norm(), 1e-9);
    EXPECT_LT(tr->Evaluate(tr->duration_s(), 1).norm(), 1e-9);
  }
  EXPECT_LE(v_peak, limits.v_max_mps * (1 + 1e-3));
  EXPECT_LE(a_peak, limits.a_max_mps2 * (1 + 1e-3));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenario, ::testing::ValuesIn(ShippedScenarios()),
                         [](const auto& param_info) { return param_info.param; });

// An L-shaped corridor around a pillar (inner walls) with outer walls, the formation flying
// along its middle at yaw 0 and d = 0.5 m, with 5 cm clearance on both sides of the straight
// segments. The min-snap curve through the corner waypoint swings wide (tens of cm) and so
// leaves the checked straight segments into the outer wall unless refined.
class Pillar : public ::testing::Test {
 protected:
  void SetUp() override {
    // Body at yaw 0, d = 0.5: x extent ±(0.25 + 0.08 + 0.05) = ±0.38, y extent ±0.08.
    const double clearance = 0.05;
    const double y_leg = -(0.08 + clearance);  // leg 1 runs along x at this y
    const double x_leg = -(0.38 + clearance);  // leg 2 runs along y at this x
    // Each test runs in its own process, in parallel under ctest -j: a directory of its own.
    const std::string dir = temp_dir_.path().string();
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes = {
        {{0, 0, 0}, {2, 2, 3}},                                       // pillar
        {{-1.5, 2 * y_leg - 0.2, 0}, {3, 2 * y_leg, 3}},              // below leg 1
        {{2 * x_leg - 0.2, 2 * y_leg - 0.2, 0}, {2 * x_leg, 3, 3}}};  // left of leg 2
    Scenario s;
    s.name = "pillar";
    s.rope_length_m = 1.2;
    s.bounds_min_m = Eigen::Vector3d(-3, -3, 0);
    s.bounds_max_m = Eigen::Vector3d(3, 3, 3);
    for (size_t i = 0; i < boxes.size(); ++i) {
      ObstacleSpec box;
      box.mesh_path = dir + "/tetherplan_pillar_" + std::to_string(i) + ".stl";
      WriteBoxStl(box.mesh_path, boxes[i].first, boxes[i].second);
      s.obstacles.push_back(box);
    }
    a_ = StateRad(2.5, y_leg, 1.5, 0, 0.5, 0);
    b_ = StateRad(x_leg, y_leg, 1.5, 0, 0.5, 0);
    c_ = StateRad(x_leg, 2.5, 1.5, 0, 0.5, 0);
    s.start = a_;
    s.goal = c_;
    scene_ = std::make_unique<Scene>(s);
  }
  testing::TempDir temp_dir_;
  std::unique_ptr<Scene> scene_;
  FormationState a_, b_, c_;
};

TEST_F(Pillar, StraightSegmentsAreFree) {
  CollisionScratch scratch(*scene_);
  for (const auto& [from, to] : {std::pair{a_, b_}, std::pair{b_, c_}}) {
    const int n = SegmentCount(from, to, 1.2, 0.005);
    for (int i = 0; i <= n; ++i) {
      EXPECT_EQ(scene_->Check(Interpolate(from, to, double(i) / n), &scratch), StateRule::kValid);
    }
  }
}

TEST_F(Pillar, WideCornerIsRepairedByRefinement) {
  const std::vector<FormationState> path = {a_, b_, c_};
  const TrajectoryLimits limits;

  // The plain min-snap flight through the three waypoints collides.
  FlightPlanOptions no_refinement;
  no_refinement.max_refinements = 0;
  const FlightPlan plain = PlanFlight(*scene_, path, limits, no_refinement);
  EXPECT_FALSE(plain.valid);
  EXPECT_EQ(plain.refinements, 0);
  EXPECT_EQ(plain.failed_rule, StateRule::kCollision);
  EXPECT_GE(plain.failed_path_segment, 0);
  EXPECT_NE(plain.problem.find("segment"), std::string::npos) << plain.problem;
  EXPECT_NE(plain.problem.find("collides"), std::string::npos) << plain.problem;
  std::string first;
  EXPECT_GT(DenseFailures(*scene_, plain.trajectories, 0.0025, &first), 0);

  const FlightPlan plan = PlanFlight(*scene_, path, limits);
  std::cout << "[ pillar   ] plain: " << plain.problem
            << "\n[ pillar   ] refined: " << plan.refinements << " refinements, "
            << plan.waypoints.size() << " waypoints\n";
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_GT(plan.refinements, 0);
  EXPECT_GT(plan.waypoints.size(), path.size());
  EXPECT_EQ(DenseFailures(*scene_, plan.trajectories, 0.0025, &first), 0) << first;
  // Inserted waypoints lie on the planned straight segments.
  for (const FormationState& w : plan.waypoints) {
    const bool on_ab = std::abs(w[kCentreY] - a_[kCentreY]) < 1e-12 &&
                       w[kCentreX] <= a_[kCentreX] + 1e-12 && w[kCentreX] >= b_[kCentreX] - 1e-12;
    const bool on_bc = std::abs(w[kCentreX] - b_[kCentreX]) < 1e-12 &&
                       w[kCentreY] >= b_[kCentreY] - 1e-12 && w[kCentreY] <= c_[kCentreY] + 1e-12;
    EXPECT_TRUE(on_ab || on_bc) << w.transpose();
  }
}

TEST_F(Pillar, ExhaustedBudgetNamesTheProblem) {
  FlightPlanOptions options;
  options.max_refinements = 0;
  const FlightPlan plan = PlanFlight(*scene_, {a_, b_, c_}, TrajectoryLimits{}, options);
  ASSERT_FALSE(plan.valid);
  EXPECT_NE(plan.problem.find("not repaired after 0 refinements"), std::string::npos)
      << plan.problem;
  EXPECT_GT(plan.samples_checked, 0);
}

TEST_F(Pillar, StraightPathNeedsNoRefinement) {
  const FlightPlan plan = PlanFlight(*scene_, {a_, b_}, TrajectoryLimits{});
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_EQ(plan.refinements, 0);
  EXPECT_EQ(plan.waypoints.size(), 2u);
  EXPECT_EQ(plan.samples_checked, plan.samples_checked_total);
  EXPECT_TRUE(std::isnan(plan.min_clearance_m));
  FlightPlanOptions options;
  options.compute_clearance = true;
  // Leg 1 keeps 5 cm from the pillar and the outer wall.
  EXPECT_NEAR(PlanFlight(*scene_, {a_, b_}, TrajectoryLimits{}, options).min_clearance_m, 0.05,
              2e-3);
}

TEST_F(Pillar, DuplicateWaypointsAreMerged) {
  const FlightPlan plan = PlanFlight(*scene_, {a_, a_, b_, b_}, TrajectoryLimits{});
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_EQ(plan.waypoints.size(), 2u);
}

TEST_F(Pillar, InvalidWaypointIsReported) {
  const FormationState inside = StateRad(1, 1, 1.5, 0, 0.5, 0);  // in the pillar
  const FlightPlan plan = PlanFlight(*scene_, {a_, inside}, TrajectoryLimits{});
  EXPECT_FALSE(plan.valid);
  EXPECT_EQ(plan.failed_rule, StateRule::kInsideObstacle);
  EXPECT_NE(plan.problem.find("formation waypoint 1"), std::string::npos) << plan.problem;
  EXPECT_TRUE(plan.trajectories.uav.empty());
}

TEST_F(Pillar, TrackingMarginGrowsTheBody) {
  const Scene inflated(WithTrackingMargin(scene_->scenario(), 0.01));
  EXPECT_DOUBLE_EQ(inflated.scenario().body.uav_radius_m,
                   scene_->scenario().body.uav_radius_m + 0.01);
  CollisionScratch nominal_scratch(*scene_), inflated_scratch(inflated);
  // Mid leg 1: the body faces the pillar and the outer wall across the formation plane.
  const FormationState mid = Interpolate(a_, b_, 0.5);
  const double nominal = scene_->Clearance(mid, &nominal_scratch);
  EXPECT_NEAR(nominal, 0.05, 2e-3);
  EXPECT_NEAR(inflated.Clearance(mid, &inflated_scratch), nominal - 0.01, 2e-3);
  // A flight planned with the margin keeps about that much room against the nominal body.
  FlightPlanOptions options;
  options.compute_clearance = true;
  const FlightPlan plan = PlanFlight(inflated, {a_, b_, c_}, TrajectoryLimits{}, options);
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_GT(plan.min_clearance_m, 0);
  const FlightPlan nominal_plan = PlanFlight(*scene_, plan.waypoints, TrajectoryLimits{}, options);
  ASSERT_TRUE(nominal_plan.valid) << nominal_plan.problem;
  EXPECT_GE(nominal_plan.min_clearance_m, plan.min_clearance_m + 0.01 - 2e-3);
  EXPECT_THROW(WithTrackingMargin(scene_->scenario(), -0.01), std::invalid_argument);
}

TEST_F(Pillar, InvalidInputThrows) {
  EXPECT_THROW(PlanFlight(*scene_, {a_}, TrajectoryLimits{}), std::invalid_argument);
  FormationState nan = a_;
  nan[kCentreX] = std::nan("");
  EXPECT_THROW(PlanFlight(*scene_, {a_, nan}, TrajectoryLimits{}), std::invalid_argument);
  FormationState zero = b_;
  zero[kDistance] = 0;
  EXPECT_THROW(PlanFlight(*scene_, {a_, zero}, TrajectoryLimits{}), std::invalid_argument);
  TrajectoryLimits bad;
  bad.v_max_mps = 0;
  EXPECT_THROW(PlanFlight(*scene_, {a_, b_}, bad), std::invalid_argument);
  FlightPlanOptions options;
  options.sample_spacing_m = 0;
  EXPECT_THROW(PlanFlight(*scene_, {a_, b_}, TrajectoryLimits{}, options), std::invalid_argument);
  options = FlightPlanOptions();
  options.max_duration_ratio = 1;
  EXPECT_THROW(ValidateFlightPlanOptions(options), std::invalid_argument);
}

}  // namespace
}  // namespace tetherplan
