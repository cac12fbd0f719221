#include "core/execution/sim.h"

#include "core/execution/fly.h"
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
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace tetherplan {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN() { return std::numeric_limits<double>::quiet_NaN(); }

using testing::ScenarioDir;
using testing::ScenarioFile;
using testing::ShippedScenarios;
using testing::StateRad;  // yaw and theta in radians
using testing::WriteBoxStl;

Scenario FreeScenario() {
  Scenario s;
  s.name = "free";
  s.bounds_min_m = Eigen::Vector3d(-5, -5, 0);
  s.bounds_max_m = Eigen::Vector3d(5, 5, 5);
  s.start = StateRad(0, 0, 1, 0, 0.5, 0);
  s.goal = s.start;
  return s;
}

// Straight synchronised flight of a formation from `a` to `b` (no obstacles needed).
SynchronizedTrajectories Straight(const FormationState& a, const FormationState& b) {
  const UavPositions pa = Decompose(a), pb = Decompose(b);
  return PlanSynchronized({{pa.p1_world, pb.p1_world}, {pa.p2_world, pb.p2_world}},
                          TrajectoryLimits{});
}

// ---- CSV read-back ----

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
  double At(size_t row, const std::string& name) const { return rows[row][Column(name)]; }
  Eigen::Vector3d Vec(size_t row, const std::string& x, const std::string& y,
                      const std::string& z) const {
    return {At(row, x), At(row, y), At(row, z)};
  }
};

Csv ParseCsv(const std::string& text, std::string* header) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  *header = line;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) csv.columns.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(cell.c_str(), &end));
      EXPECT_EQ(*end, '\0') << "cell '" << cell << "'";
    }
    EXPECT_EQ(row.size(), csv.columns.size());
    csv.rows.push_back(row);
  }
  return csv;
}

// What the CSV itself says about a run, recomputed from positions with the scene.
struct CsvFigures {
  double rms[2] = {0, 0};
  double max[2] = {0, 0};
  double rms_overall = 0;
  double d_error_max = 0;
  double yaw_error_max = 0;
  int collisions = 0;
  int taut = 0;
};

CsvFigures Recheck(const Scene& scene, const Csv& csv) {
  CsvFigures f;
  CollisionScratch scratch(scene);
  double sq[2] = {0, 0};
  for (size_t i = 0; i < csv.rows.size(); ++i) {
    const Eigen::Vector3d p1 = csv.Vec(i, "x1", "y1", "z1");
    const Eigen::Vector3d p2 = csv.Vec(i, "x2", "y2", "z2");
    const Eigen::Vector3d r1 = csv.Vec(i, "rx1", "ry1", "rz1");
    const Eigen::Vector3d r2 = csv.Vec(i, "rx2", "ry2", "rz2");
    const double e[2] = {(p1 - r1).norm(), (p2 - r2).norm()};
    for (int j = 0; j < 2; ++j) {
      sq[j] += e[j] * e[j];
      f.max[j] = std::max(f.max[j], e[j]);
    }
    const FormationState actual = Compose(p1, p2);
    const FormationState planned = Compose(r1, r2);
    // The logged formation columns agree with the logged positions.
    EXPECT_NEAR(csv.At(i, "d"), actual[kDistance], 1e-6);
    EXPECT_NEAR(csv.At(i, "d_ref"), planned[kDistance], 1e-6);
    f.d_error_max = std::max(f.d_error_max, std::abs(actual[kDistance] - planned[kDistance]));
    f.yaw_error_max =
        std::max(f.yaw_error_max, std::abs(WrapAngle(csv.At(i, "yaw") - csv.At(i, "yaw_ref"))));
    const StateRule rule = scene.Check(actual, &scratch);
    if (rule == StateRule::kCollision || rule == StateRule::kInsideObstacle) ++f.collisions;
    if ((p1 - p2).norm() >= scene.scenario().rope_length_m) ++f.taut;
  }
  const double n = std::max<size_t>(1, csv.rows.size());
  f.rms[0] = std::sqrt(sq[0] / n);
  f.rms[1] = std::sqrt(sq[1] / n);
  f.rms_overall = std::sqrt((sq[0] + sq[1]) / (2 * n));
  return f;
}

void Print(const std::string& name, const char* what, const SimSummary& s) {
  std::cout << "[ sim      ] " << name << " (" << what << "): T " << s.flight_time_s << " s, RMS "
            << 1e3 * s.position_error_rms_m[0] << "/" << 1e3 * s.position_error_rms_m[1]
            << " mm, max " << 1e3 * s.position_error_max_m[0] << "/"
            << 1e3 * s.position_error_max_m[1] << " mm, |d err| " << 1e3 * s.distance_error_max_m
            << " mm, |yaw err| " << s.yaw_error_max_rad << " rad, |theta err| "
            << s.theta_error_max_rad << " rad, collisions " << s.collisions << ", taut "
            << s.taut_samples << ", min clearance " << 1e3 * s.min_clearance_m
            << " mm, MPC p50/p99 " << s.mpc_ms_median << "/" << s.mpc_ms_p99 << " ms, sync err max "
            << s.sync_error_max_s << " s, RTF " << s.real_time_factor << "\n";
}

// ---- Shipped scenarios: PlanAndFly (RRT, seed 1, 10 s), then fly disturbed too ----

// Path and flight are planned with the default tracking margin on the V body (FlyOptions):
// against the nominal body the planner's paths graze obstacles (well under 1 mm clearance), so
// any tracking error would count as a collision. Flight and monitor use the nominal scene.
struct Flight {
  std::shared_ptr<const Scene> scene;  // nominal: simulated and monitored
  FlyResult fly;                       // undisturbed (SimOptions defaults)
};

const Flight& FlightFor(const std::string& name) {
  static std::map<std::string, Flight> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Flight f;
  f.scene = Scene::Load(ScenarioFile(name));
  PlanRequest request = RequestFromScenario(f.scene->scenario());
  request.algorithm = "rrt";
  request.seed = 1;
  request = testing::ClockFree(request);
  const FlyOptions options = FlyOptionsFromScenario(f.scene->scenario());
  f.fly = PlanAndFly(*f.scene, request, options);
  std::cout << "[ planner  ] " << name << " (+" << 1e3 * options.tracking_margin_m
            << " mm margin): " << ToString(f.fly.path->status) << ", "
            << f.fly.path->formation.size() << " waypoints\n";
  return cache.emplace(name, std::move(f)).first->second;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {
 protected:
  // The scenario's flight: undisturbed from PlanAndFly, else flown again with `options`;
  // checks the summary against the CSV read back.
  void Fly(const SimOptions* options, SimSummary* summary, CsvFigures* figures) {
    ASSERT_TRUE(std::filesystem::exists(ScenarioFile(GetParam())))
        << ScenarioFile(GetParam())
        << " is missing: generate it with scripts/make_scenarios.py (or set "
           "TETHERPLAN_SCENARIO_DIR)";
    const Flight& f = FlightFor(GetParam());
    ASSERT_EQ(f.fly.path->status, PlanStatus::kSolved) << ToString(f.fly.path->status);
    ASSERT_TRUE(f.fly.flight_plan.valid) << f.fly.flight_plan.problem;
    const SimOptions undisturbed;
    const SimResult result = options == nullptr
                                 ? f.fly.sim
                                 : Simulate(*f.scene, f.fly.flight_plan.trajectories, *options);
    if (options == nullptr) options = &undisturbed;
    *summary = result.summary;
    std::ostringstream csv_text;
    WriteSimCsv(result, csv_text);
    std::string header;
    const Csv csv = ParseCsv(csv_text.str(), &header);
    const std::string required =
        "t,x1,y1,z1,x2,y2,z2,rx1,ry1,rz1,rx2,ry2,rz2,yaw,d,theta,yaw_ref,d_ref,theta_ref";
    EXPECT_EQ(header.rfind(required, 0), 0u) << header;
    ASSERT_EQ(csv.rows.size(), result.rows.size());
    ASSERT_EQ(static_cast<int>(csv.rows.size()), summary->samples);
    // Logged at log_rate_hz from 0 through the hover after the flight.
    EXPECT_NEAR(csv.rows.back()[0], summary->flight_time_s + options->hover_after_s,
                1.0 / options->log_rate_hz + 1e-9);
    *figures = Recheck(*f.scene, csv);
    // The summary agrees with the CSV.
    EXPECT_EQ(figures->collisions, summary->collisions);
    EXPECT_EQ(figures->taut, summary->taut_samples);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(figures->rms[j], summary->position_error_rms_m[j], 1e-6);
      EXPECT_NEAR(figures->max[j], summary->position_error_max_m[j], 1e-6);
    }
    EXPECT_NEAR(figures->d_error_max, summary->distance_error_max_m, 1e-6);
    EXPECT_NEAR(figures->yaw_error_max, summary->yaw_error_max_rad, 1e-6);
  }
};

TEST_P(ShippedScenario, TracksWithoutCollisionUndisturbed) {
  SimSummary s;
  CsvFigures csv;
  Fly(nullptr, &s, &csv);
  if (HasFatalFailure()) return;
  Print(GetParam(), "undisturbed", s);
  EXPECT_EQ(csv.collisions, 0);
  EXPECT_EQ(csv.taut, 0);
  EXPECT_EQ(s.rule_violations, 0);
  EXPECT_LE(csv.rms[0], 0.03);
  EXPECT_LE(csv.rms[1], 0.03);
  EXPECT_LE(csv.max[0], 0.10);
  EXPECT_LE(csv.max[1], 0.10);
  EXPECT_LE(csv.d_error_max, 0.05);
  EXPECT_GT(s.min_clearance_m, 0);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_LT(s.sync_error_max_s, 1e-3);
}

TEST_P(ShippedScenario, NoCollisionUnderDefaultDisturbance) {
  SimSummary s;
  CsvFigures csv;
  const SimOptions disturbed = DefaultDisturbance();
  Fly(&disturbed, &s, &csv);
  if (HasFatalFailure()) return;
  Print(GetParam(), "DefaultDisturbance", s);
  EXPECT_EQ(csv.collisions, 0);
  EXPECT_EQ(csv.taut, 0);
  EXPECT_GT(s.min_clearance_m, 0);
}

void PrintRope(const std::string& name, const char* what, const SimSummary& s) {
  const RopeSummary& r = s.rope;
  std::cout << "[ rope     ] " << name << " (" << what << "): rope clearance "
            << 1e3 * r.clearance_min_m << " mm, UAV clearance " << 1e3 * r.uav_clearance_min_m
            << " mm, collisions rope/UAV " << r.rope_collisions << "/" << r.uav_collisions
            << ", deviation from catenary " << 1e3 * r.deviation_max_m << " mm, outside body "
            << 1e3 * r.outside_body_max_m << " mm (" << r.outside_body_samples
            << " samples), tension max " << r.tension_max_n[0] << "/" << r.tension_max_n[1]
            << " N\n";
}

// The real rope and the real UAV: a lumped-mass rope that swings and pulls on a plant that is
// not the MPC's model (PlantParams defaults), compensated by the disturbance observer.
TEST_P(ShippedScenario, DynamicRopeAndDefaultPlantTrack) {
  SimSummary s;
  CsvFigures csv;
  SimOptions real;
  real.rope_model = RopeModel::kDynamic;
  real.plant_model = PlantModel::kScenario;
  real.certified_margin_m = FlyOptions{}.tracking_margin_m;
  Fly(&real, &s, &csv);
  if (HasFatalFailure()) return;
  Print(GetParam(), "dynamic rope, default plant", s);
  PrintRope(GetParam(), "dynamic rope, default plant", s);
  EXPECT_EQ(csv.collisions, 0);
  EXPECT_EQ(csv.taut, 0);
  EXPECT_EQ(s.rope.rope_collisions, 0);
  EXPECT_EQ(s.rope.uav_collisions, 0);
  EXPECT_LE(s.position_error_rms_overall_m, 0.03);
  EXPECT_LE(s.position_error_max_overall_m, 0.10);
  EXPECT_GT(s.rope.tension_max_n[0], 0.5 * 1.2 * 0.003 * 9.81);  // at least half its weight
  EXPECT_GT(s.rope.deviation_max_m, 0);
}

// The static rope is today's: nothing pulls, nothing deviates from the catenary.
TEST_P(ShippedScenario, StaticRopeMonitorSeesTheCatenary) {
  const SimSummary& s = FlightFor(GetParam()).fly.sim.summary;
  PrintRope(GetParam(), "static rope, nominal plant", s);
  EXPECT_EQ(s.rope.tension_max_n[0], 0);
  EXPECT_LT(s.rope.deviation_max_m, 1e-6);
  EXPECT_EQ(s.rope.rope_collisions, 0);
  EXPECT_FALSE(s.rope.left_body());
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenario, ::testing::ValuesIn(ShippedScenarios()),
                         [](const auto& param_info) { return param_info.param; });

// ---- Free space ----

TEST(Simulate, HoversInPlaceWithoutError) {
  const Scene scene(FreeScenario());
  const FormationState s = StateRad(0, 0, 1, 0, 0.5, 0);
  SimOptions options;
  options.hover_after_s = 2.0;
  const SimResult r = Simulate(scene, Straight(s, s), options);
  EXPECT_LT(r.summary.position_error_max_overall_m, 1e-6);
  EXPECT_TRUE(std::isinf(r.summary.min_clearance_m));
  EXPECT_EQ(r.summary.collisions, 0);
}

TEST(Simulate, YawErrorIsWrappedAcrossPi) {
  const Scene scene(FreeScenario());
  // The heading turns from 3.0 rad through π to −3.0 rad (UAV1 passing −x of UAV2).
  const SimResult r =
      Simulate(scene, Straight(StateRad(0, 0, 1, 3.0, 0.5, 0), StateRad(0, 1, 1.5, -3.0, 0.5, 0)));
  bool crossed = false;
  for (const SimRow& row : r.rows) crossed |= row.yaw < 0;
  EXPECT_TRUE(crossed) << "the test should exercise the ±π seam";
  EXPECT_LT(r.summary.yaw_error_max_rad, 0.05);
  for (const SimRow& row : r.rows) {
    EXPECT_GT(row.yaw, -kPi - 1e-12);
    EXPECT_LE(row.yaw, kPi + 1e-12);
  }
}

TEST(Simulate, SameSeedSameRunOtherSeedOtherRun) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1, 1, 1.5, 0.5, 0.7, 0.2));
  SimOptions options = DefaultDisturbance();
  options.hover_after_s = 0.2;
  const SimResult a = Simulate(scene, tr, options);
  const SimResult b = Simulate(scene, tr, options);
  options.seed = 2;
  const SimResult c = Simulate(scene, tr, options);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_EQ(a.rows.size(), c.rows.size());
  double ab = 0, ac = 0;
  for (size_t i = 0; i < a.rows.size(); ++i) {
    ab = std::max(ab, (a.rows[i].p1 - b.rows[i].p1).norm());
    ac = std::max(ac, (a.rows[i].p1 - c.rows[i].p1).norm());
  }
  EXPECT_EQ(ab, 0.0);
  EXPECT_GT(ac, 1e-4);
}

TEST(Simulate, DisturbanceObserverRemovesTheWindOffset) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(2, 0, 1, 0, 0.5, 0));
  SimOptions options;
  options.wind_mps2 = Eigen::Vector3d(0.3, -0.2, 0.1);
  options.hover_after_s = 3.0;
  const SimResult with = Simulate(scene, tr, options);
  options.disturbance_observer = false;
  const SimResult without = Simulate(scene, tr, options);
  const double final_with = (with.rows.back().p1 - with.rows.back().r1).norm();
  const double final_without = (without.rows.back().p1 - without.rows.back().r1).norm();
  std::cout << "[ observer ] final offset " << 1e3 * final_with << " mm with, "
            << 1e3 * final_without << " mm without; RMS "
            << 1e3 * with.summary.position_error_rms_overall_m << " / "
            << 1e3 * without.summary.position_error_rms_overall_m << " mm\n";
  EXPECT_LT(final_with, 3e-3);  // the MPC's stopping tolerance leaves a fraction of a mm
  EXPECT_GT(final_without, 0.02);
  EXPECT_GT(final_without, 10 * final_with);
  EXPECT_LT(with.summary.position_error_rms_overall_m,
            0.5 * without.summary.position_error_rms_overall_m);
}

TEST(Simulate, ObserverIsInertWithoutDisturbance) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1.5, -1, 2, 1.0, 0.8, -0.3));
  SimOptions options;
  options.hover_after_s = 0.2;
  const SimResult with = Simulate(scene, tr, options);
  options.disturbance_observer = false;
  const SimResult without = Simulate(scene, tr, options);
  ASSERT_EQ(with.rows.size(), without.rows.size());
  for (size_t i = 0; i < with.rows.size(); ++i) {
    ASSERT_LT((with.rows[i].p1 - without.rows[i].p1).norm(), 1e-9) << i;
    ASSERT_LT((with.rows[i].p2 - without.rows[i].p2).norm(), 1e-9) << i;
  }
}

TEST(Simulate, CommandDelayAndSlowPublishingStayStable) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(2, 1, 1.5, 0.5, 0.7, 0.2));
  SimOptions options;
  options.command_delay_s = 0.04;
  options.publish_period_s = 0.2;  // UAV2 extrapolates its recovered time between messages
  const SimResult r = Simulate(scene, tr, options);
  Print("free", "delay 40 ms, publish 5 Hz", r.summary);
  EXPECT_LT(r.summary.position_error_max_overall_m, 0.10);
  EXPECT_EQ(r.summary.taut_samples, 0);
  EXPECT_EQ(r.summary.sync_lookups, static_cast<int>(r.summary.simulated_time_s / 0.2) + 1);
  EXPECT_LT(r.summary.sync_error_max_s, 1e-3);
}

TEST(Simulate, PivotAboutStandingUav1KeepsUav2OnTime) {
  // UAV1 stands while UAV2 circles it at 0.6 m: every set-point of UAV1 is ambiguous, and
  // UAV2 keeps time by its own clock (or by UAV1's stamps).
  const Scene scene(FreeScenario());
  const Eigen::Vector3d centre(0, 0, 1.5);
  std::vector<Eigen::Vector3d> stand, circle;
  for (int i = 0; i <= 8; ++i) {
    const double a = 2.0 * M_PI * i / 8.0;
    stand.push_back(centre);
    circle.push_back(centre + 0.6 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  }
  SynchronizedTrajectories tr;
  tr.durations_s.assign(8, 1.5);
  tr.uav = {MinimumSnap(stand, tr.durations_s), MinimumSnap(circle, tr.durations_s)};
  SimOptions options;
  options.hover_after_s = 0.2;
  for (const bool stamp : {false, true}) {
    options.publish_stamp = stamp;
    const SimResult r = Simulate(scene, tr, options);
    Print("free", stamp ? "pivot, stamped" : "pivot", r.summary);
    EXPECT_EQ(r.summary.sync_ambiguous, r.summary.sync_lookups);
    EXPECT_EQ(r.summary.sync_by_stamp, stamp ? r.summary.sync_lookups : 0);
    EXPECT_EQ(r.summary.sync_by_expected, stamp ? 0 : r.summary.sync_lookups);
    EXPECT_LT(r.summary.sync_error_max_s, 1e-9);
    EXPECT_LT(r.summary.position_error_max_m[1], 0.05);
  }
}

TEST(Simulate, ConcurrentRunsMatchSerialRuns) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1, 1, 1.5, 0.5, 0.7, 0.2));
  SimOptions options = DefaultDisturbance();
  options.hover_after_s = 0.2;
  SimOptions other = options;
  other.seed = 7;
  const SimResult serial_a = Simulate(scene, tr, options);
  const SimResult serial_b = Simulate(scene, tr, other);
  SimResult a, b;
  std::thread ta([&] { a = Simulate(scene, tr, options); });
  std::thread tb([&] { b = Simulate(scene, tr, other); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.rows.size(), serial_a.rows.size());
  ASSERT_EQ(b.rows.size(), serial_b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(a.rows[i].p1, serial_a.rows[i].p1) << i;
    ASSERT_EQ(b.rows[i].p2, serial_b.rows[i].p2) << i;
  }
}

TEST(Simulate, ProgressIsMonotoneAndEndsAtOne) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1, 0, 1, 0, 0.5, 0));
  std::vector<double> calls;
  SimOptions options;
  options.hover_after_s = 0.1;
  Simulate(scene, tr, options, [&](double f) { calls.push_back(f); });
  ASSERT_GE(calls.size(), 10u);
  EXPECT_TRUE(std::is_sorted(calls.begin(), calls.end()));
  EXPECT_GE(calls.front(), 0.0);
  EXPECT_EQ(calls.back(), 1.0);
}

TEST(Simulate, RowsAtLogRate) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1, 0, 1, 0, 0.5, 0));
  SimOptions options;
  options.log_rate_hz = 50;
  options.hover_after_s = 0.5;
  const SimResult r = Simulate(scene, tr, options);
  ASSERT_GE(r.rows.size(), 2u);
  for (size_t i = 1; i < r.rows.size(); ++i) {
    EXPECT_NEAR(r.rows[i].t_s - r.rows[i - 1].t_s, 0.02, 1e-9);
  }
  EXPECT_NEAR(r.rows.back().t_s, r.summary.simulated_time_s, 0.02);
  EXPECT_EQ(r.summary.mpc_solves % 2, 0);
}

TEST(Simulate, InvalidInputThrows) {
  const Scene scene(FreeScenario());
  const auto tr = Straight(StateRad(0, 0, 1, 0, 0.5, 0), StateRad(1, 0, 1, 0, 0.5, 0));
  SimOptions options;
  options.control_rate_hz = 25;  // not 1 / mpc.step_s
  EXPECT_THROW(Simulate(scene, tr, options), std::invalid_argument);
  options = SimOptions();
  options.log_rate_hz = 300;  // not a whole number of 2 ms physics steps
  EXPECT_THROW(Simulate(scene, tr, options), std::invalid_argument);
  options = SimOptions();
  options.position_noise_m = -1;
  EXPECT_THROW(ValidateSimOptions(options), std::invalid_argument);
  options = SimOptions();
  options.observer_gain = 0;
  EXPECT_THROW(ValidateSimOptions(options), std::invalid_argument);
  SynchronizedTrajectories one = tr;
  one.uav.pop_back();
  EXPECT_THROW(Simulate(scene, one), std::invalid_argument);
}

TEST(Simulate, CsvHeaderAndNonFiniteCells) {
  SimResult r;
  SimRow row;
  row.p1 = row.p2 = row.r1 = row.r2 = Eigen::Vector3d::Zero();
  row.clearance_m = std::numeric_limits<double>::infinity();
  row.rope_low_z = std::numeric_limits<double>::quiet_NaN();
  r.rows.push_back(row);
  std::ostringstream out;
  WriteSimCsv(r, out);
  std::string header;
  const Csv csv = ParseCsv(out.str(), &header);
  EXPECT_EQ(header, SimCsvHeader());
  ASSERT_EQ(csv.rows.size(), 1u);
  EXPECT_TRUE(std::isinf(csv.At(0, "clearance")));
  EXPECT_TRUE(std::isnan(csv.At(0, "rope_low_z")));
}

// ---- Scene::Clearance ----

TEST(Clearance, MatchesTheGapToABox) {
  const std::string stl = ::testing::TempDir() + "/tetherplan_clearance_box.stl";
  WriteBoxStl(stl, {0, 0, 0}, {2, 2, 3});
  Scenario s = FreeScenario();
  ObstacleSpec box;
  box.mesh_path = stl;
  s.obstacles.push_back(box);
  const Scene scene(s);
  CollisionScratch scratch(scene);
  // At yaw 0 the body spans ±0.08 m across the formation plane (y): its face is `gap` from
  // the box's y = 0 face.
  for (double gap : {0.01, 0.05, 0.2}) {
    const FormationState state = StateRad(1, -0.08 - gap, 1.5, 0, 0.5, 0);
    EXPECT_EQ(scene.Check(state, &scratch), StateRule::kValid);
    EXPECT_NEAR(scene.Clearance(state, &scratch), gap, 2e-3) << gap;
  }
  const FormationState touching = StateRad(1, -0.05, 1.5, 0, 0.5, 0);
  EXPECT_EQ(scene.Check(touching, &scratch), StateRule::kCollision);
  EXPECT_LE(scene.Clearance(touching, &scratch), 0.0);
  const FormationState inside = StateRad(1, 1, 1.5, 0, 0.5, 0);
  EXPECT_EQ(scene.Check(inside, &scratch), StateRule::kInsideObstacle);
  EXPECT_LT(scene.Clearance(inside, &scratch), 0.0);
  FormationState taut = StateRad(1, -1, 1.5, 0, 1.3, 0);
  EXPECT_TRUE(std::isnan(scene.Clearance(taut, &scratch)));
}

TEST(RopeClearance, MatchesTheGapsToABoxAndTheBodyDistance) {
  const std::string stl = ::testing::TempDir() + "/tetherplan_rope_clearance_box.stl";
  WriteBoxStl(stl, {0, 0, 0}, {2, 2, 3});
  Scenario s = FreeScenario();
  ObstacleSpec box;
  box.mesh_path = stl;
  s.obstacles.push_back(box);
  const Scene scene(s);
  const double r = 0.005, uav = s.body.uav_radius_m;
  // A rope along x at y = −gap − r, its UAVs 0.3 m further out (y = −0.3 − gap − uav).
  for (double gap : {0.01, 0.05, 0.2}) {
    const double y = -gap - r;
    const std::vector<Eigen::Vector3d> nodes = {
        {0.5, -0.3 - gap - uav, 1.5}, {0.5, y, 1.5}, {1.5, y, 1.5}, {1.5, -0.3 - gap - uav, 1.5}};
    const Scene::RopeClearanceResult c = scene.RopeClearance(nodes, r);
    EXPECT_NEAR(c.rope_m, gap, 1e-9) << gap;
    EXPECT_NEAR(c.uavs_m, 0.3 + gap, 1e-9) << gap;
  }
  // Through the box's face, and wholly inside it.
  EXPECT_LE(scene.RopeClearance({{1, -0.5, 1.5}, {1, 0.5, 1.5}}, r).rope_m, 0.0);
  EXPECT_LT(scene.RopeClearance({{0.5, 1, 1.5}, {1.5, 1, 1.5}}, r).rope_m, 0.0);
  EXPECT_TRUE(std::isnan(scene.RopeClearance({{0, 0, kNaN()}, {1, 0, 0}}, r).rope_m));
  EXPECT_TRUE(std::isinf(Scene(FreeScenario()).RopeClearance({{0, 0, 1}, {1, 0, 1}}, r).rope_m));
}

TEST(RopeMonitor, MeasuresDistanceOutsideTheCertifiedBody) {
  const Scene scene(FreeScenario());
  const FormationState planned = StateRad(0, 0, 1.5, 0, 0.6, 0);
  const UavPositions p = Decompose(planned);
  std::vector<Eigen::Vector3d> nodes =
      StaticRopeNodes(p.p1_world, p.p2_world, scene.scenario().rope_length_m, 20);
  RopeMonitor plain(scene, 0.0, 0.005);
  const RopeSample inside = plain.Sample(nodes, planned);
  EXPECT_EQ(inside.outside_body_m, 0);
  EXPECT_LT(inside.deviation_m, 1e-9);
  // Pushed sideways by 0.2 m: outside the ±max(thickness, 2·uav_radius)/2 = ±0.08 m extrusion
  // by 0.12 m, and by 0.10 m of the body grown by a 2 cm margin; 0.2 m from the catenary.
  for (Eigen::Vector3d& q : nodes) q.y() += 0.2;
  nodes.front().y() -= 0.2;
  nodes.back().y() -= 0.2;
  const RopeSample swung = plain.Sample(nodes, planned);
  EXPECT_NEAR(swung.outside_body_m, 0.12, 1e-9);
  EXPECT_NEAR(RopeMonitor(scene, 0.02, 0.005).Sample(nodes, planned).outside_body_m, 0.10, 1e-9);
  EXPECT_NEAR(swung.deviation_m, 0.2, 1e-3);
}

// A rope swinging towards a box and back, sample by sample: the monitor's clearances are the
// exact ones wherever those are at most exact_below_m, lower bounds above it elsewhere, and it
// skips the FCL query on most samples far from the box.
TEST(RopeMonitor, ClearanceIsExactBelowItsThresholdAndABoundAbove) {
  const std::string stl = ::testing::TempDir() + "/tetherplan_rope_monitor_box.stl";
  WriteBoxStl(stl, {0, 0, 0}, {2, 2, 3});
  Scenario s = FreeScenario();
  ObstacleSpec box;
  box.mesh_path = stl;
  s.obstacles.push_back(box);
  const Scene scene(s);
  const double r = 0.005, below = 0.2;
  RopeMonitor monitor(scene, 0.0, r, below);
  const FormationState planned = StateRad(1, -1, 1.5, 0, 0.6, 0);
  int samples = 0, exact = 0, bounded = 0;
  for (int i = 0; i <= 400; ++i) {
    // From 1.2 m in front of the box's face (y = 0) to 2 cm from it and back, swinging.
    const double y = -0.02 - 1.18 * std::abs(std::cos(M_PI * i / 400.0));
    const double swing = 0.1 * std::sin(0.3 * i);
    const Eigen::Vector3d p1(1.3, y - 0.3, 1.5), p2(0.7, y - 0.3, 1.5);
    std::vector<Eigen::Vector3d> nodes = StaticRopeNodes(p1, p2, s.rope_length_m, 20);
    for (size_t k = 1; k + 1 < nodes.size(); ++k) nodes[k].y() += swing * std::sin(M_PI * k / 19);
    const Scene::RopeClearanceResult truth = scene.RopeClearance(nodes, r);
    const RopeSample got = monitor.Sample(nodes, planned);
    ++samples;
    for (const auto& [value, true_value] :
         {std::pair{got.clearance_m, truth.rope_m}, std::pair{got.uav_clearance_m, truth.uavs_m}}) {
      if (value == true_value) {
        ++exact;
      } else {
        ++bounded;
        EXPECT_GT(value, below) << i;
        EXPECT_LE(value, true_value + 1e-12) << i;  // the UAVs may not have moved
      }
      if (true_value <= below) {
        EXPECT_EQ(value, true_value) << i;
      }
    }
  }
  EXPECT_GT(bounded, 0);
  EXPECT_GT(exact, 0);
  EXPECT_LT(monitor.exact_queries(), samples / 2);
  // +inf: every sample queries.
  RopeMonitor always(scene, 0.0, r, std::numeric_limits<double>::infinity());
  const std::vector<Eigen::Vector3d> far = {{1.3, -1, 1.5}, {1, -1.2, 1.5}, {0.7, -1, 1.5}};
  for (int i = 0; i < 3; ++i) always.Sample(far, planned);
  EXPECT_EQ(always.exact_queries(), 3);
  EXPECT_THROW(RopeMonitor(scene, 0.0, r, -1), std::invalid_argument);
}

TEST(Clearance, InfiniteWithoutObstacles) {
  const Scene scene(FreeScenario());
  CollisionScratch scratch(scene);
  EXPECT_TRUE(std::isinf(scene.Clearance(StateRad(0, 0, 1, 0, 0.5, 0), &scratch)));
}

}  // namespace
}  // namespace tetherplan
