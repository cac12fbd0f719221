// Tests for core/motion_check: the sampling of straight motions (SegmentCount, Interpolate) and
// the MotionChecker, whose verdict must equal Scene::CheckWithMargin of every sample in order
// (plain, and with a clearance) — the brute-force oracle — on random motions through the
// shipped scenarios.

#include "core/planning/motion_check.h"

#include "core/geometry/catenary.h"
#include "core/world/scene.h"
#include "tests/core/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;
using testing::kDeg;
using testing::State;

// ---------------------------------------------------------------------------------------------
// SegmentCount and Interpolate.

// Motions in the continuity test (TETHERPLAN_CONTINUITY_MOTIONS overrides: the sanitized preset
// lowers it; the Release run keeps the default).
long ContinuityMotions() {
  if (const char* text = std::getenv("TETHERPLAN_CONTINUITY_MOTIONS")) {
    return std::max(1L, std::atol(text));
  }
  return 10'000;
}

// The continuity property (docs/motion_continuity.md): between two consecutive samples of
// SegmentCount, no UAV and no rope point (at a fixed arc length, the catenary evaluated
// directly) travels more than the resolution. Each segment is sub-sampled 50×; the polyline
// through the sub-samples is no longer than the path it follows, so its length must stay within
// the resolution. Motions of all kinds, from slack to nearly taut (d up to 0.99 L) and steep
// (|θ| up to 80°) ropes.
TEST(SegmentCount, NoPointTravelsMoreThanTheResolutionBetweenSamples) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  constexpr int kSubSamples = 50, kRopePoints = 16;
  const long motions = ContinuityMotions();
  double worst_ratio = 0;
  long segments = 0;
  std::vector<Vec3> previous, now;
  for (long trial = 0; trial < motions; ++trial) {
    const double rope = uniform(0.8, 2.0), resolution = uniform(0.005, 0.05);
    const double d_max = (unit(rng) < 0.3 ? 0.99 : 0.92) * rope;
    const double theta_max = (unit(rng) < 0.3 ? 80 : 60) * kDeg;
    FormationState a =
        State(uniform(-1, 1), uniform(-1, 1), uniform(0, 2), uniform(-180, 180), 0, 0);
    a[kDistance] = uniform(0.05 * rope, d_max);
    a[kTheta] = uniform(-theta_max, theta_max);
    FormationState b = a;
    // Short motions of one or several components, as the planners make them.
    const double scale = std::pow(10.0, uniform(-2.5, -0.5));
    if (unit(rng) < 0.5)
      b.head<3>() += scale * Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    if (unit(rng) < 0.5) b[kYaw] = WrapAngle(b[kYaw] + scale * uniform(-2, 2));
    if (unit(rng) < 0.7)
      b[kDistance] = std::clamp(b[kDistance] + scale * uniform(-1, 1), 0.05 * rope, d_max);
    if (unit(rng) < 0.7)
      b[kTheta] = std::clamp(b[kTheta] + scale * uniform(-2, 2), -theta_max, theta_max);
    const int n = SegmentCount(a, b, rope, resolution);
    ASSERT_GE(n, 1);
    auto points = [&](const FormationState& s, std::vector<Vec3>* out) {
      const UavPositions p = Decompose(s);
      const Catenary c = Catenary::SolveOrThrow(p.p1_world, p.p2_world, rope);
      out->clear();
      out->push_back(p.p1_world);
      out->push_back(p.p2_world);
      for (int k = 0; k <= kRopePoints; ++k)
        out->push_back(c.PointAtArcLength(rope * k / kRopePoints));
    };
    for (int i = 0; i < n; ++i, ++segments) {
      points(Interpolate(a, b, double(i) / n), &previous);
      std::vector<double> length(previous.size(), 0.0);
      for (int j = 1; j <= kSubSamples; ++j) {
        points(Interpolate(a, b, (i + double(j) / kSubSamples) / n), &now);
        for (size_t k = 0; k < now.size(); ++k) length[k] += (now[k] - previous[k]).norm();
        previous.swap(now);
      }
      for (const double l : length) {
        ASSERT_LE(l, resolution * (1 + 1e-9))
            << "trial " << trial << ", segment " << i << " of " << n;
        worst_ratio = std::max(worst_ratio, l / resolution);
      }
    }
  }
  // Tight: some point uses most of the resolution.
  EXPECT_GT(worst_ratio, 0.9);
  EXPECT_GE(segments, motions);
}

TEST(SegmentCount, IdenticalStatesNeedOneSegmentAndBadResolutionThrows) {
  const FormationState a = State(0, 0, 1, 30, 0.6, 10);
  EXPECT_EQ(SegmentCount(a, a, 1.2, 0.01), 1);
  FormationState b = a;
  b[kCentreX] += 0.1;  // 0.1 m of pure translation: exactly 10 segments of 1 cm
  EXPECT_EQ(SegmentCount(a, b, 1.2, 0.01), 10);
  EXPECT_THROW(SegmentCount(a, b, 1.2, 0), std::invalid_argument);
  EXPECT_THROW(SegmentCount(a, b, 1.2, std::nan("")), std::invalid_argument);
}

TEST(Interpolate, LinearWithYawAlongTheShorterArc) {
  const FormationState a = State(0, 0, 1, 170, 0.4, -10);
  const FormationState b = State(1, 2, 3, -170, 0.8, 30);
  const FormationState mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(mid[kCentreX], 0.5, 1e-15);
  EXPECT_NEAR(mid[kCentreY], 1.0, 1e-15);
  EXPECT_NEAR(mid[kCentreZ], 2.0, 1e-15);
  EXPECT_NEAR(std::abs(mid[kYaw]), M_PI, 1e-12);  // through ±180°, not through 0
  EXPECT_NEAR(mid[kDistance], 0.6, 1e-15);
  EXPECT_NEAR(mid[kTheta], 10 * kDeg, 1e-15);
  const FormationState quarter = Interpolate(a, b, 0.25);
  EXPECT_NEAR(quarter[kYaw], 175 * kDeg, 1e-12);
  EXPECT_EQ(Interpolate(a, b, 0), a);
  const FormationState end = Interpolate(a, b, 1);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(end[i], b[i], 1e-12) << i;
}

// ---------------------------------------------------------------------------------------------
// MotionChecker against the sample-by-sample oracle.

struct Brute {
  int samples = 0, first_invalid = 0;
  StateRule rule = StateRule::kValid;
};

// clearance_m at every sample; end_clearance_m at the last one (b).
Brute SampleBySample(const Scene& scene, const FormationState& a, const FormationState& b,
                     double resolution_m, CollisionScratch* scratch, double clearance_m = 0,
                     double end_clearance_m = 0) {
  Brute out;
  out.samples = SegmentCount(a, b, scene.scenario().rope_length_m, resolution_m);
  for (int k = 1; k <= out.samples; ++k) {
    const FormationState s = k == out.samples ? b : Interpolate(a, b, double(k) / out.samples);
    const StateRule rule =
        scene.CheckWithMargin(s, k == out.samples ? end_clearance_m : clearance_m, scratch);
    if (rule != StateRule::kValid) {
      out.first_invalid = k;
      out.rule = rule;
      break;
    }
  }
  return out;
}

FormationState RandomState(const Scenario& sc, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  FormationState s;
  for (int i = 0; i < 3; ++i)
    s[i] = sc.bounds_min_m[i] + (sc.bounds_max_m[i] - sc.bounds_min_m[i]) * unit(rng);
  s[kYaw] = -M_PI + 2 * M_PI * unit(rng);
  s[kDistance] =
      sc.limits.distance_min_m + (sc.limits.distance_max_m - sc.limits.distance_min_m) * unit(rng);
  s[kTheta] =
      sc.limits.theta_min_rad + (sc.limits.theta_max_rad - sc.limits.theta_min_rad) * unit(rng);
  return s;
}

TEST(MotionChecker, VerdictEqualsSampleBySampleCheckOnTheShippedScenarios) {
  std::mt19937_64 rng(90210);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  long total_samples = 0, total_queries = 0, certified = 0;
  for (const std::string& name : testing::ShippedScenarios()) {
    SCOPED_TRACE(name);
    const auto scene = Scene::Load(testing::ScenarioFile(name));
    const Scenario& sc = scene->scenario();
    const double resolution = 0.01;
    MotionChecker ordered(*scene, resolution), any_order(*scene, resolution);
    CollisionScratch scratch(*scene);
    int valid = 0, interior_failures = 0, rule_failures = 0, kept_stricter = 0;
    for (int trial = 0; trial < 600; ++trial) {
      // Starts: valid states, half of them near the start-goal line (the passages), and a few
      // that break a rule (above the bounds). Neither side checks the start.
      FormationState a;
      const bool broken_start = unit(rng) < 0.03;
      do {
        a = RandomState(sc, rng);
        if (unit(rng) < 0.5) {
          const double t = unit(rng);
          a.head<3>() = (1 - t) * sc.start.head<3>() + t * sc.goal.head<3>() +
                        Vec3(uniform(-0.3, 0.3), uniform(-0.3, 0.3), uniform(-0.3, 0.3));
        }
      } while (!broken_start && scene->Check(a, &scratch) != StateRule::kValid);
      if (broken_start) a[kCentreZ] = sc.bounds_max_m.z() + 0.05;
      // Ends: motions from 1 cm to 1.5 m, a tenth of them left unclamped (may break limits).
      const double reach = std::pow(10.0, uniform(-2, 0.2));
      FormationState b = a;
      b.head<3>() += reach * Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      b[kYaw] = WrapAngle(b[kYaw] + reach * uniform(-1.5, 1.5));
      b[kDistance] += reach * uniform(-0.5, 0.5);
      b[kTheta] += reach * uniform(-1, 1);
      if (unit(rng) > 0.1) {
        for (int i = 0; i < 3; ++i) b[i] = std::clamp(b[i], sc.bounds_min_m[i], sc.bounds_max_m[i]);
        b[kDistance] = std::clamp(b[kDistance], sc.limits.distance_min_m, sc.limits.distance_max_m);
        b[kTheta] = std::clamp(b[kTheta], sc.limits.theta_min_rad, sc.limits.theta_max_rad);
      }
      const Brute want = SampleBySample(*scene, a, b, resolution, &scratch);
      const MotionChecker::Verdict got = ordered.FirstInvalid(a, b);
      ASSERT_EQ(got.samples, want.samples) << "trial " << trial;
      ASSERT_EQ(got.first_invalid, want.first_invalid)
          << "trial " << trial << " of " << want.samples;
      ASSERT_EQ(got.rule, want.rule) << "trial " << trial;
      ASSERT_EQ(any_order.IsValid(a, b), want.first_invalid == 0) << "trial " << trial;
      // With a clearance of half the resolution, and every fourth end exempt as a goal.
      MotionChecker kept(*scene, resolution, 0.5 * resolution);
      const bool exempt = trial % 4 == 0;
      kept.ExemptEnd(a);  // a motion's start is never checked: exempting it changes nothing
      if (exempt) kept.ExemptEnd(b);
      const Brute want_kept = SampleBySample(*scene, a, b, resolution, &scratch, 0.5 * resolution,
                                             exempt ? 0.0 : 0.5 * resolution);
      const MotionChecker::Verdict got_kept = kept.FirstInvalid(a, b);
      ASSERT_EQ(got_kept.first_invalid, want_kept.first_invalid) << "trial " << trial;
      ASSERT_EQ(got_kept.rule, want_kept.rule) << "trial " << trial;
      ASSERT_EQ(kept.IsValid(a, b), want_kept.first_invalid == 0) << "trial " << trial;
      kept_stricter += want_kept.first_invalid != 0 && want.first_invalid == 0;
      total_samples += 2 * want.samples;
      if (want.first_invalid == 0)
        ++valid;
      else if (broken_start || scene->CheckRules(b) != StateRule::kValid)
        ++rule_failures;
      else if (want.first_invalid < want.samples)
        ++interior_failures;
    }
    total_queries += ordered.queries() + any_order.queries();
    certified += ordered.certified() + any_order.certified();
    // Every kind of outcome occurred.
    EXPECT_GE(valid, 100);
    EXPECT_GE(interior_failures, 30);
    EXPECT_GE(rule_failures, 5);
    EXPECT_GE(kept_stricter, 1);  // the clearance rejected a motion that plain checks accept
  }
  // The point of the checker: most samples were certified rather than queried.
  EXPECT_GT(certified, total_samples / 2);
  EXPECT_LT(total_queries, total_samples / 3);
}

TEST(MotionChecker, LongFreeMotionNeedsFewQueries) {
  const auto scene = Scene::Load(testing::ScenarioFile("tunnel"));
  MotionChecker checker(*scene, 0.01);
  // 1.5 m up the free space before the tunnel entrance, turning and widening on the way.
  const FormationState a = State(-1.0, 0, 1.0, 90, 0.5, 0);
  const FormationState b = State(-1.0, 0.5, 2.4, 120, 0.8, 20);
  ASSERT_EQ(scene->Check(a), StateRule::kValid);
  ASSERT_EQ(scene->Check(b), StateRule::kValid);
  const MotionChecker::Verdict verdict = checker.FirstInvalid(a, b);
  EXPECT_EQ(verdict.first_invalid, 0);
  EXPECT_GE(verdict.samples, 150);
  EXPECT_LE(checker.queries(), verdict.samples / 10);
  // Down into the ground: the first sample that touches it is reported, with its rule.
  const FormationState inside = State(-1.0, 0, 0.05, 90, 0.5, 0);
  ASSERT_EQ(scene->Check(inside), StateRule::kCollision);
  EXPECT_FALSE(checker.IsValid(a, inside));
  const MotionChecker::Verdict into = checker.FirstInvalid(a, inside);
  EXPECT_GT(into.first_invalid, 1);
  EXPECT_EQ(into.rule, StateRule::kCollision);
}

TEST(MotionChecker, BadResolutionOrClearanceThrowsNamingTheArgument) {
  const auto scene = Scene::Load(testing::ScenarioFile("tunnel"));
  auto message = [&](double resolution_m, double clearance_m) -> std::string {
    try {
      MotionChecker checker(*scene, resolution_m, clearance_m);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  for (const double resolution_m : {0.0, -0.01, std::nan(""), HUGE_VAL}) {
    SCOPED_TRACE(resolution_m);
    EXPECT_NE(message(resolution_m, 0).find("MotionChecker: resolution_m must be finite and > 0"),
              std::string::npos)
        << message(resolution_m, 0);
  }
  for (const double clearance_m : {-0.001, std::nan(""), HUGE_VAL}) {
    SCOPED_TRACE(clearance_m);
    EXPECT_NE(message(0.01, clearance_m).find("MotionChecker: clearance_m must be finite and >= 0"),
              std::string::npos)
        << message(0.01, clearance_m);
  }
  EXPECT_EQ(message(0.01, 0), "no exception");
}

}  // namespace
}  // namespace tetherplan
