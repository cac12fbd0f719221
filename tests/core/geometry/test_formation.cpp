// Property tests for core/formation: s = [x, y, z, yaw, d, theta] <-> the two UAV positions.

#include "core/geometry/formation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using Vec3 = Eigen::Vector3d;
using ld = long double;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr ld kPiL = 3.141592653589793238462643383279502884L;

// Angle difference modulo 2π (long double), in [−π, π].
double AngleGap(double a, double b) {
  ld d = std::fmod(ld(a) - ld(b), 2 * kPiL);
  if (d > kPiL) d -= 2 * kPiL;
  if (d < -kPiL) d += 2 * kPiL;
  return double(std::abs(d));
}

struct Sampler {
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> unit{0.0, 1.0};
  explicit Sampler(uint64_t seed) : rng(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * unit(rng); }
  // yaw in (−π, π]: uniform, with the end points and their neighbours mixed in.
  double Yaw() {
    const double pick = unit(rng);
    if (pick < 0.01) return M_PI;
    if (pick < 0.02) return std::nextafter(-M_PI, 0.0);
    if (pick < 0.03) return 0.0;
    double yaw = Uniform(-M_PI, M_PI);
    return yaw == -M_PI ? M_PI : yaw;
  }
  double Theta() {
    const double limit = M_PI / 2 - 1e-6;
    const double pick = unit(rng);
    if (pick < 0.02) return limit;
    if (pick < 0.04) return -limit;
    return Uniform(-limit, limit);
  }
  double Distance() { return 1e-3 * std::pow(1e4, unit(rng)); }  // [1e-3, 10], log-uniform
  Vec3 Centre(double scale) {
    return Vec3(Uniform(-scale, scale), Uniform(-scale, scale), Uniform(-scale, scale));
  }
};

FormationState MakeState(const Vec3& centre, double yaw, double distance, double theta) {
  FormationState s;
  s << centre, yaw, distance, theta;
  return s;
}

// Decompose then Compose returns the state. Rounding p = c ± h to doubles costs ~eps·|c| per
// coordinate, so the recovered angles carry ~eps·|c|/d (θ) and ~eps·|c|/(d·cos θ) (yaw): with
// the centre at the origin they are exact to 1e-12, far from it the tolerance scales with that.
void CheckStateRoundTrip(double centre_scale, uint64_t seed, double* worst_angle) {
  Sampler sampler(seed);
  for (int i = 0; i < 100000; ++i) {
    const FormationState s =
        MakeState(sampler.Centre(centre_scale), sampler.Yaw(), sampler.Distance(), sampler.Theta());
    const UavPositions uav = Decompose(s);
    ASSERT_TRUE(uav.p1_world.allFinite() && uav.p2_world.allFinite());
    const double d = s[kDistance];
    const double c_norm = s.head<3>().lpNorm<Eigen::Infinity>();
    const double scale = c_norm + d;
    // |p1 − p2| = d, midpoint = centre.
    const ld gap = std::sqrt(std::pow(ld(uav.p1_world.x()) - uav.p2_world.x(), 2) +
                             std::pow(ld(uav.p1_world.y()) - uav.p2_world.y(), 2) +
                             std::pow(ld(uav.p1_world.z()) - uav.p2_world.z(), 2));
    ASSERT_NEAR(double(gap), d, 4 * kEps * scale) << "case " << i;
    ASSERT_LE((0.5 * (uav.p1_world + uav.p2_world) - s.head<3>()).lpNorm<Eigen::Infinity>(),
              2 * kEps * scale);
    // UAV1 is higher exactly when θ > 0.
    if (s[kTheta] > 1e-9) {
      ASSERT_GT(uav.p1_world.z(), uav.p2_world.z());
    }

    const FormationState back = Compose(uav.p1_world, uav.p2_world);
    ASSERT_TRUE(back.allFinite());
    ASSERT_LE((back.head<3>() - s.head<3>()).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + c_norm))
        << "case " << i;
    ASSERT_NEAR(back[kDistance], d, 1e-12 * scale) << "case " << i;
    ASSERT_GT(back[kYaw], -M_PI);
    ASSERT_LE(back[kYaw], M_PI);
    const double theta_tol = 1e-12 + 8 * kEps * scale / d;
    const double yaw_tol = 1e-12 + 8 * kEps * scale / (d * std::cos(s[kTheta]));
    const double theta_gap = std::abs(back[kTheta] - s[kTheta]);
    const double yaw_gap = AngleGap(back[kYaw], s[kYaw]);
    ASSERT_LE(theta_gap, theta_tol) << "case " << i << " d=" << d << " c=" << c_norm;
    ASSERT_LE(yaw_gap, yaw_tol) << "case " << i << " d=" << d << " theta=" << s[kTheta];
    *worst_angle = std::max({*worst_angle, theta_gap, yaw_gap});
  }
}

TEST(Formation, DecomposeComposeRoundTripCentreAtOrigin) {
  double worst = 0;
  CheckStateRoundTrip(0.0, 11, &worst);
  std::printf("origin: worst angle error %.2e rad\n", worst);
  EXPECT_LE(worst, 1e-12);  // the strict absolute bound holds when c = 0
}

TEST(Formation, DecomposeComposeRoundTripCentreUpTo100m) {
  double worst = 0;
  CheckStateRoundTrip(100.0, 12, &worst);
  std::printf("centre up to 100 m: worst angle error %.2e rad (scaled tolerance)\n", worst);
}

TEST(Formation, ComposeDecomposeRoundTrip) {
  Sampler sampler(13);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const Vec3 p2 = sampler.Centre(100.0);
    // A random direction, including (nearly) vertical ones.
    Vec3 direction(sampler.Uniform(-1, 1), sampler.Uniform(-1, 1), sampler.Uniform(-1, 1));
    if (i % 50 == 0) direction.head<2>() *= 1e-7;
    if (direction.norm() < 1e-3) continue;
    const Vec3 p1 = p2 + sampler.Distance() * direction.normalized();
    const FormationState s = Compose(p1, p2);
    ASSERT_TRUE(s.allFinite());
    ASSERT_GT(s[kYaw], -M_PI);
    ASSERT_LE(s[kYaw], M_PI);
    ASSERT_GE(s[kTheta], -M_PI / 2);
    ASSERT_LE(s[kTheta], M_PI / 2);
    ASSERT_GT(s[kDistance], 0);
    // θ has the sign of z1 − z2.
    if (p1.z() > p2.z()) {
      ASSERT_GT(s[kTheta], 0);
    } else if (p1.z() < p2.z()) {
      ASSERT_LT(s[kTheta], 0);
    }
    const UavPositions uav = Decompose(s);
    const double scale =
        std::max(p1.lpNorm<Eigen::Infinity>(), p2.lpNorm<Eigen::Infinity>()) + s[kDistance];
    const double error = std::max((uav.p1_world - p1).lpNorm<Eigen::Infinity>(),
                                  (uav.p2_world - p2).lpNorm<Eigen::Infinity>());
    worst = std::max(worst, error / scale);
    ASSERT_LE(error, 1e-12 * scale) << "case " << i;
    ASSERT_LE(error, 8 * kEps * scale) << "case " << i;
  }
  std::printf("Compose/Decompose: worst position error %.2f eps * scale\n", worst / kEps);
}

TEST(Formation, ComposeSpecialCases) {
  // The branch cut: yaw is π, never −π (atan2(−0, x < 0) = −π).
  const FormationState s = Compose(Vec3(-1, -0.0, 0), Vec3(0, 0, 0));
  EXPECT_EQ(s[kYaw], M_PI);
  EXPECT_EQ(Compose(Vec3(-1, 0, 0), Vec3(0, 0, 0))[kYaw], M_PI);
  EXPECT_EQ(Compose(Vec3(1, 0, 0), Vec3(0, 0, 0))[kYaw], 0);
  EXPECT_DOUBLE_EQ(Compose(Vec3(0, 1, 0), Vec3(0, 0, 0))[kYaw], M_PI / 2);
  // Straight up / down.
  EXPECT_DOUBLE_EQ(Compose(Vec3(0, 0, 2), Vec3(0, 0, 0))[kTheta], M_PI / 2);
  EXPECT_DOUBLE_EQ(Compose(Vec3(0, 0, -2), Vec3(0, 0, 0))[kTheta], -M_PI / 2);
  EXPECT_DOUBLE_EQ(Compose(Vec3(0, 0, -2), Vec3(0, 0, 0))[kDistance], 2);
  // 3-4-5 and 45° elevation.
  const FormationState t = Compose(Vec3(3, 4, 5), Vec3(0, 0, 0));
  EXPECT_DOUBLE_EQ(t[kDistance], std::sqrt(50.0));
  EXPECT_NEAR(t[kTheta], M_PI / 4, 1e-15);
  EXPECT_NEAR(t[kYaw], std::atan2(4.0, 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(t[kCentreX], 1.5);
  // Tiny but distinct positions still compose to finite values.
  const FormationState tiny = Compose(Vec3(1e-300, 0, 1e-300), Vec3(0, 0, 0));
  EXPECT_TRUE(tiny.allFinite());
  EXPECT_GT(tiny[kDistance], 0);
  EXPECT_NEAR(tiny[kTheta], M_PI / 4, 1e-15);
  // Large coordinates do not overflow the distance.
  const FormationState big = Compose(Vec3(1e200, 1e200, 0), Vec3(-1e200, -1e200, 0));
  EXPECT_TRUE(big.allFinite());
  EXPECT_NEAR(big[kDistance] / 2.8284271247461903e200, 1, 1e-15);
  // Yaw = ±π decompose to the same positions.
  const UavPositions a = Decompose(MakeState(Vec3(1, 2, 3), M_PI, 0.5, 0.3));
  const UavPositions b = Decompose(MakeState(Vec3(1, 2, 3), -M_PI, 0.5, 0.3));
  EXPECT_LE((a.p1_world - b.p1_world).norm(), 1e-15);
}

TEST(Formation, ComposeThrowsOnCoincidentOrNonFinite) {
  EXPECT_THROW(Compose(Vec3(1, 2, 3), Vec3(1, 2, 3)), std::invalid_argument);
  EXPECT_THROW(Compose(Vec3(0, 0, 0), Vec3(-0.0, -0.0, -0.0)), std::invalid_argument);
  for (int k = 0; k < 3; ++k) {
    for (double bad : {kNaN, kInf, -kInf}) {
      Vec3 p1(1, 2, 3), p2(0, 0, 0);
      p1[k] = bad;
      EXPECT_THROW(Compose(p1, p2), std::invalid_argument) << "p1[" << k << "] = " << bad;
      EXPECT_THROW(Compose(p2, p1), std::invalid_argument) << "p2[" << k << "] = " << bad;
    }
  }
  try {
    Compose(Vec3(1, 2, 3), Vec3(1, 2, 3));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coincide"), std::string::npos) << e.what();
  }
}

TEST(Formation, WrapAngle) {
  EXPECT_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_EQ(WrapAngle(-M_PI), M_PI);
  EXPECT_EQ(WrapAngle(0.0), 0.0);
  EXPECT_EQ(WrapAngle(std::nextafter(-M_PI, 0.0)), std::nextafter(-M_PI, 0.0));
  EXPECT_NEAR(WrapAngle(2 * M_PI), 0.0, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * M_PI), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(WrapAngle(3 * M_PI)), M_PI, 1e-15);
  EXPECT_NEAR(WrapAngle(1.5 * M_PI), -0.5 * M_PI, 1e-15);
  EXPECT_NEAR(WrapAngle(-1.5 * M_PI), 0.5 * M_PI, 1e-15);
  EXPECT_TRUE(std::isnan(WrapAngle(kNaN)));

  Sampler sampler(14);
  for (int i = 0; i < 100000; ++i) {
    const double x = (i % 2 == 0) ? sampler.Uniform(-M_PI, M_PI) : sampler.Uniform(-1e3, 1e3);
    const double w = WrapAngle(x);
    ASSERT_GT(w, -M_PI) << x;
    ASSERT_LE(w, M_PI) << x;
    // Angles already in (−π, π] are returned unchanged, bit for bit.
    if (x > -M_PI && x <= M_PI) {
      ASSERT_EQ(w, x);
    }
    // Equal to x modulo 2π (own long-double oracle), and idempotent.
    ASSERT_LE(AngleGap(w, x), 1e-12) << x;
    ASSERT_EQ(WrapAngle(w), w) << x;
    // x − w is an integer multiple of 2π.
    const ld turns = (ld(x) - w) / (2 * kPiL);
    ASSERT_NEAR(double(turns), std::round(double(turns)), 1e-12) << x;
  }
}

TEST(Formation, CheckLimitsEachViolation) {
  const FormationLimits limits;  // d ∈ [0.3, 1.0], θ ∈ [−60°, 60°]
  const FormationState ok = MakeState(Vec3(1, 2, 3), 0.4, 0.6, 0.2);
  EXPECT_EQ(CheckLimits(limits, ok), LimitViolation::kNone);
  // Boundaries are inclusive.
  EXPECT_EQ(
      CheckLimits(limits, MakeState(Vec3(0, 0, 0), 0, limits.distance_min_m, limits.theta_min_rad)),
      LimitViolation::kNone);
  EXPECT_EQ(
      CheckLimits(limits, MakeState(Vec3(0, 0, 0), 0, limits.distance_max_m, limits.theta_max_rad)),
      LimitViolation::kNone);
  auto with = [&](int index, double value) {
    FormationState s = ok;
    s[index] = value;
    return s;
  };
  EXPECT_EQ(CheckLimits(limits, with(kDistance, std::nextafter(limits.distance_min_m, 0.0))),
            LimitViolation::kDistanceBelowMin);
  EXPECT_EQ(CheckLimits(limits, with(kDistance, 0.0)), LimitViolation::kDistanceBelowMin);
  EXPECT_EQ(CheckLimits(limits, with(kDistance, -1.0)), LimitViolation::kDistanceBelowMin);
  EXPECT_EQ(CheckLimits(limits, with(kDistance, std::nextafter(limits.distance_max_m, 2.0))),
            LimitViolation::kDistanceAboveMax);
  EXPECT_EQ(CheckLimits(limits, with(kTheta, std::nextafter(limits.theta_min_rad, -2.0))),
            LimitViolation::kThetaBelowMin);
  EXPECT_EQ(CheckLimits(limits, with(kTheta, std::nextafter(limits.theta_max_rad, 2.0))),
            LimitViolation::kThetaAboveMax);
  // Centre and yaw are unconstrained.
  EXPECT_EQ(CheckLimits(limits, with(kYaw, 100.0)), LimitViolation::kNone);
  EXPECT_EQ(CheckLimits(limits, with(kCentreZ, -1e6)), LimitViolation::kNone);
  // Any non-finite component, including the unconstrained ones.
  for (int k = 0; k < 6; ++k) {
    for (double bad : {kNaN, kInf, -kInf}) {
      EXPECT_EQ(CheckLimits(limits, with(k, bad)), LimitViolation::kNonFinite)
          << "component " << k << " = " << bad;
    }
  }
  // The first rule broken wins.
  FormationState both = with(kDistance, 0.1);
  both[kTheta] = 1.5;
  EXPECT_EQ(CheckLimits(limits, both), LimitViolation::kDistanceBelowMin);
  // Against a random sweep, with an own oracle.
  Sampler sampler(15);
  for (int i = 0; i < 20000; ++i) {
    const FormationState s = MakeState(sampler.Centre(10), sampler.Yaw(), sampler.Uniform(0, 1.5),
                                       sampler.Uniform(-1.5, 1.5));
    LimitViolation expected = LimitViolation::kNone;
    if (s[kDistance] < limits.distance_min_m)
      expected = LimitViolation::kDistanceBelowMin;
    else if (s[kDistance] > limits.distance_max_m)
      expected = LimitViolation::kDistanceAboveMax;
    else if (s[kTheta] < limits.theta_min_rad)
      expected = LimitViolation::kThetaBelowMin;
    else if (s[kTheta] > limits.theta_max_rad)
      expected = LimitViolation::kThetaAboveMax;
    ASSERT_EQ(CheckLimits(limits, s), expected);
  }
  // Strings: distinct and non-empty.
  const std::vector<LimitViolation> all = {LimitViolation::kNone,
                                           LimitViolation::kNonFinite,
                                           LimitViolation::kDistanceBelowMin,
                                           LimitViolation::kDistanceAboveMax,
                                           LimitViolation::kThetaBelowMin,
                                           LimitViolation::kThetaAboveMax};
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_GT(std::string(ToString(all[i])).size(), 0u);
    for (size_t j = 0; j < i; ++j) EXPECT_STRNE(ToString(all[i]), ToString(all[j]));
  }
}

TEST(Formation, ValidateLimitsRejectsEachBadCase) {
  const double rope = 1.2;
  const FormationLimits good;
  EXPECT_NO_THROW(ValidateLimits(good, rope));
  FormationLimits equal = good;
  equal.distance_min_m = equal.distance_max_m = 0.5;
  equal.theta_min_rad = equal.theta_max_rad = 0.1;
  EXPECT_NO_THROW(ValidateLimits(equal, rope));
  FormationLimits wide = good;
  wide.theta_min_rad = std::nextafter(-M_PI / 2, 0.0);
  wide.theta_max_rad = std::nextafter(M_PI / 2, 0.0);
  wide.distance_max_m = std::nextafter(rope, 0.0);
  EXPECT_NO_THROW(ValidateLimits(wide, rope));

  struct Bad {
    const char* what;
    FormationLimits limits;
    double rope_length;
  };
  std::vector<Bad> bad;
  auto add = [&](const char* what, auto mutate, double rope_length = 1.2) {
    FormationLimits l = good;
    mutate(l);
    bad.push_back({what, l, rope_length});
  };
  add("d_min = 0", [](FormationLimits& l) { l.distance_min_m = 0; });
  add("d_min < 0", [](FormationLimits& l) { l.distance_min_m = -0.1; });
  add("d_min > d_max", [](FormationLimits& l) { l.distance_min_m = 0.9, l.distance_max_m = 0.8; });
  add("d_max = L", [](FormationLimits& l) { l.distance_max_m = 1.2; });
  add("d_max > L", [](FormationLimits& l) { l.distance_max_m = 1.5; });
  add(
      "rope length 0", [](FormationLimits&) {}, 0.0);
  add(
      "rope length < 0", [](FormationLimits&) {}, -1.0);
  add("theta_min = -90 deg", [](FormationLimits& l) { l.theta_min_rad = -M_PI / 2; });
  add("theta_max = 90 deg", [](FormationLimits& l) { l.theta_max_rad = M_PI / 2; });
  add("theta_min < -90 deg", [](FormationLimits& l) { l.theta_min_rad = -2.0; });
  add("theta_max > 90 deg", [](FormationLimits& l) { l.theta_max_rad = 2.0; });
  add("theta_min > theta_max",
      [](FormationLimits& l) { l.theta_min_rad = 0.5, l.theta_max_rad = 0.4; });
  for (double nonfinite : {kNaN, kInf, -kInf}) {
    add("d_min not finite", [&](FormationLimits& l) { l.distance_min_m = nonfinite; });
    add("d_max not finite", [&](FormationLimits& l) { l.distance_max_m = nonfinite; });
    add("theta_min not finite", [&](FormationLimits& l) { l.theta_min_rad = nonfinite; });
    add("theta_max not finite", [&](FormationLimits& l) { l.theta_max_rad = nonfinite; });
    add(
        "rope length not finite", [](FormationLimits&) {}, nonfinite);
  }
  for (const Bad& b : bad) {
    try {
      ValidateLimits(b.limits, b.rope_length);
      ADD_FAILURE() << "accepted: " << b.what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("FormationLimits::"), std::string::npos) << e.what();
    } catch (...) {
      ADD_FAILURE() << "threw something other than std::invalid_argument: " << b.what;
    }
  }
}

}  // namespace
}  // namespace tetherplan
