#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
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

// The leader standing at p for the given durations: constant segments.
PiecewisePolynomial Standing(const Eigen::Vector3d& p, const std::vector<double>& durations_s) {
  PiecewisePolynomial::SegmentCoefficients c = PiecewisePolynomial::SegmentCoefficients::Zero();
  c.row(0) = p.transpose();
  return PiecewisePolynomial(durations_s, std::vector(durations_s.size(), c));
}

// One trajectory made of the segments of several, in order (each ends where the next starts).
PiecewisePolynomial Chain(const std::vector<PiecewisePolynomial>& pieces) {
  std::vector<double> durations;
  std::vector<PiecewisePolynomial::SegmentCoefficients> coefficients;
  for (const auto& piece : pieces) {
    for (int k = 0; k < piece.segment_count(); ++k) {
      durations.push_back(piece.durations_s()[k]);
      coefficients.push_back(piece.coefficients(k));
    }
  }
  return PiecewisePolynomial(durations, coefficients);
}

// UAV2 circling `centre` at `radius` m, one waypoint per second, over `seconds`.
PiecewisePolynomial Circling(const Eigen::Vector3d& centre, double radius, int seconds) {
  std::vector<Eigen::Vector3d> w;
  for (int i = 0; i <= seconds; ++i) {
    const double a = 2.0 * M_PI * i / 8.0;
    w.push_back(centre + radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  }
  return MinimumSnap(w, std::vector<double>(seconds, 1.0));
}

struct TrackingStats {
  double worst_dt_s = 0;       // max |recovered − true time|
  double worst_step_s = 0;     // max |(t_k − t_{k−1}) − period|: how far the answer jumps
  double worst_command_m = 0;  // max |tr2(recovered) − tr2(true)|
  int ambiguous = 0, by_expected = 0, by_stamp = 0, lookups = 0;
};

// Publishes tr1(k·period) (+ noise of `noise_m` rms) every period through the end, passing the
// elapsed period (and the true time as the stamp if `stamp`), and compares with the truth.
TrackingStats Track(const PiecewisePolynomial& tr1, const PiecewisePolynomial& tr2, double noise_m,
                    bool stamp, std::uint32_t seed, double period_s = 0.05) {
  SyncFollower follower(tr1, tr2);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m / std::sqrt(3.0));
  TrackingStats st;
  double previous = 0.0;
  for (int k = 0; k * period_s <= tr1.duration_s(); ++k) {
    const double t = k * period_s;
    Eigen::Vector3d w = tr1.Evaluate(t);
    if (noise_m > 0) w += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const auto r =
        follower.Lookup({w, stamp ? std::optional(t) : std::nullopt}, k > 0 ? period_s : 0.0);
    st.worst_dt_s = std::max(st.worst_dt_s, std::abs(r.t_s - t));
    if (k > 0) st.worst_step_s = std::max(st.worst_step_s, std::abs(r.t_s - previous - period_s));
    st.worst_command_m = std::max(st.worst_command_m, (r.command - tr2.Evaluate(t)).norm());
    st.ambiguous += r.ambiguous;
    st.by_expected += r.rule == SyncRule::kNearestExpected;
    st.by_stamp += r.rule == SyncRule::kStamp;
    EXPECT_EQ(r.command, tr2.Evaluate(r.t_s));
    ++st.lookups;
    previous = r.t_s;
  }
  return st;
}

// The seed's rule alone, as SyncFollower had it before ambiguities were detected: no speed
// threshold, no ambiguity margin, set-points without elapsed time or stamp.
TrackingStats TrackSeedRule(const PiecewisePolynomial& tr1, const PiecewisePolynomial& tr2,
                            double noise_m, std::uint32_t seed, double period_s = 0.05) {
  SyncFollower follower(tr1, tr2, SyncOptions{kTolerance_m, 0.0, 0.0});
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m / std::sqrt(3.0));
  TrackingStats st;
  for (int k = 0; k * period_s <= tr1.duration_s(); ++k) {
    const double t = k * period_s;
    Eigen::Vector3d w = tr1.Evaluate(t);
    if (noise_m > 0) w += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const auto r = follower.Lookup(w);
    st.worst_dt_s = std::max(st.worst_dt_s, std::abs(r.t_s - t));
    st.worst_command_m = std::max(st.worst_command_m, (r.command - tr2.Evaluate(t)).norm());
  }
  return st;
}

void Print(const char* name, const TrackingStats& with, const TrackingStats& without) {
  std::printf(
      "%s: %d lookups, %d ambiguous (%d expected, %d stamp); |t - t1| <= %.2e s, "
      "step jump <= %.2e s, command error <= %.2e m; seed's rule alone: %.2f s, %.3f m\n",
      name, with.lookups, with.ambiguous, with.by_expected, with.by_stamp, with.worst_dt_s,
      with.worst_step_s, with.worst_command_m, without.worst_dt_s, without.worst_command_m);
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
  int count = 0, moving = 0, ambiguous = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const auto plan = RandomPair(rng, 6 + trial);
    const auto& tr1 = plan.uav[0];
    SyncFollower follower(tr1, plan.uav[1], kTolerance_m);
    for (double t1 = 0.0; t1 <= tr1.duration_s(); t1 += 0.01) {
      const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
      const auto r = follower.Lookup({tr1.Evaluate(t1) + n, std::nullopt}, t1 > 0 ? 0.01 : 0.0);
      EXPECT_FALSE(r.exact);
      if (r.rule == SyncRule::kClosestPoint) {
        // The closest point is no farther than the true one.
        EXPECT_LE(r.residual_m, n.norm() + kTolerance_m) << "t1=" << t1;
        EXPECT_NEAR((tr1.Evaluate(r.t_s) - tr1.Evaluate(t1) - n).norm(), r.residual_m, 1e-12);
      } else {
        // Only where the leader was slow (these random paths never come near themselves).
        ++ambiguous;
        EXPECT_EQ(r.rule, SyncRule::kNearestExpected);
        EXPECT_LT(tr1.Evaluate(t1, 1).norm(), 0.06) << "t1=" << t1;
      }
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
  // The slow stretches at both ends of each flight (give or take a few at the threshold).
  EXPECT_GT(ambiguous, 0);
  EXPECT_LE(ambiguous, count - moving + 10);
  RecordProperty("noisy_lookups", count);
  RecordProperty("ambiguous_lookups", ambiguous);
  RecordProperty("worst_dt_us", static_cast<int>(worst_dt * 1e6));
  RecordProperty("mean_dt_us", static_cast<int>(sum_dt / moving * 1e6));
  std::printf(
      "noisy wp1 (1 mm): %d lookups, %d moving, %d ambiguous, |t - t1| mean %.2e s, "
      "worst %.2e s\n",
      count, moving, ambiguous, sum_dt / moving, worst_dt);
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

TEST(SyncFollower, PivotAboutStandingLeaderTracksTime) {
  // UAV1 stands still for 8 s while UAV2 circles it at 0.7 m: every t is a root.
  const Eigen::Vector3d p(1.0, 2.0, 1.5);
  const auto tr1 = Standing(p, {2.0, 2.0, 2.0, 2.0});
  const auto tr2 = Circling(p, 0.7, 8);
  const auto with = Track(tr1, tr2, 0.0, false, 1);
  const auto without = TrackSeedRule(tr1, tr2, 0.0, 1);
  Print("pivot", with, without);
  // The expected time, clamped to the stand, is the answer: exact up to rounding.
  EXPECT_EQ(with.ambiguous, with.lookups);
  EXPECT_EQ(with.by_expected, with.lookups);
  EXPECT_LE(with.worst_dt_s, 1e-9);
  EXPECT_LE(with.worst_command_m, 1e-8);
  // The seed's rule freezes UAV2 at its start (the failure this guards against).
  EXPECT_GT(without.worst_command_m, 1.0);
  // With stamps, the stamps.
  const auto stamped = Track(tr1, tr2, 0.0, true, 1);
  EXPECT_EQ(stamped.by_stamp, stamped.lookups);
  EXPECT_EQ(stamped.worst_dt_s, 0.0);
}

TEST(SyncFollower, StopPivotGoTracksTime) {
  // UAV1 flies to B, stands 3 s while UAV2 swings round it, flies on; rest-to-rest pieces.
  const Eigen::Vector3d a(0, 0, 1), b(2, 1, 1.5), c(3, -1, 1);
  const auto tr1 =
      Chain({MinimumSnap({a, b}, {2.0}), Standing(b, {1.0, 1.0, 1.0}), MinimumSnap({b, c}, {2.0})});
  const Eigen::Vector3d x(0.7, 0, 0), y(0, 0.7, 0);
  const auto tr2 =
      MinimumSnap({a - x, b - x, b - y, b + x, b + y, c + x}, {2.0, 1.0, 1.0, 1.0, 2.0});
  const auto with = Track(tr1, tr2, 0.0, false, 2);
  const auto without = TrackSeedRule(tr1, tr2, 0.0, 2);
  Print("stop-pivot-go", with, without);
  EXPECT_GT(with.by_expected, 50);
  // Entering and leaving the stand the leader is slow: its roots within the tolerance (1 µm)
  // span up to ~1 ms; elsewhere the answer is exact.
  EXPECT_LE(with.worst_dt_s, 2e-3);
  EXPECT_LE(with.worst_command_m, 2e-3);
  EXPECT_GT(without.worst_command_m, 0.5);
}

TEST(SyncFollower, NoisyHoverDoesNotJump) {
  // A leg to B, a hover there (three equal waypoints: minimum snap wiggles at mm/s), a leg on.
  const Eigen::Vector3d a(0, 0, 1), b(3, 1.5, 1.5), c(0.5, 3, 1.2);
  const auto tr1 = MinimumSnap({a, b, b, b, c}, {3.0, 1.5, 1.5, 3.0});
  const Eigen::Vector3d x(0.7, 0, 0), y(0, 0.7, 0);
  const auto tr2 = MinimumSnap({a + y, b + y, b + x, b - y, c - y}, {3.0, 1.5, 1.5, 3.0});
  for (std::uint32_t seed : {3u, 4u, 5u}) {
    const auto with = Track(tr1, tr2, 1e-3, false, seed);
    const auto without = TrackSeedRule(tr1, tr2, 1e-3, seed);
    Print("noisy hover", with, without);
    EXPECT_GT(with.by_expected, 10);
    // 1 mm of noise at the 0.05 m/s speed threshold is 20 ms; nothing near the seconds the
    // globally closest point jumps by.
    EXPECT_LE(with.worst_dt_s, 0.05);
    EXPECT_LE(with.worst_step_s, 0.05);
    EXPECT_LE(with.worst_command_m, 0.02);
    EXPECT_GT(without.worst_dt_s, 1.0);
  }
}

TEST(SyncFollower, NoisyFigureEightStaysOnItsBranch) {
  // Two laps of a figure-eight, crossing itself at the origin twice a lap; the second lap
  // 0.5 mm above the first, so that with 1 mm of set-point noise either lap is as close.
  std::vector<Eigen::Vector3d> w1, w2;
  for (int i = 0; i <= 32; ++i) {
    const double q = 4.0 * M_PI * i / 32.0;
    w1.emplace_back(1.5 * std::sin(q), 0.8 * std::sin(2.0 * q), i > 16 ? 1.5005 : 1.5);
    w2.push_back(w1.back() + Eigen::Vector3d(0.4 * std::cos(q), 0.0, -0.5));
  }
  const std::vector<double> durations(32, 0.5);
  const auto tr1 = MinimumSnap(w1, durations);
  const auto tr2 = MinimumSnap(w2, durations);
  for (std::uint32_t seed : {6u, 7u, 8u}) {
    const auto with = Track(tr1, tr2, 1e-3, false, seed);
    const auto without = TrackSeedRule(tr1, tr2, 1e-3, seed);
    Print("noisy figure-eight", with, without);
    EXPECT_GT(with.by_expected, 100);
    // Continuous: never the other branch or the other lap (1 s and more away in time).
    EXPECT_LE(with.worst_dt_s, 0.02);
    EXPECT_LE(with.worst_step_s, 0.02);
    EXPECT_LE(with.worst_command_m, 0.02);
    EXPECT_GT(without.worst_dt_s, 1.0);
    // Stamps answer every ambiguous lookup.
    const auto stamped = Track(tr1, tr2, 1e-3, true, seed);
    EXPECT_EQ(stamped.by_stamp, stamped.ambiguous);
    EXPECT_LE(stamped.worst_dt_s, 0.02);
  }
}

TEST(SyncFollower, RejectsBadOptionsAndMessages) {
  const auto tr = MinimumSnap({{0, 0, 0}, {1, 0, 0}}, {1.0});
  EXPECT_THROW(SyncFollower(tr, tr, SyncOptions{1e-6, -1.0, 0.01}), std::invalid_argument);
  EXPECT_THROW(SyncFollower(tr, tr, SyncOptions{1e-6, 0.05, std::nan("")}), std::invalid_argument);
  SyncFollower follower(tr, tr);
  const Eigen::Vector3d p = tr.Evaluate(0.5);
  EXPECT_THROW(follower.Lookup({p, std::nullopt}, -1.0), std::invalid_argument);
  EXPECT_THROW(follower.Lookup({p, std::nullopt}, INFINITY), std::invalid_argument);
  EXPECT_THROW(follower.Lookup({p, std::nan("")}, 0.0), std::invalid_argument);
  EXPECT_FALSE(follower.TryLookup({p, std::nullopt}, -1.0).has_value());
  const auto r = follower.Lookup({p, 0.25}, 0.1);  // unambiguous: the stamp is not needed
  EXPECT_EQ(r.rule, SyncRule::kRoot);
  EXPECT_FALSE(r.ambiguous);
  EXPECT_NEAR(r.t_s, 0.5, 1e-9);
}

}  // namespace
}  // namespace tetherplan
