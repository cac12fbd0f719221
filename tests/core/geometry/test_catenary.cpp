// Property and oracle tests for core/catenary: a rope of length L hanging between two mounts.
//
// The oracles here are written independently of catenary.cpp: long-double evaluations of the
// textbook catenary z(u) = z1 + a(cosh((u − b)/a) − cosh(b/a)), Gauss–Legendre quadrature of
// sqrt(1 + z'²), dense sampling + golden-section search, and a series / long-double sinhc.

#include "core/geometry/catenary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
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

// ---------------------------------------------------------------------------------------------
// Random cases: L log-uniform in [0.2, 20], r − 1 log-uniform in [1e-12, 1e6], level (dz = 0
// exactly), moderately slanted (|dz| ≤ 0.95 L) and steep (1 − |dz|/L down to 1e-12) ropes.

enum class Slant { kLevel, kSlanted, kSteep };

struct RopeCase {
  Vec3 p1, p2;
  double length = 0;
  double rho_nominal = 0;  // the r − 1 the mounts were built from (before rounding)
  Slant slant = Slant::kLevel;
};

RopeCase RandomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    RopeCase c;
    c.length = 0.2 * std::pow(100.0, unit(rng));
    c.rho_nominal = std::pow(10.0, -12.0 + 18.0 * unit(rng));
    const double pick = unit(rng);
    double fraction;  // dz / L
    if (pick < 0.25) {
      fraction = 0;
      c.slant = Slant::kLevel;
    } else if (pick < 0.75) {
      fraction = -0.95 + 1.9 * unit(rng);
      c.slant = Slant::kSlanted;
    } else {
      fraction = (unit(rng) < 0.5 ? -1 : 1) * (1 - std::pow(10.0, -12.0 + 11.0 * unit(rng)));
      c.slant = Slant::kSteep;
    }
    const double dz = fraction * c.length;
    const double vertical_free = std::sqrt((c.length - dz) * (c.length + dz));
    const double dh = vertical_free / (1 + c.rho_nominal);
    if (!(dh > 2e-9 * c.length)) continue;  // keep clear of the vertical-rope threshold
    const double azimuth = -M_PI + 2 * M_PI * unit(rng);
    Vec3 offset(-10 + 20 * unit(rng), -10 + 20 * unit(rng), -10 + 20 * unit(rng));
    // A steep rope within 1e-12 of taut only exists in doubles when the mount coordinates are
    // exact: translating it by an arbitrary offset rounds it taut. Half the steep ropes are
    // therefore built at the origin.
    if (c.slant == Slant::kSteep && unit(rng) < 0.5) offset.setZero();
    c.p1 = offset;
    c.p2 = offset + Vec3(dh * std::cos(azimuth), dh * std::sin(azimuth), dz);
    if (c.slant == Slant::kLevel) c.p2.z() = c.p1.z();  // dz = 0 exactly
    return c;
  }
}

ld DistanceLd(const Vec3& p, const Vec3& q) {
  const ld dx = ld(q.x()) - p.x(), dy = ld(q.y()) - p.y(), dz = ld(q.z()) - p.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Horizontal coordinate of a world point along the rope's plane, and its distance off the plane.
ld UOf(const Catenary& rope, const Vec3& p) {
  const Vec3& e = rope.horizontal_direction();
  return (ld(p.x()) - rope.p1_world().x()) * e.x() + (ld(p.y()) - rope.p1_world().y()) * e.y();
}
ld OffPlane(const Catenary& rope, const Vec3& p) {
  const Vec3& e = rope.horizontal_direction();
  return std::abs(-(ld(p.x()) - rope.p1_world().x()) * e.y() +
                  (ld(p.y()) - rope.p1_world().y()) * e.x());
}

// Own evaluations of the textbook catenary through (0, z1) with the rope's parameters a, b.
ld OwnHeight(const Catenary& rope, ld u) {
  const ld a = rope.a(), b = rope.b();
  return ld(rope.p1_world().z()) + a * (std::cosh((u - b) / a) - std::cosh(b / a));
}
ld OwnSlope(const Catenary& rope, ld u) { return std::sinh((u - ld(rope.b())) / rope.a()); }

// Signed arc length from the vertex to the rope point (u, z): a·sinh((u − b)/a) from u, or
// ±sqrt(h(h + 2a)) from the height h above the vertex, whichever the rounding of the double
// inputs (u to ~eps·u_scale, z to ~eps·z_scale) disturbs less.
ld OwnArcFromVertex(const Catenary& rope, ld u, ld z, ld u_scale) {
  const ld a = rope.a();
  const ld t = (u - ld(rope.b())) / a;
  const ld error_from_u = std::cosh(t) * u_scale;
  const ld z_scale = std::abs(z) + std::abs(ld(rope.vertex_height_m()));
  const ld error_from_z = z_scale / std::abs(std::tanh(t));
  if (error_from_u <= error_from_z) return a * std::sinh(t);
  const ld h = std::max<ld>(0, z - ld(rope.vertex_height_m()));
  return (t < 0 ? -1 : 1) * std::sqrt(h * (h + 2 * a));
}

// Gauss–Legendre nodes and weights on [−1, 1] (Newton on the Legendre recurrence).
struct GaussLegendre {
  std::vector<ld> x, w;
  explicit GaussLegendre(int n) : x(n), w(n) {
    const ld pi = 3.141592653589793238462643383279502884L;
    for (int i = 0; i < n; ++i) {
      ld z = std::cos(pi * (i + 0.75L) / (n + 0.5L));
      ld dp = 0;
      for (int it = 0; it < 100; ++it) {
        ld p0 = 1, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const ld pk = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = pk;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        const ld step = p1 / dp;
        z -= step;
        if (std::abs(step) < 1e-19L) break;
      }
      x[i] = z;
      w[i] = 2 / ((1 - z * z) * dp * dp);
    }
  }
};

// Minimum of a unimodal f on [lo, hi] by golden-section search (value at the best point).
template <typename F>
double GoldenMin(F&& f, double lo, double hi) {
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  double best = std::min({f(lo), f(hi), f1, f2});
  for (int i = 0; i < 200 && hi - lo > 1e-300; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
    best = std::min({best, f1, f2});
  }
  return best;
}

// Dense sampling then golden-section refinement around the best sample.
template <typename F>
double BruteMin(F&& f, double span, int samples) {
  int best_k = 0;
  double best = f(0.0);
  for (int k = 1; k <= samples; ++k) {
    const double v = f(span * k / samples);
    if (v < best) {
      best = v;
      best_k = k;
    }
  }
  const double lo = span * std::max(0, best_k - 1) / samples;
  const double hi = span * std::min(samples, best_k + 1) / samples;
  return std::min(best, GoldenMin(f, lo, hi));
}

bool AllFinite(const Catenary& rope) {
  return std::isfinite(rope.a()) && std::isfinite(rope.b()) && std::isfinite(rope.c()) &&
         std::isfinite(rope.vertex_height_m()) && std::isfinite(rope.horizontal_span_m()) &&
         rope.horizontal_direction().allFinite() && rope.LowestPoint().allFinite() &&
         std::isfinite(rope.Sag());
}

// sinh(A)/A − 1 in long double: the series for small A (no cancellation), else direct.
ld OwnSinhcMinusOne(ld A) {
  if (A < 1) {
    const ld y = A * A;
    ld term = y / 6, sum = 0;
    for (int k = 1; k < 40 && term > 0; ++k) {
      sum += term;
      term *= y / ((2 * k + 2) * (2 * k + 3));
    }
    return sum;
  }
  return std::sinh(A) / A - 1;
}
ld OwnSinhcMinusOneDerivative(ld A) {
  if (A < 1e-3L) return A / 3;
  return (std::cosh(A) - std::sinh(A) / A) / A;
}

// The textbook catenary's sag over a span dh > 0, in long double, whose exponent range holds the
// e^{±A} of every double span down to the smallest: A by Newton's method on the convex
// log(sinh(A)/A) = log r from above the root, then the largest chord-minus-rope height over
// [0, dh] (concave) by golden-section search, with z(u) − z1 = a(cosh((u − b)/a) − cosh(b/a)).
ld OwnSag(ld dh, ld dz, ld L) {
  const ld log_r = std::log(std::sqrt((L - dz) * (L + dz))) - std::log(dh);
  ld A = std::sqrt(6 * log_r) + log_r + 1;
  for (int i = 0; i < 200; ++i) {
    const ld h = std::log(std::sinh(A) / A) - log_r;
    const ld step = h / (1 / std::tanh(A) - 1 / A);
    A -= step;
    if (std::abs(step) < 1e-18L * A) break;
  }
  const ld a = dh / (2 * A);
  const ld b = dh / 2 - a * std::atanh(dz / L);
  const ld cosh_b = std::cosh(b / a);
  auto gap = [&](ld u) { return dz * (u / dh) - a * (std::cosh((u - b) / a) - cosh_b); };
  const ld g = (std::sqrt(5.0L) - 1) / 2;
  ld lo = 0, hi = dh, x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  ld f1 = gap(x1), f2 = gap(x2);
  for (int i = 0; i < 200; ++i) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = gap(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = gap(x2);
    }
  }
  return std::max(f1, f2);
}

// ---------------------------------------------------------------------------------------------

TEST(Catenary, RandomRopesMountsOnCurveAndLengthL) {
  std::mt19937_64 rng(20240611);
  std::uniform_int_distribution<int> sample_count(2, 64);
  const GaussLegendre gl(16);
  constexpr int kCases = 100000;
  int taut_by_rounding = 0, counts[3] = {0, 0, 0}, taut[3] = {0, 0, 0};
  double worst_end = 0, worst_len = 0, worst_quad = 0, worst_low = 0, worst_sag = 0,
         worst_spacing = 0, worst_own_height = 0;
  for (int i = 0; i < kCases; ++i) {
    const RopeCase c = RandomCase(rng);
    const double L = c.length;
    const double tol = 1e-9 * L;
    Catenary rope;
    const CatenaryError error = Catenary::Solve(c.p1, c.p2, L, &rope);
    if (error == CatenaryError::kTaut) {
      // Only legitimate when the rounded mounts really are (within rounding) a rope length apart.
      ASSERT_GE(DistanceLd(c.p1, c.p2), ld(L) * (1 - 4 * kEps)) << "case " << i;
      ++taut_by_rounding;
      ++taut[static_cast<int>(c.slant)];
      continue;
    }
    ASSERT_EQ(error, CatenaryError::kOk) << "case " << i;
    ++counts[static_cast<int>(c.slant)];
    ASSERT_FALSE(rope.is_vertical()) << "case " << i;
    ASSERT_TRUE(AllFinite(rope)) << "case " << i;
    const double dh = rope.horizontal_span_m();
    const ld dh_own = std::hypot(ld(c.p2.x()) - c.p1.x(), ld(c.p2.y()) - c.p1.y());
    ASSERT_NEAR(dh, double(dh_own), 4 * kEps * double(dh_own) + 1e-15) << "case " << i;
    ASSERT_EQ(rope.length_m(), L);

    // Both mounts on the curve, the whole length used.
    const Vec3 q0 = rope.PointAt(0), q1 = rope.PointAt(dh);
    ASSERT_TRUE(q0.allFinite() && q1.allFinite());
    const double end_error = std::max((q0 - c.p1).norm(), (q1 - c.p2).norm());
    worst_end = std::max(worst_end, end_error / L);
    ASSERT_LE(end_error, tol) << "case " << i << " L=" << L << " rho=" << c.rho_nominal
                              << " z(dh)-z2=" << q1.z() - c.p2.z();
    const double arc = rope.ArcLength(0, dh);
    worst_len = std::max(worst_len, std::abs(arc - L) / L);
    ASSERT_NEAR(arc, L, tol) << "case " << i << " rho=" << c.rho_nominal;

    // Sample(n): endpoints are the mounts; samples lie on the curve, equally spaced in arc length.
    const int n = sample_count(rng);
    const std::vector<Vec3> pts = rope.Sample(n);
    ASSERT_EQ(static_cast<int>(pts.size()), n);
    ASSERT_LE((pts.front() - c.p1).norm(), tol);
    ASSERT_LE((pts.back() - c.p2).norm(), tol);
    const double step = L / (n - 1);
    ld s_prev = 0;
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(pts[k].allFinite()) << "case " << i << " sample " << k;
      ASSERT_LE(OffPlane(rope, pts[k]), tol);
      const ld u = UOf(rope, pts[k]);
      ASSERT_GE(u, -tol);
      ASSERT_LE(u, dh + tol);
      const ld slope = OwnSlope(rope, u);
      const ld off_curve =
          std::abs(ld(rope.HeightAt(double(u))) - pts[k].z()) / std::sqrt(1 + slope * slope);
      ASSERT_LE(off_curve, tol) << "case " << i << " sample " << k;
      const ld s = OwnArcFromVertex(rope, u, pts[k].z(), c.p1.norm() + dh);
      if (k > 0) {
        const double spacing_error = double(std::abs((s - s_prev) - step));
        worst_spacing = std::max(worst_spacing, spacing_error / L);
        ASSERT_LE(spacing_error, tol) << "case " << i << " sample " << k;
        ASSERT_LE((pts[k] - pts[k - 1]).norm(), step + tol);  // chord ≤ arc
      }
      s_prev = s;
    }

    if (i % 10 == 0) {
      // The curve really is z1 + a(cosh((u − b)/a) − cosh(b/a)); its vertex and slope helpers.
      for (int k = 0; k <= 8; ++k) {
        const double u = dh * k / 8;
        const ld slope = OwnSlope(rope, u);
        const double height_error = double(std::abs(ld(rope.HeightAt(u)) - OwnHeight(rope, u)) /
                                           std::sqrt(1 + slope * slope));
        worst_own_height = std::max(worst_own_height, height_error / L);
        ASSERT_LE(height_error, tol) << "case " << i << " u=" << u;
        ASSERT_LE(std::abs(rope.SlopeAt(u) - slope), 1e-9 * (1 + std::abs(slope)));
        const double s = rope.SlopeAt(u);
        ASSERT_NEAR(rope.UWithSlope(s), u, tol);
        ASSERT_LE(std::abs(rope.HeightWithSlope(s) - rope.HeightAt(u)) / std::sqrt(1 + s * s), tol);
        // The same tangency point from the curve's downward unit normal (s, −1)/sqrt(1 + s²).
        const double norm = std::sqrt(1 + s * s);
        const Eigen::Vector2d tangency = rope.PointWithNormal(s / norm, -1 / norm);
        ASSERT_NEAR(tangency.x(), u, tol) << "case " << i << " u=" << u;
        ASSERT_LE(std::abs(tangency.y() - rope.HeightAt(u)) / norm, tol) << "case " << i;
      }
      const ld vertex_own = ld(c.p1.z()) - ld(rope.a()) * (std::cosh(ld(rope.b()) / rope.a()) - 1);
      ASSERT_LE(std::abs(rope.vertex_height_m() - vertex_own), tol);
      ASSERT_NEAR(rope.c(), rope.vertex_height_m() - rope.a(), tol);

      // Lowest point against brute force over HeightAt.
      const auto height = [&](double u) { return rope.HeightAt(u); };
      const double z_min = BruteMin(height, dh, 400);
      const Vec3 low = rope.LowestPoint();
      worst_low = std::max(worst_low, std::abs(low.z() - z_min) / L);
      ASSERT_NEAR(low.z(), z_min, tol) << "case " << i;
      const ld u_low = UOf(rope, low);
      ASSERT_GE(u_low, -tol);
      ASSERT_LE(u_low, dh + tol);
      ASSERT_LE(OffPlane(rope, low), tol);
      const ld slope_low = OwnSlope(rope, u_low);
      ASSERT_LE(std::abs(ld(rope.HeightAt(double(u_low))) - low.z()) /
                    std::sqrt(1 + slope_low * slope_low),
                tol);

      // Sag against brute force: the largest vertical drop of the rope below the chord.
      const double z1 = c.p1.z(), z2 = c.p2.z();
      const auto minus_drop = [&](double u) {
        return -((z1 + (z2 - z1) * (u / dh)) - rope.HeightAt(u));
      };
      const double sag_brute = -BruteMin(minus_drop, dh, 400);
      worst_sag = std::max(worst_sag, std::abs(rope.Sag() - sag_brute) / L);
      ASSERT_NEAR(rope.Sag(), sag_brute, tol) << "case " << i;
      ASSERT_GE(rope.Sag(), -tol);
    }

    if (i % 50 == 0) {
      // Arc length by composite Gauss–Legendre quadrature of sqrt(1 + z'(u)²).
      const ld a = rope.a();
      const int panels = std::max(4, static_cast<int>(std::ceil(dh / a / 0.25L)));
      ld total = 0;
      for (int p = 0; p < panels; ++p) {
        const ld lo = ld(dh) * p / panels, hi = ld(dh) * (p + 1) / panels;
        const ld mid = 0.5L * (lo + hi), half = 0.5L * (hi - lo);
        for (size_t q = 0; q < gl.x.size(); ++q) {
          const ld slope = OwnSlope(rope, mid + half * gl.x[q]);
          total += half * gl.w[q] * std::sqrt(1 + slope * slope);
        }
      }
      worst_quad = std::max(worst_quad, double(std::abs(total - L)) / L);
      ASSERT_LE(std::abs(total - L), tol) << "case " << i << " rho=" << c.rho_nominal;
    }
  }
  std::printf(
      "catenary: %d level, %d slanted, %d steep ropes solved; taut after rounding the "
      "mounts: %d level, %d slanted, %d steep\n",
      counts[0], counts[1], counts[2], taut[0], taut[1], taut[2]);
  std::printf(
      "worst errors / L: ends %.2e, ArcLength %.2e, quadrature %.2e, own height %.2e, "
      "lowest %.2e, sag %.2e, sample spacing %.2e\n",
      worst_end, worst_len, worst_quad, worst_own_height, worst_low, worst_sag, worst_spacing);
  EXPECT_LT(taut_by_rounding, kCases / 20);
  EXPECT_GT(counts[0], kCases / 10);
  EXPECT_GT(counts[1], kCases / 10);
  EXPECT_GT(counts[2], kCases / 10);
}

// A steep, nearly taut rope: 1 − dz/L = 1e-12 with dh ≈ 6.5e-7 L.
TEST(Catenary, SteepNearlyTautRopeKeepsMountsOnCurve) {
  const double L = 1.3;
  for (double eps : {1e-6, 1e-9, 1e-10, 1e-12, 1e-14}) {
    const double dz = L * (1 - eps);
    const double dh = 0.5 * std::sqrt(eps) * L;
    const Vec3 p1(0.3, 0, 0), p2(0.3 + dh, 0, dz);
    const Catenary rope = Catenary::SolveOrThrow(p1, p2, L);
    ASSERT_FALSE(rope.is_vertical());
    EXPECT_NEAR(rope.PointAt(rope.horizontal_span_m()).z(), p2.z(), 1e-9 * L) << "eps " << eps;
    EXPECT_NEAR(rope.ArcLength(0, rope.horizontal_span_m()), L, 1e-9 * L) << "eps " << eps;
    EXPECT_NEAR(rope.PointAt(0).z(), p1.z(), 1e-9 * L) << "eps " << eps;
  }
}

TEST(Catenary, SolveSinhcRatioResidual) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> rhos;
  for (int i = 0; i < 100000; ++i) rhos.push_back(std::pow(10.0, -14.0 + 22.0 * unit(rng)));
  // Around the branch points of the implementation (A = 0.5, rho = 2) and the range ends.
  for (double r : {1e-14, 1e8, 2.0, 0.04219061098749481, 0.5, 1.0}) {
    rhos.push_back(r);
    rhos.push_back(std::nextafter(r, 0.0));
    rhos.push_back(std::nextafter(r, 10.0));
  }
  std::sort(rhos.begin(), rhos.end());
  double worst_scaled = 0, previous_A = 0;
  for (double rho : rhos) {
    const double A = SolveSinhcRatio(rho);
    ASSERT_TRUE(std::isfinite(A) && A > 0) << "rho=" << rho;
    ASSERT_GE(A, previous_A) << "not monotone at rho=" << rho;
    previous_A = A;
    const ld g = OwnSinhcMinusOne(A);
    const ld relative = std::abs(g - rho) / rho;
    // Sensitivity of g to a relative change of A: rounding A to double alone costs cond·eps/2.
    const ld cond = A * OwnSinhcMinusOneDerivative(A) / g;
    const double scaled = double(relative / (cond * kEps));
    worst_scaled = std::max(worst_scaled, scaled);
    ASSERT_LE(scaled, 4.0) << "rho=" << rho << " A=" << A << " rel=" << double(relative);
  }
  std::printf("SolveSinhcRatio: worst |g(A) - rho|/rho = %.2f cond*eps\n", worst_scaled);
}

TEST(Catenary, VerticalMountsHangStraightDown) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double L = 0.2 * std::pow(100.0, unit(rng));
    const double dz = (-0.999 + 1.998 * unit(rng)) * L;
    const double dh = (i % 2 == 0) ? 0.0 : 1e-12;
    const double azimuth = 2 * M_PI * unit(rng);
    const Vec3 p1(-5 + 10 * unit(rng), -5 + 10 * unit(rng), -5 + 10 * unit(rng));
    const Vec3 p2 = p1 + Vec3(dh * std::cos(azimuth), dh * std::sin(azimuth), dz);
    Catenary rope;
    ASSERT_EQ(Catenary::Solve(p1, p2, L, &rope), CatenaryError::kOk);
    ASSERT_TRUE(rope.is_vertical()) << "dh=" << dh;
    const double tol = 1e-12 * (L + p1.norm());
    const double z_low = 0.5 * (p1.z() + p2.z() - L);
    ASSERT_NEAR(rope.LowestPoint().z(), z_low, tol);
    ASSERT_NEAR(rope.vertex_height_m(), z_low, tol);
    ASSERT_LE((rope.LowestPoint().head<2>() - p1.head<2>()).norm(), 1e-11);
    ASSERT_NEAR(rope.ArcLength(0, rope.horizontal_span_m()), L, tol);
    if (dh == 0) {
      // The limit of the catenary's sag as dh → 0: the depth below the upper mount.
      ASSERT_NEAR(rope.Sag(), std::max(p1.z(), p2.z()) - z_low, tol);
    } else {
      // A span > 0 keeps the catenary's own sag (SagIsContinuousAcrossTheVerticalThreshold).
      ASSERT_NEAR(rope.Sag(), double(OwnSag(rope.horizontal_span_m(), p2.z() - p1.z(), L)), tol);
    }
    ASSERT_TRUE(AllFinite(rope));
    // Samples: down from p1 to the lowest point, then up to p2, L/(n − 1) apart along the rope.
    const int n = 2 + i % 41;
    const std::vector<Vec3> pts = rope.Sample(n);
    const double drop1 = p1.z() - z_low;
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(pts[k].allFinite());
      const double s = L * k / (n - 1);
      const double z_expected = s <= drop1 ? p1.z() - s : z_low + (s - drop1);
      ASSERT_NEAR(pts[k].z(), z_expected, tol) << "sample " << k;
      ASSERT_LE((pts[k].head<2>() - p1.head<2>()).norm(), 1e-11);
      if (k > 0) {
        ASSERT_LE((pts[k] - pts[k - 1]).norm(), L / (n - 1) + tol);
      }
    }
    ASSERT_LE((pts.front() - p1).norm(), tol);
    ASSERT_LE((pts.back() - p2).norm(), tol);
  }
}

// Sag is the catenary's for every span, the vertical model's (dh ≤ 1e-9·L) included, and its
// limit (L + |dz|)/2 at dh = 0: continuous across the threshold, where it used to jump from the
// catenary's value to the limit (L = 1.2 m, dz = 0.6 m: from 0.835 to 0.900 m). The limit is
// approached only like 1/ln(1/dh), so no double span gets close to it.
TEST(Catenary, SagIsContinuousAcrossTheVerticalThreshold) {
  for (double L : {0.2, 1.2, 20.0}) {
    for (double dz_fraction : {0.5, -0.5, 0.0, 0.9, -0.99}) {
      const double dz = dz_fraction * L, threshold = 1e-9 * L;
      std::vector<double> spans = {threshold, std::nextafter(threshold, 1.0),
                                   std::nextafter(threshold, 0.0)};
      // Quarter octaves from 1e-6·L down to the subnormals, and the smallest positive double.
      for (int k = 0;; ++k) {
        const double dh = std::exp(std::log(1e-6 * L) - 0.25 * std::log(2.0) * k);
        if (dh == 0) break;
        spans.push_back(dh);
      }
      spans.push_back(std::numeric_limits<double>::denorm_min());
      std::sort(spans.begin(), spans.end(), std::greater<double>());
      spans.erase(std::unique(spans.begin(), spans.end()), spans.end());
      const Vec3 p1(0, 0, 0);
      const double limit = 0.5 * (L + std::abs(dz));
      double previous = -1, worst_oracle = 0, worst_step = 0;
      bool previous_vertical = false, crossed = false;
      Vec3 previous_low = Vec3::Zero();
      for (double dh : spans) {
        Catenary rope;
        ASSERT_EQ(Catenary::Solve(p1, Vec3(dh, 0, dz), L, &rope), CatenaryError::kOk);
        ASSERT_EQ(rope.horizontal_span_m(), dh);
        const double sag = rope.Sag();
        const double oracle = double(OwnSag(dh, dz, L));
        worst_oracle = std::max(worst_oracle, std::abs(sag - oracle) / L);
        ASSERT_NEAR(sag, oracle, 1e-13 * L) << "L=" << L << " dz=" << dz << " dh=" << dh;
        ASSERT_LE(sag, limit * (1 + 1e-13)) << "dh=" << dh;
        if (previous >= 0) {
          // Growing towards the limit as dh shrinks, by small steps (at most ~0.2 % of L per
          // quarter octave of dh here, the old jump was 5 % of L).
          ASSERT_GE(sag, previous - 1e-13 * L) << "dh=" << dh;
          worst_step = std::max(worst_step, sag - previous);
          ASSERT_LE(sag - previous, 5e-3 * L) << "L=" << L << " dz=" << dz << " dh=" << dh;
          if (rope.is_vertical() && !previous_vertical) {
            // The threshold itself: neighbouring spans, one ulp apart.
            crossed = true;
            ASSERT_EQ(dh, threshold);
            ASSERT_NEAR(sag, previous, 1e-14 * L);
            ASSERT_LE((rope.LowestPoint() - previous_low).norm(), 1e-9 * L);
          }
        }
        previous = sag;
        previous_vertical = rope.is_vertical();
        previous_low = rope.LowestPoint();
      }
      ASSERT_TRUE(crossed);
      // Still a few ‰ of |dz| short of the limit at the smallest double span (L = 1.2 m,
      // dz = 0.6 m: 0.8965 m).
      ASSERT_LE(limit - previous, 0.01 * std::abs(dz) + 1e-13 * L);
      Catenary aligned;
      ASSERT_EQ(Catenary::Solve(p1, Vec3(0, 0, dz), L, &aligned), CatenaryError::kOk);
      EXPECT_NEAR(aligned.Sag(), limit, 1e-15 * L);
      EXPECT_EQ(aligned.Sag(), std::max(0.0, dz) - aligned.LowestPoint().z());
      std::printf(
          "L = %4.1f, dz = %5.2f L: worst |sag - oracle| = %.1e L, worst step %.1e L, "
          "sag at the smallest span %.6f of the limit\n",
          L, dz_fraction, worst_oracle, worst_step / L, previous / limit);
    }
  }
  // The reported example, and the direction, which the vertical model used to report as x.
  Catenary above, below;
  ASSERT_EQ(Catenary::Solve(Vec3(0, 0, 0), Vec3(0.6 * 1.3e-9, 0.8 * 1.3e-9, 0.6), 1.2, &above),
            CatenaryError::kOk);
  ASSERT_EQ(Catenary::Solve(Vec3(0, 0, 0), Vec3(0.6 * 1.1e-9, 0.8 * 1.1e-9, 0.6), 1.2, &below),
            CatenaryError::kOk);
  ASSERT_FALSE(above.is_vertical());
  ASSERT_TRUE(below.is_vertical());
  EXPECT_NEAR(above.Sag(), 0.8349, 1e-4);
  EXPECT_NEAR(below.Sag(), 0.8353, 1e-4);
  EXPECT_LE((above.horizontal_direction() - below.horizontal_direction()).norm(), 1e-15);
}

TEST(Catenary, CoincidentMountsHangHalfTheRope) {
  const Vec3 p(1, 2, 3);
  Catenary rope;
  ASSERT_EQ(Catenary::Solve(p, p, 2.0, &rope), CatenaryError::kOk);
  EXPECT_TRUE(rope.is_vertical());
  EXPECT_DOUBLE_EQ(rope.LowestPoint().z(), 2.0);
}

// Just above and below the vertical threshold dh = 1e-9 L, slack and nearly taut.
TEST(Catenary, NearVerticalThreshold) {
  for (double L : {0.2, 1.0, 20.0}) {
    for (double ratio : {0.999e-9, 1.001e-9, 2e-9, 1e-8, 1e-7}) {
      for (double dz_fraction : {0.0, 0.5, -0.5, 1 - 1e-15, -(1 - 1e-15)}) {
        const double dh = ratio * L;
        const double dz = dz_fraction * L;
        const Vec3 p1(0.1, -0.2, 0.3), p2 = p1 + Vec3(0.6 * dh, 0.8 * dh, dz);
        Catenary rope;
        const CatenaryError error = Catenary::Solve(p1, p2, L, &rope);
        if (error == CatenaryError::kTaut) {
          ASSERT_GE(DistanceLd(p1, p2), ld(L) * (1 - 4 * kEps));
          continue;
        }
        ASSERT_EQ(error, CatenaryError::kOk);
        ASSERT_TRUE(AllFinite(rope)) << "L=" << L << " ratio=" << ratio << " dz=" << dz;
        const double tol = 1e-9 * L;
        // However it is modelled, the rope reaches (almost) (z1 + z2 − L)/2 at its bottom.
        EXPECT_NEAR(rope.LowestPoint().z(), 0.5 * (p1.z() + p2.z() - L), 1e-6 * L);
        EXPECT_NEAR(rope.ArcLength(0, rope.horizontal_span_m()), L, tol);
        for (const Vec3& q : rope.Sample(17)) ASSERT_TRUE(q.allFinite());
        EXPECT_LE((rope.Sample(9).back() - p2).norm(), tol);
        if (!rope.is_vertical()) {
          EXPECT_LE((rope.PointAt(rope.horizontal_span_m()) - p2).norm(), tol)
              << "L=" << L << " ratio=" << ratio << " dz=" << dz;
          EXPECT_LE((rope.PointAt(0) - p1).norm(), tol);
        }
      }
    }
  }
}

TEST(Catenary, Errors) {
  const Vec3 o(0.5, -1.5, 2.0);
  struct Bad {
    Vec3 p1, p2;
    double length;
    CatenaryError expected;
    const char* what;
  };
  std::vector<Bad> cases = {
      {o, o + Vec3(1.2, 0, 0), 1.2, CatenaryError::kTaut, "level, |p1 − p2| = L"},
      {Vec3(0, 0, 0), Vec3(0.3, 0, 0.4), 0.5, CatenaryError::kTaut, "3-4-5, |p1 − p2| = L"},
      {o, o + Vec3(0, 0, 1.0), 1.0, CatenaryError::kTaut, "vertical, |p1 − p2| = L"},
      {o, o + Vec3(0, 0, -1.0), 1.0, CatenaryError::kTaut, "vertical down, |p1 − p2| = L"},
      {o, o + Vec3(0.6, 0.8, 0.1), 1.0, CatenaryError::kTaut, "|p1 − p2| > L"},
      {o, o + Vec3(3, 0, 0), 1.0, CatenaryError::kTaut, "|p1 − p2| = 3 L"},
      {o, o + Vec3(0.1, 0, 0), 0.0, CatenaryError::kNonPositiveLength, "L = 0"},
      {o, o + Vec3(0.1, 0, 0), -0.0, CatenaryError::kNonPositiveLength, "L = −0"},
      {o, o + Vec3(0.1, 0, 0), -1.0, CatenaryError::kNonPositiveLength, "L < 0"},
      {o, o, -1.0, CatenaryError::kNonPositiveLength, "coincident, L < 0"},
      {o, o + Vec3(0.1, 0, 0), kNaN, CatenaryError::kNonFinite, "L NaN"},
      {o, o + Vec3(0.1, 0, 0), kInf, CatenaryError::kNonFinite, "L inf"},
      {o, o + Vec3(0.1, 0, 0), -kInf, CatenaryError::kNonFinite, "L −inf"},
  };
  const Vec3 good2 = o + Vec3(0.1, 0.2, 0.05);
  for (int k = 0; k < 3; ++k) {
    for (double bad : {kNaN, kInf, -kInf}) {
      Vec3 p1 = o, p2 = good2;
      p1[k] = bad;
      cases.push_back({p1, good2, 1.0, CatenaryError::kNonFinite, "p1 not finite"});
      p2[k] = bad;
      cases.push_back({o, p2, 1.0, CatenaryError::kNonFinite, "p2 not finite"});
    }
  }
  const Catenary reference = Catenary::SolveOrThrow(Vec3(1, 2, 3), Vec3(1.5, 2, 3.1), 1.0);
  for (const Bad& bad : cases) {
    Catenary rope = reference;
    EXPECT_EQ(Catenary::Solve(bad.p1, bad.p2, bad.length, &rope), bad.expected) << bad.what;
    // `out` is left untouched on error.
    EXPECT_EQ(rope.p1_world(), reference.p1_world()) << bad.what;
    EXPECT_EQ(rope.p2_world(), reference.p2_world()) << bad.what;
    EXPECT_EQ(rope.length_m(), reference.length_m()) << bad.what;
    EXPECT_EQ(rope.a(), reference.a()) << bad.what;
    EXPECT_EQ(rope.b(), reference.b()) << bad.what;
    EXPECT_EQ(rope.vertex_height_m(), reference.vertex_height_m()) << bad.what;
    try {
      Catenary::SolveOrThrow(bad.p1, bad.p2, bad.length);
      ADD_FAILURE() << "SolveOrThrow did not throw: " << bad.what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("catenary"), std::string::npos) << e.what();
    } catch (...) {
      ADD_FAILURE() << "SolveOrThrow threw something other than std::invalid_argument: "
                    << bad.what;
    }
  }
  // Just slack is fine.
  Catenary rope;
  EXPECT_EQ(Catenary::Solve(o, o + Vec3(1.2, 0, 0), std::nextafter(1.2, 2.0), &rope),
            CatenaryError::kOk);
  EXPECT_TRUE(AllFinite(rope));
  EXPECT_THROW(rope.Sample(1), std::invalid_argument);
  EXPECT_THROW(rope.Sample(0), std::invalid_argument);
  EXPECT_EQ(rope.Sample(2).size(), 2u);
}

TEST(Catenary, ErrorStringsDistinct) {
  const std::vector<CatenaryError> all = {CatenaryError::kOk, CatenaryError::kNonFinite,
                                          CatenaryError::kNonPositiveLength, CatenaryError::kTaut,
                                          CatenaryError::kOutOfDomain};
  for (size_t i = 0; i < all.size(); ++i) {
    ASSERT_NE(ToString(all[i]), nullptr);
    EXPECT_GT(std::string(ToString(all[i])).size(), 0u);
    for (size_t j = 0; j < i; ++j) EXPECT_STRNE(ToString(all[i]), ToString(all[j]));
  }
}

TEST(Catenary, PointAtArcLengthClampsAndIsSymmetric) {
  // Swapping the mounts gives the same rope: the same lowest point, sag and samples reversed.
  std::mt19937_64 rng(5);
  for (int i = 0; i < 2000; ++i) {
    const RopeCase c = RandomCase(rng);
    Catenary forward, backward;
    if (Catenary::Solve(c.p1, c.p2, c.length, &forward) != CatenaryError::kOk) continue;
    ASSERT_EQ(Catenary::Solve(c.p2, c.p1, c.length, &backward), CatenaryError::kOk);
    const double tol = 1e-9 * c.length;
    ASSERT_NEAR(forward.LowestPoint().z(), backward.LowestPoint().z(), tol);
    ASSERT_NEAR(forward.Sag(), backward.Sag(), tol);
    const std::vector<Vec3> f = forward.Sample(11), b = backward.Sample(11);
    for (int k = 0; k < 11; ++k) ASSERT_LE((f[k] - b[10 - k]).norm(), tol) << "case " << i;
    ASSERT_LE((forward.PointAtArcLength(-1) - c.p1).norm(), 0.0);
    ASSERT_LE((forward.PointAtArcLength(2 * c.length) - c.p2).norm(), 0.0);
  }
}

}  // namespace
}  // namespace tetherplan
