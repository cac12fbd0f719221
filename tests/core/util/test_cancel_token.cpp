// CancelToken: requested, reset, and the Cancelled exception of ThrowIfCancelled; and that each
// long computation stops on a requested token instead of returning a result.

#include "core/util/cancel_token.h"

#include "core/execution/flight_plan.h"
#include "core/execution/fly.h"
#include "core/planning/formation_planner.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace tetherplan {
namespace {

TEST(CancelToken, RequestAndReset) {
  CancelToken token;
  EXPECT_FALSE(token.requested());
  EXPECT_FALSE(IsCancelled(&token));
  EXPECT_FALSE(IsCancelled(nullptr));
  EXPECT_NO_THROW(ThrowIfCancelled(&token, "x"));
  EXPECT_NO_THROW(ThrowIfCancelled(nullptr, "x"));
  token.Request();
  EXPECT_TRUE(token.requested());
  try {
    ThrowIfCancelled(&token, "planning");
    FAIL() << "no throw";
  } catch (const Cancelled& e) {
    EXPECT_EQ(std::string(e.what()), "planning cancelled");
  }
  token.Reset();
  EXPECT_FALSE(token.requested());
}

TEST(CancelToken, RequestedTokenStopsEveryStage) {
  const std::shared_ptr<const Scene> loaded = Scene::Load(testing::ScenarioFile("tunnel"));
  const Scene& scene = *loaded;
  CancelToken token;
  const PlanResult path =
      PlanFormationPath(*scene.WithMargin(0.02), RequestFromScenario(scene.scenario()));
  ASSERT_EQ(path.status, PlanStatus::kSolved);
  token.Request();
  EXPECT_THROW(PlanFormationPath(scene, RequestFromScenario(scene.scenario()), &token), Cancelled);
  EXPECT_THROW(PlanFlight(scene, path.formation, LimitsFromScenario(scene.scenario()), {}, &token),
               Cancelled);
  EXPECT_THROW(FlyPath(scene, path.formation, FlyOptionsFromScenario(scene.scenario()), {}, &token),
               Cancelled);
  const FlightPlan plan =
      PlanFlight(*scene.WithMargin(0.02), path.formation, LimitsFromScenario(scene.scenario()));
  ASSERT_TRUE(plan.valid);
  EXPECT_THROW(Simulate(scene, plan.trajectories, {}, {}, &token), Cancelled);
}

}  // namespace
}  // namespace tetherplan
