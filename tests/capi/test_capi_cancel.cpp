// Cancellation through the C ABI: a tp_cancel token requested from another thread or from the
// progress callback stops tp_plan, tp_fly and tp_fly_plan with TP_ERR_CANCELLED and NULL
// outputs, and a reset token lets the same options run to the end. Progress is counted in
// callbacks, not seconds; the only clock is a generous bound on joining a cancelled call (it
// would otherwise run for an hour).

#include "tetherplan.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <future>
#include <string>
#include <thread>

namespace {

// A cancelled call returns within 100 ms; this only catches a call that ignores the token.
constexpr std::chrono::seconds kJoinBound{60};

std::string Tunnel() {
  const std::string file = __FILE__;
  return file.substr(0, file.rfind("tests/capi/")) + "scenarios/tunnel/scenario.yaml";
}

class CapiCancel : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(tp_scene_load(&scene_, Tunnel().c_str()), TP_OK) << tp_last_error();
    ASSERT_EQ(tp_cancel_create(&cancel_), TP_OK) << tp_last_error();
  }
  void TearDown() override {
    tp_cancel_free(cancel_);
    tp_scene_free(scene_);
  }

  // The scenario's planning options with `cancel_` and an hour's time limit.
  tp_plan_options HourLongPlan(const char* algorithm) const {
    tp_plan_options plan;
    plan.version = TP_PLAN_OPTIONS_VERSION;
    EXPECT_EQ(tp_scene_plan_options(scene_, &plan), TP_OK);
    EXPECT_EQ(plan.cancel, nullptr);
    plan.algorithm = algorithm;
    plan.time_limit = 3600;
    plan.cancel = cancel_;
    return plan;
  }

  tp_scene* scene_ = nullptr;
  tp_cancel* cancel_ = nullptr;
};

// Waits for `done` within kJoinBound; a call that ignores the token would block the test for
// an hour, so it ends the process instead.
void JoinOrDie(std::future<int>& done) {
  if (done.wait_for(kJoinBound) != std::future_status::ready) {
    ADD_FAILURE() << "the cancelled call did not return";
    std::_Exit(1);
  }
}

TEST_F(CapiCancel, RequestFromAnotherThreadStopsPlanning) {
  // The tunnel grown by 0.25 m: start and goal stay valid, but no body passes the tunnel, so
  // without the token rrt would search for the whole hour.
  tp_scene* blocked = nullptr;
  ASSERT_EQ(tp_scene_with_margin(scene_, 0.25, &blocked), TP_OK) << tp_last_error();
  tp_plan_options plan = HourLongPlan("rrt");
  tp_path* budget_path = nullptr;
  ASSERT_EQ(tp_plan_with_budget(blocked, &plan, 20000, &budget_path), TP_OK) << tp_last_error();
  int outcome = -1;
  tp_path_outcome(budget_path, &outcome, nullptr);
  tp_path_free(budget_path);
  ASSERT_NE(outcome, TP_PLAN_SOLVED) << "the grown tunnel must be impassable";

  for (const char* algorithm : {"rrt", "rrtstar"}) {
    SCOPED_TRACE(algorithm);
    ASSERT_EQ(tp_cancel_reset(cancel_), TP_OK);
    plan = HourLongPlan(algorithm);
    tp_path* path = reinterpret_cast<tp_path*>(&plan);  // any non-NULL value: must become NULL
    std::future<int> done = std::async(std::launch::async, [&] {
      const int status = tp_plan(blocked, &plan, &path);
      return status == TP_OK ? TP_OK : (tp_last_error()[0] == '\0' ? 1 : status);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_EQ(done.wait_for(std::chrono::seconds(0)), std::future_status::timeout);
    ASSERT_EQ(tp_cancel_request(cancel_), TP_OK);
    JoinOrDie(done);
    EXPECT_EQ(done.get(), TP_ERR_CANCELLED);
    EXPECT_EQ(path, nullptr);
  }
  tp_scene_free(blocked);
}

// The progress callback's user data: requests the token once past `at` of the simulation.
struct ProgressProbe {
  tp_cancel* cancel = nullptr;
  double at = 0.1;
  int calls = 0, calls_after_request = 0;
  bool requested = false;
};

void Probe(double fraction, void* user) {
  auto* probe = static_cast<ProgressProbe*>(user);
  ++probe->calls;
  if (probe->requested) ++probe->calls_after_request;
  if (!probe->requested && fraction > probe->at) {
    probe->requested = true;
    tp_cancel_request(probe->cancel);
  }
}

tp_fly_options ProbedFly(ProgressProbe* probe) {
  tp_fly_options fly;
  tp_fly_options_init(&fly, TP_FLY_OPTIONS_VERSION);
  EXPECT_EQ(fly.cancel, nullptr);
  fly.monitor_clearance = 0;
  fly.progress = Probe;
  fly.progress_user = probe;
  fly.cancel = probe->cancel;
  return fly;
}

TEST_F(CapiCancel, ProgressCallbackStopsTheSimulation) {
  tp_plan_options plan = HourLongPlan("rrt");
  plan.cancel = nullptr;
  plan.time_limit = 10;
  // Planned with the body grown by the default tracking margin, so that tp_fly flies it.
  tp_scene* grown = nullptr;
  ASSERT_EQ(tp_scene_with_margin(scene_, 0.02, &grown), TP_OK) << tp_last_error();
  tp_path* path = nullptr;
  ASSERT_EQ(tp_plan_with_budget(grown, &plan, 200000, &path), TP_OK) << tp_last_error();
  tp_scene_free(grown);

  ProgressProbe probe;
  probe.cancel = cancel_;
  const tp_fly_options fly = ProbedFly(&probe);
  tp_flight* flight = reinterpret_cast<tp_flight*>(&probe);
  EXPECT_EQ(tp_fly(scene_, path, &fly, &flight), TP_ERR_CANCELLED);
  EXPECT_EQ(flight, nullptr);
  EXPECT_NE(std::string(tp_last_error()).find("tp_fly: simulation cancelled"), std::string::npos)
      << tp_last_error();
  EXPECT_TRUE(probe.requested);
  // Callbacks come every 1 % of the physics steps, checks every control step (25 steps at the
  // defaults): the next callback or so sees the stop.
  EXPECT_LE(probe.calls_after_request, 1);
  EXPECT_LT(probe.calls, 30);

  // Reset, and with a probe that never requests, the same options fly to the end.
  ASSERT_EQ(tp_cancel_reset(cancel_), TP_OK);
  probe = ProgressProbe{cancel_, 2.0};
  EXPECT_EQ(tp_fly(scene_, path, &fly, &flight), TP_OK) << tp_last_error();
  EXPECT_NE(flight, nullptr);
  EXPECT_FALSE(probe.requested);
  tp_flight_free(flight);
  tp_path_free(path);
}

TEST_F(CapiCancel, ProgressCallbackStopsPlanAndFly) {
  ProgressProbe probe;
  probe.cancel = cancel_;
  const tp_fly_options fly = ProbedFly(&probe);
  tp_path* path = nullptr;
  tp_flight* flight = nullptr;
  EXPECT_EQ(tp_fly_plan(scene_, nullptr, &fly, &path, &flight), TP_ERR_CANCELLED)
      << tp_last_error();
  EXPECT_EQ(path, nullptr);
  EXPECT_EQ(flight, nullptr);
  EXPECT_TRUE(probe.requested);
  EXPECT_LE(probe.calls_after_request, 1);
}

TEST_F(CapiCancel, VersionOneOptionsStillWork) {
  // A caller built against version 1 passes the shorter structs: they are read without the
  // token, and the init functions write only their fields.
  tp_plan_options plan;
  ASSERT_EQ(tp_plan_options_init(&plan, 1), TP_OK);
  EXPECT_EQ(plan.version, 1u);
  plan.time_limit = 10;
  tp_fly_options fly;
  ASSERT_EQ(tp_fly_options_init(&fly, 1), TP_OK);
  EXPECT_EQ(fly.version, 1u);
  fly.monitor_clearance = 0;
  fly.hover_after = 0;
  tp_path* path = nullptr;
  tp_flight* flight = nullptr;
  ASSERT_EQ(tp_fly_plan(scene_, &plan, &fly, &path, &flight), TP_OK) << tp_last_error();
  EXPECT_NE(flight, nullptr);
  tp_flight_free(flight);
  tp_path_free(path);
}

TEST(CapiCancelStatus, HasItsOwnString) {
  EXPECT_STREQ(tp_status_string(TP_ERR_CANCELLED), "cancelled");
  EXPECT_EQ(TP_ERR_CANCELLED, -8);
}

}  // namespace
