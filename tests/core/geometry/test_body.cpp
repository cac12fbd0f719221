// Property tests for core/body: the closed convex V body around both UAVs and the whole rope.
//
// Every check here is independent of the body construction: mesh topology and orientation from
// the edge lists, convexity from the face planes, containment by a generalized winding number
// (solid angles) with an exact point–triangle distance for points on the surface, and the
// in-plane tightness against an own convex hull (Andrew's monotone chain) of densely sampled
// parts. The rope is the world-frame Catenary between the decomposed UAV positions.

#include "core/geometry/body.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetherplan {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180;

// Containment tolerance: a point may lie this far outside the surface (rounding).
constexpr double kInsideTol = 1e-9;
// A face whose smallest altitude is below this has no numerically meaningful plane at the 1e-9
// level (vertex rounding ~2e-15 m tilts it by 2e-15/altitude); convexity skips it.
constexpr double kDegenerateAltitude = 1e-5;
// Points deeper than this inside every (kept) face plane of the verified-convex mesh are
// accepted without the winding number; every other point gets the full independent test.
constexpr double kDeepInside = 1e-6;

// ---------------------------------------------------------------------------------------------
// Random valid states.

struct BodyCase {
  BodyParams params;
  double rope_length = 0;
  FormationState state;
  bool nearly_taut = false;
};

BodyCase RandomBodyCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  BodyCase c;
  c.rope_length = uniform(0.8, 2.0);
  BodyParams& p = c.params;
  p.uav_radius_m = uniform(0.02, 0.15);
  p.horizontal_offset_m = unit(rng) < 0.25 ? 0.0 : uniform(0.0, 0.25);
  p.thickness_m = uniform(0.02, 0.4);
  p.vertical_margin_m = unit(rng) < 0.25 ? 0.0 : uniform(0.0, 0.1);
  p.directions = unit(rng) < 0.7 ? 24 : 4 * (2 + static_cast<int>(unit(rng) * 15));  // 8..64
  const double L = c.rope_length;
  double d;
  if (unit(rng) < 0.1) {
    d = L * (1 - 1e-9);
    c.nearly_taut = true;
  } else {
    d = uniform(0.05, 0.98) * L;
  }
  double theta;
  const double pick = unit(rng);
  if (pick < 0.02)
    theta = 80 * kDeg;
  else if (pick < 0.04)
    theta = -80 * kDeg;
  else if (pick < 0.34)
    theta = (unit(rng) < 0.5 ? -1 : 1) * uniform(60, 80) * kDeg;
  else
    theta = uniform(-80, 80) * kDeg;
  const double yaw = uniform(-M_PI, M_PI);
  c.state << uniform(-10, 10), uniform(-10, 10), uniform(-10, 10), yaw, d, theta;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Mesh geometry helpers (own).

struct Plane {
  Vec3 normal;    // unit, outward
  double offset;  // inside: normal·x ≤ offset
};

double MinAltitude(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double twice_area = (b - a).cross(c - a).norm();
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return longest > 0 ? twice_area / longest : 0;
}

// Directed-edge check: every directed edge appears once and its reverse appears once, i.e. every
// undirected edge is in exactly two triangles, once in each direction.
::testing::AssertionResult ClosedAndConsistentlyOriented(
    const std::vector<Eigen::Vector3i>& triangles, int vertex_count) {
  std::vector<uint64_t> edges;
  edges.reserve(3 * triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (a < 0 || a >= vertex_count || b < 0 || b >= vertex_count || a == b) {
        return ::testing::AssertionFailure() << "bad triangle index " << a << "," << b;
      }
      edges.push_back(uint64_t(a) * vertex_count + b);
    }
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) {
    return ::testing::AssertionFailure() << "a directed edge is used twice";
  }
  for (uint64_t e : edges) {
    const uint64_t a = e / vertex_count, b = e % vertex_count;
    if (!std::binary_search(edges.begin(), edges.end(), b * vertex_count + a)) {
      return ::testing::AssertionFailure() << "edge " << a << "-" << b << " has no twin";
    }
  }
  std::vector<bool> used(vertex_count, false);
  for (const Eigen::Vector3i& t : triangles) used[t[0]] = used[t[1]] = used[t[2]] = true;
  if (std::find(used.begin(), used.end(), false) != used.end()) {
    return ::testing::AssertionFailure() << "an unused vertex";
  }
  return ::testing::AssertionSuccess();
}

double SignedVolume(const std::vector<Vec3>& v, const std::vector<Eigen::Vector3i>& triangles) {
  double six = 0;
  for (const Eigen::Vector3i& t : triangles) six += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
  return six / 6;
}

// Generalized winding number (van Oosterom–Strackee solid angles). Points within ~1e-9 m of the
// surface, where it is ill-conditioned, are settled by the exact distance instead.
double WindingNumber(const std::vector<Vec3>& v, const std::vector<Eigen::Vector3i>& triangles,
                     const Vec3& q) {
  double total = 0;
  for (const Eigen::Vector3i& t : triangles) {
    const Vec3 a = v[t[0]] - q, b = v[t[1]] - q, c = v[t[2]] - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    total += 2 * std::atan2(det, la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la);
  }
  return total / (4 * M_PI);
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double DistanceToSurface(const std::vector<Vec3>& v, const std::vector<Eigen::Vector3i>& triangles,
                         const Vec3& q) {
  double best = kInf;
  for (const Eigen::Vector3i& t : triangles) {
    best = std::min(best, (q - ClosestOnTriangle(q, v[t[0]], v[t[1]], v[t[2]])).norm());
  }
  return best;
}

struct InsideStats {
  long deep = 0, winding = 0, on_surface = 0;
};

// A closed mesh checked for convexity, with its (deduplicated) face planes.
struct CheckedMesh {
  std::vector<Vec3> v;  // relative to the formation centre
  const std::vector<Eigen::Vector3i>* triangles = nullptr;
  std::vector<Plane> planes;
  int skipped_exact = 0, skipped_thin = 0;  // degenerate faces: altitude < 1e-12 / < 1e-5
  double worst_convexity = -kInf;           // max over kept faces and vertices of n·v − offset

  // Inside (or on the surface within kInsideTol). `full` forces the winding number.
  ::testing::AssertionResult Contains(const Vec3& q, bool full, InsideStats* stats) const {
    bool deep = true;
    for (const Plane& p : planes) {
      if (!(p.normal.dot(q) - p.offset < -kDeepInside)) {
        deep = false;
        break;
      }
    }
    if (deep && !full) {
      ++stats->deep;
      return ::testing::AssertionSuccess();
    }
    const double w = WindingNumber(v, *triangles, q);
    if (deep && std::abs(w - 1) > 1e-9) {
      return ::testing::AssertionFailure()
             << "half-space test and winding number disagree: w = " << w;
    }
    if (w > 0.5) {
      ++stats->winding;
      return ::testing::AssertionSuccess();
    }
    const double distance = DistanceToSurface(v, *triangles, q);
    if (distance <= kInsideTol) {
      ++stats->on_surface;
      return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure()
           << "outside: winding number " << w << ", distance to the surface " << distance << " m";
  }
};

CheckedMesh CheckMesh(const BodyMesh& mesh, const Vec3& centre) {
  CheckedMesh out;
  out.triangles = &mesh.triangles;
  out.v.reserve(mesh.vertices_world.size());
  for (const Vec3& p : mesh.vertices_world) out.v.push_back(p - centre);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec3 &a = out.v[t[0]], &b = out.v[t[1]], &c = out.v[t[2]];
    const double altitude = MinAltitude(a, b, c);
    if (altitude < 1e-12) {
      ++out.skipped_exact;
      continue;
    }
    if (altitude < kDegenerateAltitude) {
      ++out.skipped_thin;
      continue;
    }
    const Vec3 normal = (b - a).cross(c - a).normalized();
    const double offset = normal.dot(a);
    for (const Vec3& p : out.v) {
      out.worst_convexity = std::max(out.worst_convexity, normal.dot(p) - offset);
    }
    bool duplicate = false;
    for (const Plane& p : out.planes) {
      if ((p.normal - normal).norm() < 1e-12 && std::abs(p.offset - offset) < 1e-12) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) out.planes.push_back({normal, offset});
  }
  return out;
}

// 50 Fibonacci points on a sphere.
std::vector<Vec3> FibonacciSphere(int n) {
  std::vector<Vec3> points;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1.0) / n;
    const double r = std::sqrt(1 - z * z);
    points.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return points;
}

// ---------------------------------------------------------------------------------------------

TEST(Body, RandomStatesClosedConvexAndContainRopeAndUavs) {
  std::mt19937_64 rng(424242);
  const std::vector<Vec3> sphere = FibonacciSphere(50);
  constexpr int kCases = 100000;
  InsideStats stats;
  long skipped_exact = 0, skipped_thin = 0, lowest_at_mount = 0, nearly_taut = 0;
  double worst_convexity = -kInf, worst_volume = 0;
  for (int i = 0; i < kCases; ++i) {
    const BodyCase c = RandomBodyCase(rng);
    const BodyBuilder builder(c.params, c.rope_length);
    const int K = c.params.directions;
    const BodyMesh mesh = builder.Mesh(c.state);
    ASSERT_EQ(static_cast<int>(mesh.vertices_world.size()), 2 * K);
    ASSERT_EQ(static_cast<int>(mesh.triangles.size()), 4 * K - 4);
    ASSERT_EQ(builder.vertex_count(), 2 * K);
    ASSERT_EQ(builder.triangle_count(), 4 * K - 4);
    ASSERT_TRUE(mesh.triangles == builder.triangles()) << "topology changed, case " << i;
    for (const Vec3& p : mesh.vertices_world) ASSERT_TRUE(p.allFinite()) << "case " << i;
    ASSERT_TRUE(ClosedAndConsistentlyOriented(mesh.triangles, 2 * K)) << "case " << i;

    const Vec3 centre = c.state.head<3>();
    const CheckedMesh checked = CheckMesh(mesh, centre);
    const double volume = SignedVolume(checked.v, mesh.triangles);
    ASSERT_GT(volume, 0) << "case " << i;
    ASSERT_LE(checked.worst_convexity, 1e-9) << "not convex, case " << i;
    worst_convexity = std::max(worst_convexity, checked.worst_convexity);
    skipped_exact += checked.skipped_exact;
    skipped_thin += checked.skipped_thin;

    // Volume = in-plane area × full thickness (own shoelace on the profile).
    std::vector<Vec2> profile(K);
    ASSERT_EQ(builder.Profile(c.state, profile.data()), CatenaryError::kOk);
    double twice_area = 0;
    for (int k = 0; k < K; ++k) {
      const Vec2& a = profile[k];
      const Vec2& b = profile[(k + 1) % K];
      twice_area += a.x() * b.y() - a.y() * b.x();
    }
    const double expected_volume = 0.5 * twice_area * 2 * builder.half_thickness_m();
    worst_volume = std::max(worst_volume, std::abs(volume / expected_volume - 1));
    ASSERT_NEAR(volume / expected_volume, 1, 1e-9) << "case " << i;
    ASSERT_EQ(builder.half_thickness_m(),
              std::max(0.5 * c.params.thickness_m, c.params.uav_radius_m));

    // The parts that must be inside.
    const UavPositions uav = Decompose(c.state);
    const Catenary rope = Catenary::SolveOrThrow(uav.p1_world, uav.p2_world, c.rope_length);
    if (!rope.is_vertical()) {
      const double b = rope.b();
      if (b < 0 || b > rope.horizontal_span_m()) ++lowest_at_mount;
    }
    nearly_taut += c.nearly_taut;
    // Every 200th state, and any state whose convexity check had to skip a thin face, runs the
    // winding number on every point (this also cross-checks the half-space shortcut).
    const bool full = i % 200 == 0 || checked.skipped_thin > 0;
    const Vec3 down(0, 0, c.params.vertical_margin_m);
    for (const Vec3& p : rope.Sample(200)) {
      ASSERT_TRUE(checked.Contains(p - centre, full, &stats)) << "rope sample, case " << i;
      ASSERT_TRUE(checked.Contains(p - down - centre, full, &stats))
          << "lowered rope sample, case " << i;
    }
    for (const Vec3& s : sphere) {
      const double r = c.params.uav_radius_m;
      ASSERT_TRUE(checked.Contains(uav.p1_world + r * s - centre, full, &stats))
          << "UAV1 sphere, case " << i;
      ASSERT_TRUE(checked.Contains(uav.p2_world + r * s - centre, full, &stats))
          << "UAV2 sphere, case " << i;
    }
    const double yaw = c.state[kYaw];
    const Vec3 e_u(std::cos(yaw), std::sin(yaw), 0);
    const double offset = c.params.horizontal_offset_m;
    ASSERT_TRUE(checked.Contains(uav.p2_world - offset * e_u - centre, full, &stats))
        << "P_left, case " << i;
    ASSERT_TRUE(checked.Contains(uav.p1_world + offset * e_u - centre, full, &stats))
        << "P_right, case " << i;

    // The test can fail: points just outside are rejected.
    if (full) {
      const Vec3 across(-std::sin(yaw), std::cos(yaw), 0);
      const double h = builder.half_thickness_m();
      InsideStats ignore;
      ASSERT_FALSE(checked.Contains(uav.p1_world + (h + 1e-6) * across - centre, true, &ignore));
      // Far below the rope and far above the UAVs (beyond any K-gon corner, K ≥ 8).
      ASSERT_FALSE(checked.Contains(
          rope.LowestPoint() - down - c.rope_length * Vec3::UnitZ() - centre, true, &ignore));
      ASSERT_FALSE(checked.Contains(uav.p1_world.cwiseMax(uav.p2_world) +
                                        (c.params.uav_radius_m + c.rope_length) * Vec3::UnitZ() -
                                        centre,
                                    true, &ignore));
    }
  }
  std::printf("body: %d states (%ld nearly taut, %ld with the lowest point at a mount)\n", kCases,
              nearly_taut, lowest_at_mount);
  std::printf(
      "  inside checks: %ld deep (half-space), %ld by winding number, %ld on the "
      "surface (distance <= %.0e m)\n",
      stats.deep, stats.winding, stats.on_surface, kInsideTol);
  std::printf(
      "  degenerate faces skipped by the convexity check: %ld exact (altitude < 1e-12), "
      "%ld thin (< %.0e m); worst vertex beyond a face plane %.2e m; "
      "worst |volume/(area*thickness) - 1| %.2e\n",
      skipped_exact, skipped_thin, kDegenerateAltitude, worst_convexity, worst_volume);
  EXPECT_GT(lowest_at_mount, kCases / 100);
  EXPECT_GT(nearly_taut, kCases / 20);
}

// ---------------------------------------------------------------------------------------------
// Tightness in the formation plane.

std::vector<Vec2> ConvexHull(std::vector<Vec2> points) {  // Andrew's monotone chain, CCW
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double ShoelaceArea(const std::vector<Vec2>& polygon) {
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

// Outward normals θ + k·2π/K: the body's documented support directions (evenly spaced,
// including the UAV line and its normals).
std::vector<Vec2> SupportNormals(int K, double theta) {
  std::vector<Vec2> normals(K);
  for (int k = 0; k < K; ++k) {
    const double angle = theta + k * 2 * M_PI / K;
    normals[k] = Vec2(std::cos(angle), std::sin(angle));
  }
  return normals;
}

// The polygon circumscribing `hull` with those K support lines, by own half-plane intersection.
std::vector<Vec2> CircumscribedKGon(const std::vector<Vec2>& hull, int K, double theta) {
  const std::vector<Vec2> normals = SupportNormals(K, theta);
  std::vector<double> support(K, -kInf);
  for (int k = 0; k < K; ++k) {
    for (const Vec2& p : hull) support[k] = std::max(support[k], normals[k].dot(p));
  }
  std::vector<Vec2> polygon(K);
  for (int k = 0; k < K; ++k) {  // intersect line k with line k + 1 (Cramer's rule)
    const Vec2& m = normals[k];
    const Vec2& n = normals[(k + 1) % K];
    const double det = m.x() * n.y() - m.y() * n.x();
    polygon[k] = Vec2(support[k] * n.y() - support[(k + 1) % K] * m.y(),
                      m.x() * support[(k + 1) % K] - n.x() * support[k]) /
                 det;
  }
  return polygon;
}

// A sound upper bound on area(circumscribed K-gon) − area(hull): between the support points
// t_k, t_{k+1} of neighbouring directions the gap lies in the triangle t_k, v_k, t_{k+1} whose
// apex angle is π − 2π/K, so its area is at most |t_k t_{k+1}|²·tan(π/K)/4.
double CircumscriptionExcessBound(const std::vector<Vec2>& hull, int K, double theta) {
  const std::vector<Vec2> normals = SupportNormals(K, theta);
  std::vector<Vec2> touch(K);
  for (int k = 0; k < K; ++k) {
    double best = -kInf;
    for (const Vec2& p : hull) {
      if (normals[k].dot(p) > best) {
        best = normals[k].dot(p);
        touch[k] = p;
      }
    }
  }
  double excess = 0;
  for (int k = 0; k < K; ++k) excess += (touch[(k + 1) % K] - touch[k]).squaredNorm();
  return excess * std::tan(M_PI / K) / 4;
}

// Dense samples, in the formation plane (u along the heading from the centre, w up), of what the
// profile is documented to enclose: a disc of uav_radius around each UAV, the offset mounts
// P_left / P_right, and the rope swept down by vertical_margin (whose hull is that of the rope
// and the rope lowered by the margin). From the world-frame rope between the decomposed UAVs.
struct PlaneParts {
  std::vector<Vec2> rope, lowered, discs, offset_mounts;
  std::vector<Vec2> All() const {
    std::vector<Vec2> all = rope;
    all.insert(all.end(), lowered.begin(), lowered.end());
    all.insert(all.end(), discs.begin(), discs.end());
    all.insert(all.end(), offset_mounts.begin(), offset_mounts.end());
    return all;
  }
};

PlaneParts SamplePlaneParts(const FormationState& s, double rope_length, const BodyParams& params,
                            int rope_samples, int disc_samples) {
  const Vec3 centre = s.head<3>();
  const Vec3 e_u(std::cos(s[kYaw]), std::sin(s[kYaw]), 0);
  auto to_plane = [&](const Vec3& p) { return Vec2((p - centre).dot(e_u), p.z() - centre.z()); };
  const UavPositions uav = Decompose(s);
  const Catenary rope = Catenary::SolveOrThrow(uav.p1_world, uav.p2_world, rope_length);
  PlaneParts parts;
  for (const Vec3& p : rope.Sample(rope_samples)) {
    parts.rope.push_back(to_plane(p));
    parts.lowered.push_back(to_plane(p) - Vec2(0, params.vertical_margin_m));
  }
  for (int k = 0; k < disc_samples; ++k) {
    const double angle = 2 * M_PI * k / disc_samples;
    const Vec2 ring = params.uav_radius_m * Vec2(std::cos(angle), std::sin(angle));
    parts.discs.push_back(to_plane(uav.p1_world) + ring);
    parts.discs.push_back(to_plane(uav.p2_world) + ring);
  }
  parts.offset_mounts.push_back(to_plane(uav.p2_world) - Vec2(params.horizontal_offset_m, 0));
  parts.offset_mounts.push_back(to_plane(uav.p1_world) + Vec2(params.horizontal_offset_m, 0));
  return parts;
}

TEST(Body, InPlaneTightnessTable) {
  const double L = 1.2;
  const BodyParams params;  // defaults, K = 24
  const BodyBuilder builder(params, L);
  const int K = params.directions;
  const double circumscribed_disc = (K / M_PI) * std::tan(M_PI / K);
  std::ostringstream table;
  table << "L = 1.2 m, default BodyParams (r = " << params.uav_radius_m
        << ", offset = " << params.horizontal_offset_m << ", margin = " << params.vertical_margin_m
        << ", K = " << K << ")\n"
        << "  ratio = profile / hull(rope, lowered rope, UAV discs, P_left/right)\n"
        << "  d[m] th[deg] | profile hull(parts) ratio bound | /own K-gon | hull(rope+discs)"
           " ratio | hull(rope) seedV seedV/hull(rope)\n";
  double worst_ratio = 0, worst_kgon = 0, worst_bound = 0;
  for (double d : {0.3, 0.5, 0.7, 0.9, 1.1}) {
    for (double theta_deg : {0.0, 30.0, 60.0}) {
      FormationState s;
      s << 0.4, -0.3, 2.0, 0.7, d, theta_deg * kDeg;
      std::vector<Vec2> profile(K);
      ASSERT_EQ(builder.Profile(s, profile.data()), CatenaryError::kOk);
      const double profile_area = ShoelaceArea(profile);
      ASSERT_GT(profile_area, 0) << "profile not counter-clockwise";

      const PlaneParts sampled = SamplePlaneParts(s, L, params, 4001, 720);
      const std::vector<Vec2> parts = sampled.All();
      std::vector<Vec2> rope_and_discs = sampled.rope;
      rope_and_discs.insert(rope_and_discs.end(), sampled.discs.begin(), sampled.discs.end());

      // Containment in the plane: every part point inside the convex profile.
      for (const Vec2& q : parts) {
        for (int k = 0; k < K; ++k) {
          const Vec2& a = profile[k];
          const Vec2& b = profile[(k + 1) % K];
          const double side = (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x());
          ASSERT_GE(side, -1e-12 * (b - a).norm()) << "d=" << d << " theta=" << theta_deg;
        }
      }
      const std::vector<Vec2> hull = ConvexHull(parts);
      const double hull_parts = ShoelaceArea(hull);
      const double kgon = ShoelaceArea(CircumscribedKGon(hull, K, s[kTheta]));
      const double hull_rope_discs = ShoelaceArea(ConvexHull(rope_and_discs));
      const double hull_rope = ShoelaceArea(ConvexHull(sampled.rope));
      const SeedVProfile seed = builder.SeedV(s);
      const double ratio = profile_area / hull_parts;
      worst_ratio = std::max(worst_ratio, ratio);
      worst_kgon = std::max(worst_kgon, std::abs(profile_area / kgon - 1));
      EXPECT_GE(ratio, 1.0) << "d=" << d << " theta=" << theta_deg;
      // The profile is exactly the K-gon circumscribing the parts (to the sampling of the
      // parts): its support values are neither loose nor short.
      EXPECT_NEAR(profile_area / kgon, 1, 1e-5) << "d=" << d << " theta=" << theta_deg;
      // The ratio is not bounded by (K/π)tan(π/K) = 1.0058, which holds for a disc only: the
      // hull has straight tangent segments (disc to rope bottom) whose normals fall between
      // support directions. The sound bound is 1 + Σ|t_k t_{k+1}|²·tan(π/K)/(4·hull area).
      const double bound = 1 + CircumscriptionExcessBound(hull, K, s[kTheta]) / hull_parts;
      worst_bound = std::max(worst_bound, bound);
      EXPECT_LE(ratio, bound) << "d=" << d << " theta=" << theta_deg;
      char line[200];
      std::snprintf(line, sizeof line,
                    "  %4.1f %5.0f   | %7.4f %7.4f   %6.4f %6.4f | %9.6f  | %7.4f          %6.4f |"
                    " %7.4f  %7.4f %6.3f\n",
                    d, theta_deg, profile_area, hull_parts, ratio, bound, profile_area / kgon,
                    hull_rope_discs, profile_area / hull_rope_discs, hull_rope, seed.area_m2,
                    seed.area_m2 / hull_rope);
      table << line;
    }
  }
  std::printf(
      "%s  worst profile / hull(parts) = %.4f (largest sound bound %.4f); worst "
      "|profile / own K-gon - 1| = %.1e; (K/pi)tan(pi/K) = %.4f (discs only)\n",
      table.str().c_str(), worst_ratio, worst_bound, worst_kgon, circumscribed_disc);
  ::testing::Test::RecordProperty("tightness_table", table.str());
  ::testing::Test::RecordProperty("worst_profile_over_hull", std::to_string(worst_ratio));
}

// The figures README.md ("V body.") and body.h state for the default body (L = 1.2 m, K = 24):
// the in-plane area over the area of the hull of exactly the documented parts, sampled densely,
// on a fixed-seed sample of random states per domain. The hull's long straight tangent edges
// (UAV disc or offset mount down to the rope) have normals between support directions, so the
// excess is not the disc's (K/π)tan(π/K) but up to ℓ²·tan(π/K)/4 per edge of length ℓ; it is
// largest where the hull is narrow (small d, the rope hanging as two nearly vertical strands).
TEST(Body, InPlaneAreaOverHullWithinTheStatedBound) {
  const double L = 1.2;
  const BodyParams params;
  const BodyBuilder builder(params, L);
  const int K = params.directions;
  struct Domain {
    double d_min_m, d_max_m, theta_max_deg;
    double stated_max;     // an upper bound, as README.md and body.h state it
    double stated_median;  // rounded to two decimals, as stated
    // README.md's figures against the rope and UAV discs alone (rounded).
    double stated_rope_disc_max, stated_rope_disc_median;
  };
  const Domain domains[] = {
      {0.3, 1.1, 60, 1.14, 1.03, 1.18, 1.09},  // the bundled scenarios' d and default θ range
      {0.3, 1.1, 85, 1.20, 1.04, 1.23, 1.10},
      {0.05 * L, 0.98 * L, 85, 1.36, 1.05, 1.41, 1.10},  // nearly the whole d range
  };
  constexpr int kStates = 5000;
  for (const Domain& domain : domains) {
    std::mt19937_64 rng(20240508);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
    std::vector<double> ratios, rope_disc_ratios;
    double worst_derived = 0;
    for (int i = 0; i < kStates; ++i) {
      FormationState s;
      s << uniform(-5, 5), uniform(-5, 5), uniform(0, 3), uniform(-M_PI, M_PI),
          uniform(domain.d_min_m, domain.d_max_m),
          uniform(-domain.theta_max_deg, domain.theta_max_deg) * kDeg;
      std::vector<Vec2> profile(K);
      ASSERT_EQ(builder.Profile(s, profile.data()), CatenaryError::kOk);
      const double profile_area = ShoelaceArea(profile);
      const PlaneParts parts = SamplePlaneParts(s, L, params, 501, 180);
      const std::vector<Vec2> hull = ConvexHull(parts.All());
      const double hull_area = ShoelaceArea(hull);
      const double ratio = profile_area / hull_area;
      // A sampled hull lies inside the exact one, which the profile circumscribes.
      ASSERT_GE(ratio, 1.0) << "case " << i;
      // The derived bound for this hull (CircumscriptionExcessBound) holds as well.
      const double derived = 1 + CircumscriptionExcessBound(hull, K, s[kTheta]) / hull_area;
      ASSERT_LE(ratio, derived) << "case " << i;
      worst_derived = std::max(worst_derived, derived);
      ratios.push_back(ratio);
      std::vector<Vec2> rope_and_discs = parts.rope;
      rope_and_discs.insert(rope_and_discs.end(), parts.discs.begin(), parts.discs.end());
      rope_disc_ratios.push_back(profile_area / ShoelaceArea(ConvexHull(rope_and_discs)));
    }
    std::sort(ratios.begin(), ratios.end());
    std::sort(rope_disc_ratios.begin(), rope_disc_ratios.end());
    const double worst = ratios.back(), median = ratios[kStates / 2];
    std::printf(
        "d in [%.2f, %.3f] m, |theta| <= %.0f deg, %d states: profile / hull(parts) max %.4f, "
        "median %.4f (largest derived bound %.4f); profile / hull(rope, UAV discs) max %.4f, "
        "median %.4f\n",
        domain.d_min_m, domain.d_max_m, domain.theta_max_deg, kStates, worst, median, worst_derived,
        rope_disc_ratios.back(), rope_disc_ratios[kStates / 2]);
    EXPECT_LE(worst, domain.stated_max) << "|theta| <= " << domain.theta_max_deg;
    EXPECT_NEAR(median, domain.stated_median, 0.005) << "|theta| <= " << domain.theta_max_deg;
    EXPECT_NEAR(rope_disc_ratios.back(), domain.stated_rope_disc_max, 0.005);
    EXPECT_NEAR(rope_disc_ratios[kStates / 2], domain.stated_rope_disc_median, 0.005);
  }
}

// ---------------------------------------------------------------------------------------------

// The grown body (Vertices with grow_m) is what certifies a margin of clearance: it must hold
// every point within grow_m of the body — the extreme ones are the body's vertices pushed out
// by grow_m in any direction — and stay tight: each vertex moves by at most
// grow_m·sqrt(1/cos²(π/K) + 1) (support lines pushed out, plus the thickness).
TEST(Body, GrownBodyHoldsEveryPointWithinTheMarginAndNoMore) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> unit(0, 1);
  const std::vector<Vec3> sphere = FibonacciSphere(50);
  InsideStats stats;
  for (int i = 0; i < 3000; ++i) {
    const BodyCase c = RandomBodyCase(rng);
    const BodyBuilder builder(c.params, c.rope_length);
    const int K = c.params.directions;
    const double grow = std::pow(10.0, -3 + 2.5 * unit(rng));  // 1 mm .. 0.3 m
    BodyMesh body = builder.Mesh(c.state), grown;
    grown.vertices_world.resize(builder.vertex_count());
    grown.triangles = builder.triangles();
    ASSERT_EQ(builder.Vertices(c.state, grown.vertices_world.data(), grow), CatenaryError::kOk);
    std::vector<Vec3> same(builder.vertex_count());
    ASSERT_EQ(builder.Vertices(c.state, same.data(), 0.0), CatenaryError::kOk);
    ASSERT_TRUE(same == body.vertices_world) << "grow 0 must be the body, case " << i;

    const Vec3 centre = c.state.head<3>();
    const CheckedMesh checked = CheckMesh(grown, centre);
    ASSERT_LE(checked.worst_convexity, 1e-9) << "grown body not convex, case " << i;
    const double reach =
        grow * std::sqrt(1 / std::pow(std::cos(M_PI / K), 2) + 1) * (1 + 1e-9) + 1e-12;
    for (int v = 0; v < builder.vertex_count(); ++v) {
      ASSERT_LE((grown.vertices_world[v] - body.vertices_world[v]).norm(), reach)
          << "vertex " << v << ", case " << i;
      for (const Vec3& direction : sphere) {
        const Vec3 q = body.vertices_world[v] + grow * direction - centre;
        ASSERT_TRUE(checked.Contains(q, false, &stats)) << "vertex " << v << ", case " << i;
      }
    }
  }
  EXPECT_GT(stats.deep + stats.winding, 0);
}

// SupportBound from the support values equals the support of the profile's vertices (an upper
// bound by construction; exact because the support values are those of a convex set), in any
// direction and length, from any starting guess of the cone.
TEST(Body, SupportBoundEqualsTheProfileSupportInEveryDirection) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> unit(0, 1);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const BodyCase c = RandomBodyCase(rng);
    const BodyBuilder builder(c.params, c.rope_length);
    const int K = c.params.directions;
    const double grow = unit(rng) < 0.5 ? 0.0 : 0.1 * unit(rng);
    std::vector<double> support(K);
    std::vector<Vec2> profile(K);
    ASSERT_EQ(builder.Supports(c.state, support.data()), CatenaryError::kOk);
    ASSERT_EQ(builder.Profile(c.state, profile.data(), grow), CatenaryError::kOk);
    const double theta = c.state[kTheta];
    for (int j = 0; j < 8; ++j) {
      const double angle = 2 * M_PI * unit(rng), length = j == 0 ? 0.0 : 2 * unit(rng);
      const Vec2 m = length * Vec2(std::cos(angle), std::sin(angle));
      double want = -kInf;
      for (const Vec2& v : profile) want = std::max(want, m.dot(v));
      int cone = static_cast<int>(K * unit(rng)) - K / 2;
      const double got =
          builder.SupportBound(support.data(), grow, Eigen::Rotation2Dd(-theta) * m, &cone);
      ASSERT_GE(cone, 0);
      ASSERT_LT(cone, K);
      ASSERT_GE(got, want - 1e-12 * (1 + std::abs(want))) << "case " << i << ", direction " << j;
      worst = std::max(worst, std::abs(got - want));
    }
  }
  EXPECT_LE(worst, 1e-12);
}

TEST(Body, TopologyIsTheSameForEveryStateAndBuilder) {
  const BodyParams params;
  const BodyBuilder a(params, 1.2), b(params, 1.7);
  EXPECT_TRUE(a.triangles() == b.triangles());
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    BodyCase c = RandomBodyCase(rng);
    c.params = params;
    const BodyBuilder builder(params, c.rope_length);
    EXPECT_TRUE(builder.Mesh(c.state).triangles == a.triangles());
  }
}

TEST(Body, VerticesErrorsWriteNoNaN) {
  const BodyParams params;
  const double L = 1.2;
  const BodyBuilder builder(params, L);
  FormationState good;
  good << 1, 2, 3, 0.3, 0.7, 0.2;
  std::vector<Vec3> buffer(builder.vertex_count());
  ASSERT_EQ(builder.Vertices(good, buffer.data()), CatenaryError::kOk);

  struct Bad {
    FormationState state;
    CatenaryError expected;
    std::string what;
  };
  std::vector<Bad> bad;
  for (int k = 0; k < 6; ++k) {
    for (double value : {kNaN, kInf, -kInf}) {
      FormationState s = good;
      s[k] = value;
      bad.push_back({s, CatenaryError::kNonFinite, "component " + std::to_string(k)});
    }
  }
  for (double d : {L, std::nextafter(L, 2.0), 1.5 * L, L * (1 + 1e-12)}) {
    FormationState s = good;
    s[kDistance] = d;
    bad.push_back({s, CatenaryError::kTaut, "d = " + std::to_string(d)});
    s[kTheta] = 80 * kDeg;
    bad.push_back({s, CatenaryError::kTaut, "steep, d = " + std::to_string(d)});
  }
  for (const Bad& b : bad) {
    for (Vec3& p : buffer) p.setConstant(12345.0);
    EXPECT_EQ(builder.Vertices(b.state, buffer.data()), b.expected) << b.what;
    for (const Vec3& p : buffer) ASSERT_TRUE(p.allFinite()) << b.what;
    EXPECT_THROW(builder.Mesh(b.state), std::invalid_argument) << b.what;
    // Profile and SeedV are in-plane and read only d and θ: a bad centre or yaw is not
    // theirs to report, but they must never write NaN either.
    const bool in_plane_bad = !std::isfinite(b.state[kDistance]) ||
                              !std::isfinite(b.state[kTheta]) || b.expected == CatenaryError::kTaut;
    std::vector<Vec2> profile(params.directions, Vec2(12345.0, 12345.0));
    const CatenaryError profile_error = builder.Profile(b.state, profile.data());
    for (const Vec2& p : profile) ASSERT_TRUE(p.allFinite()) << b.what;
    if (in_plane_bad) {
      EXPECT_EQ(profile_error, b.expected) << b.what;
      EXPECT_THROW(builder.SeedV(b.state), std::invalid_argument) << b.what;
    }
  }
  // Vertically aligned UAVs (|θ| = 90°) hang the rope straight down and still get a body.
  for (double theta : {M_PI / 2, -M_PI / 2}) {
    FormationState s = good;
    s[kTheta] = theta;
    EXPECT_EQ(builder.Vertices(s, buffer.data()), CatenaryError::kOk) << theta;
    for (const Vec3& p : buffer) ASSERT_TRUE(p.allFinite());
  }
  // Outside the formation domain (d ≤ 0 or |θ| > 90°): refused, not meshed.
  for (double theta : {100 * kDeg, -100 * kDeg, 3.0}) {
    FormationState s = good;
    s[kTheta] = theta;
    for (Vec3& p : buffer) p.setConstant(12345.0);
    EXPECT_EQ(builder.Vertices(s, buffer.data()), CatenaryError::kOutOfDomain) << theta;
    for (const Vec3& p : buffer) ASSERT_TRUE(p.allFinite());
    EXPECT_THROW(builder.Mesh(s), std::invalid_argument);
  }
  for (double d : {0.0, -0.0, -0.5}) {
    FormationState s = good;
    s[kDistance] = d;
    EXPECT_EQ(builder.Vertices(s, buffer.data()), CatenaryError::kOutOfDomain) << d;
    EXPECT_THROW(builder.Mesh(s), std::invalid_argument);
  }
  // Just inside the domain still meshes.
  FormationState steep = good;
  steep[kTheta] = std::nextafter(M_PI / 2, 0.0);
  EXPECT_EQ(builder.Vertices(steep, buffer.data()), CatenaryError::kOk);
  for (const Vec3& p : buffer) ASSERT_TRUE(p.allFinite());
  FormationState tiny = good;
  tiny[kDistance] = 1e-9;
  EXPECT_EQ(builder.Vertices(tiny, buffer.data()), CatenaryError::kOk);
  for (const Vec3& p : buffer) ASSERT_TRUE(p.allFinite());
}

TEST(Body, ValidateBodyParamsRejectsEachBadField) {
  const BodyParams good;
  EXPECT_NO_THROW(ValidateBodyParams(good));
  BodyParams zeros = good;
  zeros.horizontal_offset_m = 0;
  zeros.vertical_margin_m = 0;
  zeros.directions = 8;
  EXPECT_NO_THROW(ValidateBodyParams(zeros));
  zeros.directions = kMaxDirections;
  EXPECT_NO_THROW(ValidateBodyParams(zeros));
  zeros.directions = 12;
  EXPECT_NO_THROW(ValidateBodyParams(zeros));

  struct Bad {
    const char* field;
    BodyParams params;
  };
  std::vector<Bad> bad;
  auto add = [&](const char* field, auto mutate) {
    BodyParams p = good;
    mutate(p);
    bad.push_back({field, p});
  };
  for (double v : {0.0, -0.01, kNaN, kInf, -kInf}) {
    add("uav_radius", [&](BodyParams& p) { p.uav_radius_m = v; });
    add("thickness", [&](BodyParams& p) { p.thickness_m = v; });
  }
  for (double v : {-1e-12, -0.01, kNaN, kInf, -kInf}) {
    add("horizontal_offset", [&](BodyParams& p) { p.horizontal_offset_m = v; });
    add("vertical_margin", [&](BodyParams& p) { p.vertical_margin_m = v; });
  }
  for (int k : {7, 0, -1, 4, 10, 25, 26, kMaxDirections - 1, kMaxDirections + 4}) {
    add("directions", [&](BodyParams& p) { p.directions = k; });
  }
  for (const Bad& b : bad) {
    try {
      ValidateBodyParams(b.params);
      ADD_FAILURE() << "accepted a bad " << b.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(b.field), std::string::npos) << e.what();
    }
    EXPECT_THROW(BodyBuilder(b.params, 1.2), std::invalid_argument) << b.field;
  }
  for (double L : {0.0, -1.0, kNaN, kInf}) {
    EXPECT_THROW(BodyBuilder(good, L), std::invalid_argument) << "rope length " << L;
  }
}

TEST(Body, PolygonArea) {
  EXPECT_DOUBLE_EQ(PolygonArea({Vec2(0, 0), Vec2(2, 0), Vec2(2, 1), Vec2(0, 1)}), 2.0);
  EXPECT_DOUBLE_EQ(PolygonArea({Vec2(0, 0), Vec2(0, 1), Vec2(2, 1), Vec2(2, 0)}), -2.0);
  EXPECT_DOUBLE_EQ(PolygonArea({Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}), 0.5);
}

}  // namespace
}  // namespace tetherplan
