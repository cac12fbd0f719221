#include "core/execution/fly.h"

#include "core/planning/formation_planner.h"
#include "core/world/scenario.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using testing::StateRad;  // yaw and theta in radians
using testing::WriteBoxStl;

// The formation flies along a wall (the box y in [0, 0.2]) at yaw 0 and d = 0.5 m, where the
// V body spans ±0.08 m in y: its face keeps `gap` from the wall.
class Wall : public ::testing::Test {
 protected:
  void SetUp() override {
    Scenario s;
    s.name = "wall";
    s.rope_length_m = 1.2;
    s.bounds_min_m = Eigen::Vector3d(-2, -2, 0);
    s.bounds_max_m = Eigen::Vector3d(4, 2, 3);
    ObstacleSpec box;
    // Each test runs in its own process, in parallel under ctest -j: a directory of its own.
    box.mesh_path = (temp_dir_.path() / "wall.stl").string();
    WriteBoxStl(box.mesh_path, {-1, 0, 0}, {3, 0.2, 3});
    s.obstacles.push_back(box);
    s.start = Along(0, 0.05);
    s.goal = Along(2, 0.05);
    s.flight.v_max_mps = 0.8;
    s.flight.a_max_mps2 = 1.5;
    scene_ = std::make_unique<Scene>(s);
    options_ = FlyOptionsFromScenario(s);
    options_.sim.hover_after_s = 0.2;
  }

  static FormationState Along(double x, double gap) {
    return StateRad(x, -(0.08 + gap), 1.5, 0, 0.5, 0);
  }

  testing::TempDir temp_dir_;
  std::unique_ptr<Scene> scene_;
  FlyOptions options_;
};

TEST_F(Wall, OptionsFromScenarioTakeItsFlightLimits) {
  EXPECT_EQ(options_.limits.v_max_mps, 0.8);
  EXPECT_EQ(options_.limits.a_max_mps2, 1.5);
  EXPECT_EQ(FlyOptions().tracking_margin_m, 0.02);
  EXPECT_NO_THROW(ValidateFlyOptions(options_));
}

TEST_F(Wall, ValidateNamesTheBadCertificationField) {
  FlyOptions o = options_;
  o.certification.max_rounds = -1;
  EXPECT_THROW(ValidateFlyOptions(o), std::invalid_argument);
  for (const double step : {0.0, 1.0, std::nan("")}) {
    o = options_;
    o.certification.speed_step = step;
    try {
      ValidateFlyOptions(o);
      ADD_FAILURE() << "no throw for speed_step " << step;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("FlyOptions::certification.speed_step"),
                std::string::npos)
          << error.what();
    }
  }
  o = options_;
  o.sim.rope_model = RopeModel::kDynamic;
  o.sim.monitor_rope = false;  // valid: flown, but nothing can certify the rope
  EXPECT_NO_THROW(ValidateFlyOptions(o));
}

TEST_F(Wall, AnUnmonitoredDynamicRopeIsFlownOnceAndNeverCertified) {
  FlyOptions o = options_;
  o.sim.rope_model = RopeModel::kDynamic;
  o.sim.monitor_rope = false;
  std::vector<double> fractions;
  const FlyResult r = FlyPath(*scene_, {Along(0, 0.05), Along(2, 0.05)}, o,
                              [&](double f) { fractions.push_back(f); });
  ASSERT_TRUE(r.flight_plan.valid);
  EXPECT_FALSE(r.certification.certified);
  EXPECT_EQ(r.certification.rounds, 0);
  EXPECT_NE(r.certification.problem.find("not monitored"), std::string::npos)
      << r.certification.problem;
  ASSERT_FALSE(fractions.empty());
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
}

TEST_F(Wall, ValidateNamesTheBadField) {
  const auto expect_field = [](const FlyOptions& options, const std::string& field) {
    try {
      ValidateFlyOptions(options);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  };
  FlyOptions o = options_;
  o.tracking_margin_m = -0.01;
  expect_field(o, "FlyOptions::tracking_margin_m");
  o.tracking_margin_m = std::nan("");
  expect_field(o, "FlyOptions::tracking_margin_m");
  o = options_;
  o.limits.v_max_mps = 0;
  expect_field(o, "FlyOptions::limits.v_max_mps");
  o = options_;
  o.limits.a_max_mps2 = INFINITY;
  expect_field(o, "FlyOptions::limits.a_max_mps2");
  o = options_;
  o.flight_plan.sample_spacing_m = 0;
  expect_field(o, "FlightPlanOptions::sample_spacing_m");
  o = options_;
  o.sim.physics_rate_hz = -1;
  expect_field(o, "SimOptions::physics_rate_hz");
  // Bad options fail before any work.
  o = options_;
  o.tracking_margin_m = -1;
  EXPECT_THROW(FlyPath(*scene_, {Along(0, 0.05), Along(2, 0.05)}, o), std::invalid_argument);
  EXPECT_THROW(PlanAndFly(*scene_, RequestFromScenario(scene_->scenario()), o),
               std::invalid_argument);
}

TEST_F(Wall, FlyPathChecksInTheGrownSceneAndFliesInTheNominalOne) {
  const std::vector<FormationState> path = {Along(0, 0.05), Along(2, 0.05)};
  const FlyResult r = FlyPath(*scene_, path, options_);
  ASSERT_TRUE(r.flight_plan.valid) << r.flight_plan.problem;
  EXPECT_FALSE(r.path.has_value());
  ASSERT_NE(r.grown_scene, nullptr);
  EXPECT_DOUBLE_EQ(r.grown_scene->scenario().body.uav_radius_m,
                   scene_->scenario().body.uav_radius_m + 0.02);

  // The same steps by hand, bit for bit.
  const Scene grown(WithTrackingMargin(scene_->scenario(), 0.02));
  const FlightPlan plan = PlanFlight(grown, path, options_.limits, options_.flight_plan);
  ASSERT_TRUE(plan.valid) << plan.problem;
  EXPECT_EQ(plan.waypoints, r.flight_plan.waypoints);
  EXPECT_EQ(plan.trajectories.durations_s, r.flight_plan.trajectories.durations_s);
  const SimResult sim = Simulate(*scene_, plan.trajectories, options_.sim);
  ASSERT_EQ(sim.rows.size(), r.sim.rows.size());
  for (size_t i = 0; i < sim.rows.size(); ++i) {
    ASSERT_EQ(sim.rows[i].p1, r.sim.rows[i].p1) << i;
    ASSERT_EQ(sim.rows[i].p2, r.sim.rows[i].p2) << i;
    ASSERT_EQ(sim.rows[i].clearance_m, r.sim.rows[i].clearance_m) << i;
  }
  // The monitor measured against the nominal body: about the 5 cm gap, not the grown 3 cm.
  EXPECT_GT(r.sim.summary.min_clearance_m, 0.04);
  EXPECT_EQ(r.sim.summary.collisions, 0);
}

TEST_F(Wall, TheMarginDecidesWhetherAPathNearTheWallIsFlown) {
  const std::vector<FormationState> path = {Along(0, 0.015), Along(2, 0.015)};
  const FlyResult grazing = FlyPath(*scene_, path, options_);
  EXPECT_FALSE(grazing.flight_plan.valid);
  EXPECT_EQ(grazing.flight_plan.failed_rule, StateRule::kCollision);
  EXPECT_NE(grazing.flight_plan.problem.find("formation waypoint 0"), std::string::npos)
      << grazing.flight_plan.problem;
  EXPECT_TRUE(grazing.sim.rows.empty());

  FlyOptions small_margin = options_;
  small_margin.tracking_margin_m = 0.01;
  const FlyResult flown = FlyPath(*scene_, path, small_margin);
  EXPECT_TRUE(flown.flight_plan.valid) << flown.flight_plan.problem;
  EXPECT_FALSE(flown.sim.rows.empty());
}

TEST_F(Wall, PlanAndFlyPlansInTheGrownScene) {
  PlanRequest request = RequestFromScenario(scene_->scenario());
  request = testing::ClockFree(request);
  const FlyResult r = PlanAndFly(*scene_, request, options_);
  ASSERT_TRUE(r.path.has_value());
  ASSERT_EQ(r.path->status, PlanStatus::kSolved);
  const Scene grown(WithTrackingMargin(scene_->scenario(), 0.02));
  EXPECT_EQ(r.path->formation, PlanFormationPath(grown, request).formation);
  CollisionScratch scratch(*r.grown_scene);
  for (const FormationState& s : r.path->formation) {
    EXPECT_EQ(r.grown_scene->Check(s, &scratch), StateRule::kValid) << s.transpose();
  }
  ASSERT_TRUE(r.flight_plan.valid) << r.flight_plan.problem;
  EXPECT_FALSE(r.sim.rows.empty());
  EXPECT_EQ(r.sim.summary.collisions, 0);
}

TEST_F(Wall, PlanAndFlyFliesOnlyASolvedPath) {
  PlanRequest request = RequestFromScenario(scene_->scenario());
  request.override_endpoints = true;
  request.start = Along(0, 0.05);
  request.goal = Along(2, 0.015);  // free in the nominal scene, not in the grown one
  const FlyResult r = PlanAndFly(*scene_, request, options_);
  ASSERT_TRUE(r.path.has_value());
  EXPECT_EQ(r.path->status, PlanStatus::kInvalidGoal);
  EXPECT_EQ(r.path->failed_rule, StateRule::kCollision);
  EXPECT_FALSE(r.flight_plan.valid);
  EXPECT_TRUE(r.flight_plan.trajectories.uav.empty());
  EXPECT_NE(r.flight_plan.problem.find("not solved"), std::string::npos) << r.flight_plan.problem;
  EXPECT_TRUE(r.sim.rows.empty());
}

// ---- Certification against the dynamic rope, on the shipped corridor_turn ----

// corridor_turn's path (RRT, seed 1, clock-free) planned once in the grown scene.
struct CorridorTurn {
  std::shared_ptr<const Scene> scene;
  std::vector<FormationState> path;
  // The scenario's, with the dynamic rope, the default plant and v_max = 2 m/s: at the
  // scenario's 1 m/s the converged MPC keeps the rope inside the body without repair.
  FlyOptions options;
};

const CorridorTurn& GetCorridorTurn() {
  static const CorridorTurn c = [] {
    CorridorTurn t;
    t.scene = Scene::Load(testing::ScenarioFile("corridor_turn"));
    PlanRequest request = RequestFromScenario(t.scene->scenario());
    request.algorithm = "rrt";
    request.seed = 1;
    request = testing::ClockFree(request);
    t.options = FlyOptionsFromScenario(t.scene->scenario());
    const PlanResult planned =
        PlanFormationPath(*t.scene->WithMargin(t.options.tracking_margin_m), request);
    if (planned.status == PlanStatus::kSolved) t.path = planned.formation;
    t.options.sim.rope_model = RopeModel::kDynamic;
    t.options.sim.plant_model = PlantModel::kScenario;
    t.options.limits.v_max_mps = 2.0;
    return t;
  }();
  return c;
}

void Print(const char* what, const FlyResult& r) {
  const RopeCertification& c = r.certification;
  std::cout << "[ certify  ] corridor_turn, " << what << ": certified " << c.certified
            << ", speed factor " << c.speed_factor << ", rounds " << c.rounds << ", outside "
            << 1e3 * c.outside_body_max_m << " mm, rope clearance " << 1e3 * c.rope_clearance_min_m
            << " mm, flight " << r.sim.summary.flight_time_s << " s"
            << (c.problem.empty() ? "" : ", problem: ") << c.problem << "\n";
}

TEST(Certification, RepairBringsTheDynamicRopeOfCorridorTurnInsideItsBody) {
  const CorridorTurn& t = GetCorridorTurn();
  ASSERT_FALSE(t.path.empty());
  const FlyResult r = FlyPath(*t.scene, t.path, t.options);
  Print("dynamic rope, default plant", r);
  ASSERT_TRUE(r.flight_plan.valid) << r.flight_plan.problem;
  const RopeCertification& c = r.certification;
  EXPECT_TRUE(c.certified) << c.problem;
  EXPECT_TRUE(c.problem.empty());
  // At full speed the rope swings out of the body (measured: 24.7 mm in 108 samples).
  EXPECT_GE(c.rounds, 1);
  EXPECT_LE(c.rounds, t.options.certification.max_rounds);
  EXPECT_DOUBLE_EQ(c.speed_factor, std::pow(t.options.certification.speed_step, c.rounds));
  const SimSummary& s = r.sim.summary;
  EXPECT_FALSE(s.rope.left_body());
  EXPECT_EQ(c.outside_body_max_m, 0);
  EXPECT_EQ(c.rope_clearance_min_m, s.rope.clearance_min_m);
  EXPECT_GT(c.rope_clearance_min_m, 0);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.rope.rope_collisions, 0);
  EXPECT_EQ(s.rope.uav_collisions, 0);

  // The repaired flight is the one PlanFlight makes at the slowed limits, flown by hand.
  TrajectoryLimits slowed = t.options.limits;
  slowed.v_max_mps *= c.speed_factor;
  slowed.a_max_mps2 *= c.speed_factor * c.speed_factor;
  const FlightPlan plan = PlanFlight(*r.grown_scene, t.path, slowed, t.options.flight_plan);
  EXPECT_EQ(plan.trajectories.durations_s, r.flight_plan.trajectories.durations_s);
}

TEST(Certification, ABudgetOfNoRoundsReportsWhyTheFlightIsNotCertified) {
  const CorridorTurn& t = GetCorridorTurn();
  ASSERT_FALSE(t.path.empty());
  FlyOptions options = t.options;
  options.certification.max_rounds = 0;
  const FlyResult r = FlyPath(*t.scene, t.path, options);
  Print("budget 0", r);
  ASSERT_TRUE(r.flight_plan.valid) << r.flight_plan.problem;
  const RopeCertification& c = r.certification;
  EXPECT_FALSE(c.certified);
  EXPECT_EQ(c.rounds, 0);
  EXPECT_EQ(c.speed_factor, 1);
  EXPECT_GT(c.outside_body_max_m, 0);
  EXPECT_EQ(c.outside_body_max_m, r.sim.summary.rope.outside_body_max_m);
  EXPECT_NE(c.problem.find("left the certified body"), std::string::npos) << c.problem;
  EXPECT_NE(c.problem.find("budget of 0"), std::string::npos) << c.problem;

  // Without repair: the same flight, the same verdict, another reason.
  options.certification.max_rounds = 5;
  options.certification.repair = false;
  const FlyResult unrepaired = FlyPath(*t.scene, t.path, options);
  EXPECT_FALSE(unrepaired.certification.certified);
  EXPECT_EQ(unrepaired.certification.outside_body_max_m, c.outside_body_max_m);
  EXPECT_NE(unrepaired.certification.problem.find("repair is off"), std::string::npos)
      << unrepaired.certification.problem;
}

TEST(Certification, AStaticRopeFlightIsFlownOnceAndUnchanged) {
  const CorridorTurn& t = GetCorridorTurn();
  ASSERT_FALSE(t.path.empty());
  FlyOptions options = FlyOptionsFromScenario(t.scene->scenario());
  const FlyResult certified = FlyPath(*t.scene, t.path, options);
  options.certification.repair = false;
  const FlyResult plain = FlyPath(*t.scene, t.path, options);
  ASSERT_TRUE(plain.flight_plan.valid) << plain.flight_plan.problem;
  EXPECT_EQ(certified.flight_plan.waypoints, plain.flight_plan.waypoints);
  EXPECT_EQ(certified.flight_plan.trajectories.durations_s,
            plain.flight_plan.trajectories.durations_s);
  ASSERT_EQ(certified.sim.rows.size(), plain.sim.rows.size());
  for (size_t i = 0; i < plain.sim.rows.size(); ++i) {
    ASSERT_EQ(certified.sim.rows[i].p1, plain.sim.rows[i].p1) << i;
    ASSERT_EQ(certified.sim.rows[i].p2, plain.sim.rows[i].p2) << i;
    ASSERT_EQ(certified.sim.rows[i].clearance_m, plain.sim.rows[i].clearance_m) << i;
  }
  EXPECT_TRUE(certified.certification.certified) << certified.certification.problem;
  EXPECT_EQ(certified.certification.rounds, 0);
  EXPECT_EQ(certified.certification.speed_factor, 1);
}

TEST(Certification, CancellingStopsTheRepairLoop) {
  const CorridorTurn& t = GetCorridorTurn();
  ASSERT_FALSE(t.path.empty());
  CancelToken cancel;
  int finished_flights = 0;
  // The first flight finishes, then the token is requested: the repair round must not run.
  const auto progress = [&](double fraction) {
    if (fraction >= 1 && ++finished_flights == 1) cancel.Request();
  };
  EXPECT_THROW(FlyPath(*t.scene, t.path, t.options, progress, &cancel), Cancelled);
  EXPECT_EQ(finished_flights, 1);
}

}  // namespace
}  // namespace tetherplan
