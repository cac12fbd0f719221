#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/execution/sync.h"
#include "core/execution/trajectory.h"

namespace tetherplan {
namespace {

constexpr double kTolerance_m = 1e-6;

std::vector<Eigen::Vector3d> RandomWaypoints(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<Eigen::Vector3d> w(n);
  for (auto& p : w) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return w;
}

// Leader and follower planned together, as the formation layer does.
SynchronizedTrajectories RandomPair(std::mt19937& rng, int n) {
  const auto w1 = RandomWaypoints(rng, n, 5.0);
  std::vector<Eigen::Vector3d> w2 = w1;
  std::normal_distribution<double> jitter(0.0, 0.3);
  for (auto& p : w2) p += Eigen::Vector3d(1.0 + jitter(rng), jitter(rng), jitter(rng));
  return PlanSynchronized({w1, w2}, {1.0, 1.5});
}

// Length of tr1 between two times: how far the leader really moved.
double ArcLength(const PiecewisePolynomial& p, double t_a, double t_b) {
  if (t_a > t_b) std::swap(t_a, t_b);
  const int n = 200;
  double length = 0.0;
  for (int i = 0; i < n; ++i) {
    length += (p.Evaluate(t_a + (t_b - t_a) * (i + 1) / n) - p.Evaluate(t_a + (t_b - t_a) * i / n))
                  .norm();
  }
  return length;
}

struct ReplayStats {
  int lookups = 0;
  int at_rest = 0;  // answers off in time because the leader had not moved
};

// Publishes tr1(i·step) for every i through the end (and a little past it) and checks each
// answer: the exact time, or, where the leader was at rest, a time showing the same point
// reached along a path of at most max_detour_m (the leader did not really move in between).
ReplayStats ExpectReplayRecoversTime(const PiecewisePolynomial& tr1, const PiecewisePolynomial& tr2,
                                     double step_s, double max_detour_m = 2 * kTolerance_m) {
  SyncFollower follower(tr1, tr2, kTolerance_m);
  ReplayStats stats;
  double previous_t = -1.0;
  for (int i = 0; i * step_s <= tr1.duration_s() + 5 * step_s; ++i) {
    const double t1 = std::min(i * step_s, tr1.duration_s());
    const Eigen::Vector3d wp1 = tr1.Evaluate(t1);
    const auto r = follower.Lookup(wp1);
    ++stats.lookups;
    EXPECT_TRUE(r.exact) << "t1=" << t1;
    EXPECT_LE(r.residual_m, kTolerance_m);
    EXPECT_LE((tr1.Evaluate(r.t_s) - wp1).norm(), kTolerance_m) << "t1=" << t1;
    EXPECT_GE(r.t_s, previous_t) << "t1=" << t1;
    EXPECT_EQ(r.command, tr2.Evaluate(r.t_s));
    if (std::abs(r.t_s - t1) > 1e-6) {
      ++stats.at_rest;
      EXPECT_LE(ArcLength(tr1, r.t_s, t1), max_detour_m)
          << "t1=" << t1 << " t=" << r.t_s << ": off in time while the leader moved";
    }
    previous_t = r.t_s;
  }
  return stats;
}

TEST(SyncFollower, ReplayRecoversPublishedTimes) {
  std::mt19937 rng(17);
  int lookups = 0, at_rest = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const auto plan = RandomPair(rng, 3 + 2 * trial);
    std::uniform_real_distribution<double> step(0.003, 0.05);
    const auto stats = ExpectReplayRecoversTime(plan.uav[0], plan.uav[1], step(rng));
    lookups += stats.lookups;
    at_rest += stats.at_rest;
  }
  RecordProperty("lookups", lookups);
  RecordProperty("answers_at_rest", at_rest);
  EXPECT_GT(lookups, 1000);
  EXPECT_LT(at_rest, lookups / 100);
}

TEST(SyncFollower, ConstantCoordinates) {
  std::mt19937 rng(23);
  // Level flight: z is constant on every segment.
  auto level1 = RandomWaypoints(rng, 6, 4.0);
  auto level2 = RandomWaypoints(rng, 6, 4.0);
  for (auto& p : level1) p.z() = 2.0;
  for (auto& p : level2) p.z() = 1.5;
  auto plan = PlanSynchronized({level1, level2}, {});
  ExpectReplayRecoversTime(plan.uav[0], plan.uav[1], 0.01);
  // Vertical flight: x and y constant. Where z turns (3 → 2 → 4) the leader passes the same
  // points twice within milliseconds, so the earlier visit is an equally valid answer there.
  std::vector<Eigen::Vector3d> up1, up2;
  for (double z : {0.0, 1.0, 3.0, 2.0, 4.0})
    up1.emplace_back(1.0, -2.0, z), up2.emplace_back(0.0, 0.0, z);
  plan = PlanSynchronized({up1, up2}, {});
  const auto stats = ExpectReplayRecoversTime(plan.uav[0], plan.uav[1], 0.01, 1e-4);
  EXPECT_LE(stats.at_rest, 10);
}

TEST(SyncFollower, LeaderAtRestKeepsThePreviousTime) {
  // The leader hovers while the follower moves: every t matches, so t must not jump ahead.
  const Eigen::Vector3d hover(1.0, 1.0, 2.0);
  const auto tr1 = MinimumSnap({hover, hover, hover}, {1.0, 2.0});
  const auto tr2 = MinimumSnap({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {1.0, 2.0});
  SyncFollower follower(tr1, tr2, kTolerance_m);
  for (int i = 0; i < 5; ++i) {
    const auto r = follower.Lookup(hover);
    EXPECT_TRUE(r.exact);
    EXPECT_EQ(r.t_s, 0.0);
    EXPECT_LE(r.residual_m, 1e-12);
  }
}

TEST(SyncFollower, RevisitedPointResolvedByPreviousAnswer) {
  // The leader returns to A at t = 2 (a knot) after starting there at t = 0.
  const Eigen::Vector3d a(0, 0, 1), b(3, 1, 1), c(1, 4, 2);
  const auto tr1 = MinimumSnap({a, b, a, c}, {1.0, 1.0, 1.5});
  const auto tr2 = MinimumSnap({a, a, a, a}, {1.0, 1.0, 1.5});
  SyncFollower follower(tr1, tr2, kTolerance_m);
  EXPECT_NEAR(follower.Lookup(a).t_s, 0.0, 1e-9);
  EXPECT_NEAR(follower.Lookup(tr1.Evaluate(1.2)).t_s, 1.2, 1e-9);
  EXPECT_NEAR(follower.Lookup(a).t_s, 2.0, 1e-9);
  EXPECT_NEAR(follower.Lookup(tr1.Evaluate(3.0)).t_s, 3.0, 1e-9);
  // An earlier point: nothing at or after t = 3, so the search restarts from the first segment.
  const auto back = follower.Lookup(tr1.Evaluate(0.5));
  EXPECT_TRUE(back.exact);
  EXPECT_NEAR(back.t_s, 0.5, 1e-9);
  // Reset forgets t = 0.5; A is found at its first visit again.
  EXPECT_NEAR(follower.Lookup(a).t_s, 2.0, 1e-9);
  follower.Reset();
  EXPECT_NEAR(follower.Lookup(a).t_s, 0.0, 1e-9);
}

TEST(SyncFollower, ResetRestartsFromFirstSegment) {
  std::mt19937 rng(31);
  const auto plan = RandomPair(rng, 8);
  const auto& tr1 = plan.uav[0];
  SyncFollower follower(tr1, plan.uav[1], kTolerance_m);
  const double late = 0.9 * tr1.duration_s(), early = 0.1 * tr1.duration_s();
  EXPECT_NEAR(follower.Lookup(tr1.Evaluate(late)).t_s, late, 1e-6);
  follower.Reset();
  const auto r = follower.Lookup(tr1.Evaluate(early));
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.t_s, early, 1e-6);
  ExpectReplayRecoversTime(tr1, plan.uav[1], 0.02);
}

TEST(SyncFollower, NoisyWaypointFallsBackToClosestPoint) {
  std::mt19937 rng(41);
  std::normal_distribution<double> noise(0.0, 1e-3 / std::sqrt(3.0));  // 1 mm rms
  double worst_dt = 0.0, sum_dt = 0.0;
  int count = 0, moving = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const auto plan = RandomPair(rng, 6 + trial);
    const auto& tr1 = plan.uav[0];
    SyncFollower follower(tr1, plan.uav[1], kTolerance_m);
    for (double t1 = 0.0; t1 <= tr1.duration_s(); t1 += 0.01) {
      const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
      const auto r = follower.Lookup(tr1.Evaluate(t1) + n);
      EXPECT_FALSE(r.exact);
      // The closest point is no farther than the true one.
      EXPECT_LE(r.residual_m, n.norm() + kTolerance_m) << "t1=" << t1;
      EXPECT_NEAR((tr1.Evaluate(r.t_s) - tr1.Evaluate(t1) - n).norm(), r.residual_m, 1e-12);
      // Time error is noise over speed: bound it where the leader moves.
      const double speed = tr1.Evaluate(t1, 1).norm();
      if (speed > 0.05) {
        ++moving;
        const double dt = std::abs(r.t_s - t1);
        worst_dt = std::max(worst_dt, dt);
        sum_dt += dt;
        EXPECT_LE(dt, 5e-3 / speed) << "t1=" << t1;
      }
      ++count;
    }
  }
  RecordProperty("noisy_lookups", count);
  RecordProperty("worst_dt_us", static_cast<int>(worst_dt * 1e6));
  RecordProperty("mean_dt_us", static_cast<int>(sum_dt / moving * 1e6));
  std::printf("noisy wp1 (1 mm): %d lookups, %d moving, |t - t1| mean %.2e s, worst %.2e s\n",
              count, moving, sum_dt / moving, worst_dt);
}

TEST(SyncFollower, SmallNoiseWithinToleranceIsStillExact) {
  std::mt19937 rng(43);
  const auto plan = RandomPair(rng, 5);
  const auto& tr1 = plan.uav[0];
  SyncFollower follower(tr1, plan.uav[1], 1e-3);
  std::normal_distribution<double> noise(0.0, 1e-5);
  for (double t1 = 0.0; t1 <= tr1.duration_s(); t1 += 0.05) {
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    const auto r = follower.Lookup(tr1.Evaluate(t1) + n);
    EXPECT_TRUE(r.exact) << "t1=" << t1;
    EXPECT_LE(r.residual_m, 1e-3);
  }
}

TEST(SyncFollower, RejectsBadInput) {
  const auto tr = MinimumSnap({{0, 0, 0}, {1, 0, 0}}, {1.0});
  EXPECT_THROW(SyncFollower(tr, tr, 0.0), std::invalid_argument);
  EXPECT_THROW(SyncFollower(tr, tr, -1.0), std::invalid_argument);
  EXPECT_THROW(SyncFollower(tr, tr, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  SyncFollower follower(tr, tr);
  EXPECT_NEAR(follower.Lookup(tr.Evaluate(0.6)).t_s, 0.6, 1e-9);
  const Eigen::Vector3d bad(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_THROW(follower.Lookup(bad), std::invalid_argument);
  EXPECT_FALSE(follower.TryLookup(bad).has_value());
  // The failed lookups left the state alone: 0.3 is before 0.6, so it takes the restart path.
  const auto r = follower.TryLookup(tr.Evaluate(0.3));
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->t_s, 0.3, 1e-9);
}

}  // namespace
}  // namespace tetherplan
