// Oracle tests for core/geometry/body_triangle_sat: the loop-free separating-axis test of the V
// body against one triangle.
//
// Two independent oracles, neither using the SAT's shortcuts:
//  - clipping: the triangle clipped (Sutherland–Hodgman) by the body's K + 2 half-spaces, built
//    from BodyBuilder::Supports (the support values, not the vertices), is non-empty exactly
//    when the two meet — no separating axis involved;
//  - a generic SAT over the body mesh's own face normals and edges (unit axes, every vertex
//    scanned), which measures the signed gap: > 0 a separation lower bound, < 0 minus the
//    penetration depth. Disagreements are allowed only within kContactTol of contact.

#include "core/geometry/body_triangle_sat.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

namespace tetherplan {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180;
// Where the SAT and the oracles may differ: the signed gap within this of 0 (m). Bodies and
// triangles here span at most a few metres, so rounding is ~1e-15 m; 1e-9 leaves room for the
// oracles' own rounding at sliver triangles.
constexpr double kContactTol = 1e-9;

// One state's body in its own frame, in the three forms the test compares.
struct Body {
  BodyParams params;
  double rope_length = 1.2;
  FormationState state = FormationState::Zero();  // centre and yaw 0: the body frame
  double grow = 0;
  std::vector<Vec3> vertices;          // BodyBuilder::Vertices
  std::vector<Eigen::Vector3i> faces;  // BodyBuilder::triangles
  std::vector<Vec2> normals;           // K support normals at θ
  std::vector<double> supports;        // their support values, grown
  double half_thickness = 0;
};

Body MakeBody(const BodyParams& params, double rope_length, double d, double theta_rad,
              double grow) {
  Body b;
  b.params = params;
  b.rope_length = rope_length;
  b.state[kDistance] = d;
  b.state[kTheta] = theta_rad;
  b.grow = grow;
  const BodyBuilder builder(params, rope_length);
  b.vertices.resize(builder.vertex_count());
  EXPECT_EQ(builder.Vertices(b.state, b.vertices.data(), grow), CatenaryError::kOk);
  b.faces = builder.triangles();
  b.supports.resize(params.directions);
  EXPECT_EQ(builder.Supports(b.state, b.supports.data(), grow), CatenaryError::kOk);
  for (int k = 0; k < params.directions; ++k)
    b.normals.push_back(builder.SupportNormal(k, theta_rad));
  b.half_thickness = builder.half_thickness_m() + grow;
  return b;
}

Body RandomBody(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  static const int kDirections[] = {8, 12, 16, 24, 24, 24, 48, 256};
  BodyParams p;
  p.directions = kDirections[rng() % 8];
  p.uav_radius_m = uniform(0.02, 0.3);
  p.horizontal_offset_m = unit(rng) < 0.2 ? 0 : uniform(0, 0.2);
  p.thickness_m = uniform(0.01, 0.5);
  p.vertical_margin_m = unit(rng) < 0.2 ? 0 : uniform(0, 0.2);
  const double rope = uniform(0.5, 3);
  const double d = rope * uniform(0.02, 0.98);
  const double pick = unit(rng);
  const double theta = pick < 0.05   ? M_PI / 2 * (unit(rng) < 0.5 ? 1 : -1)  // vertical rope
                       : pick < 0.15 ? 0
                                     : uniform(-89.9, 89.9) * kDeg;
  const double grow = unit(rng) < 0.5 ? 0 : uniform(0, 0.1);
  return MakeBody(p, rope, d, theta, grow);
}

// Sutherland–Hodgman: `polygon` ∩ {p : f(p) ≤ 0} for an affine f.
template <typename F>
std::vector<Vec3> Clip(const std::vector<Vec3>& polygon, F&& f) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& p = polygon[i];
    const Vec3& q = polygon[(i + 1) % polygon.size()];
    const double fp = f(p), fq = f(q);
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) out.push_back(p + (fp / (fp - fq)) * (q - p));
  }
  return out;
}

// Whether the triangle meets the body's half-spaces: |y| ≤ t and n_k·(x, z) ≤ h_k for all k.
bool ClipOracle(const Body& body, const Vec3& a, const Vec3& b, const Vec3& c) {
  std::vector<Vec3> polygon = {a, b, c};
  const double t = body.half_thickness;
  polygon = Clip(polygon, [&](const Vec3& p) { return p.y() - t; });
  polygon = Clip(polygon, [&](const Vec3& p) { return -p.y() - t; });
  for (size_t k = 0; k < body.normals.size() && !polygon.empty(); ++k) {
    const Vec2& n = body.normals[k];
    polygon = Clip(polygon,
                   [&](const Vec3& p) { return n.x() * p.x() + n.y() * p.z() - body.supports[k]; });
  }
  return !polygon.empty();
}

// The largest signed gap between the projections of the body mesh and the triangle onto unit
// axes: the mesh's face normals, the triangle's normal, and mesh edge × triangle edge.
double Separation(const Body& body, const Vec3& a, const Vec3& b, const Vec3& c) {
  double best = -kInf;
  auto test = [&](Vec3 axis) {
    const double length = axis.norm();
    if (!(length > 1e-12)) return;
    axis /= length;
    double lo = kInf, hi = -kInf;
    for (const Vec3& v : body.vertices) {
      lo = std::min(lo, axis.dot(v));
      hi = std::max(hi, axis.dot(v));
    }
    const double ta = axis.dot(a), tb = axis.dot(b), tc = axis.dot(c);
    const double tlo = std::min({ta, tb, tc}), thi = std::max({ta, tb, tc});
    best = std::max(best, std::max(tlo - hi, lo - thi));
  };
  std::vector<Vec3> edges;
  std::map<std::pair<int, int>, bool> seen;
  for (const Eigen::Vector3i& f : body.faces) {
    const Vec3 &p = body.vertices[f[0]], &q = body.vertices[f[1]], &r = body.vertices[f[2]];
    test((q - p).cross(r - p));
    for (int j = 0; j < 3; ++j) {
      const int u = f[j], v = f[(j + 1) % 3];
      if (seen.emplace(std::minmax(u, v), true).second) {
        edges.push_back(body.vertices[v] - body.vertices[u]);
      }
    }
  }
  test((b - a).cross(c - a));
  for (const Vec3& e : edges) {
    test(e.cross(b - a));
    test(e.cross(c - b));
    test(e.cross(a - c));
  }
  return best;
}

bool Sat(const Body& body, const Vec3& a, const Vec3& b, const Vec3& c) {
  BodyTriangleSat sat(BodyBuilder(body.params, body.rope_length));
  sat.SetBody(body.vertices.data(), body.state[kTheta]);
  return sat.Intersects(a, b, c);
}

enum class Shape { kGeneric, kCollinear, kSegment, kPoint, kSliver };

// A random triangle around the body: vertices spread over scales from 1 mm to 3 m.
std::array<Vec3, 3> RandomTriangle(const Body& body, Shape shape, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  Vec3 lo = body.vertices[0], hi = lo;
  for (const Vec3& v : body.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vec3 size = hi - lo;
  const Vec3 centre =
      lo - 0.25 * size + Vec3(unit(rng), unit(rng), unit(rng)).cwiseProduct(1.5 * size);
  const double scale = std::pow(10.0, -3 + 3.5 * unit(rng));
  auto offset = [&]() -> Vec3 { return Vec3(gauss(rng), gauss(rng), gauss(rng)) * scale; };
  const Vec3 a = centre + offset(), b = centre + offset();
  Vec3 c = centre + offset();
  switch (shape) {
    case Shape::kGeneric:
      break;
    case Shape::kCollinear:
      c = a + (2 * unit(rng) - 0.5) * (b - a);
      break;
    case Shape::kSegment:
      c = unit(rng) < 0.5 ? a : b;
      break;
    case Shape::kPoint:
      return {a, a, a};
    case Shape::kSliver:
      c = a + unit(rng) * (b - a) + 1e-9 * offset().normalized();
      break;
  }
  return {a, b, c};
}

// Moves the triangle along a random direction to within 2^-depth of its size from where the
// clipping oracle's verdict flips (if it flips within 2^20 sizes): near-contact cases.
void NearContact(const Body& body, std::array<Vec3, 3>* triangle, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0, 1);
  const Vec3 direction = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  const double size = 1 + ((*triangle)[1] - (*triangle)[0]).norm();
  auto moved = [&](double s) {
    return std::array<Vec3, 3>{(*triangle)[0] + s * direction, (*triangle)[1] + s * direction,
                               (*triangle)[2] + s * direction};
  };
  auto meets = [&](double s) {
    const auto m = moved(s);
    return ClipOracle(body, m[0], m[1], m[2]);
  };
  const bool at_zero = meets(0);
  double far = size;
  for (int i = 0; i < 20 && meets(far) == at_zero && meets(-far) == at_zero; ++i) far *= 2;
  if (meets(far) == at_zero) far = -far;
  if (meets(far) == at_zero) return;
  double near_end = 0;
  const int depth = 10 + static_cast<int>(rng() % 35);
  for (int i = 0; i < depth; ++i) {
    const double mid = 0.5 * (near_end + far);
    (meets(mid) == at_zero ? near_end : far) = mid;
  }
  *triangle = moved(rng() % 2 ? near_end : far);
}

TEST(BodyTriangleSat, AgreesWithClippingAndGenericSatOnRandomBodiesAndTriangles) {
  std::mt19937_64 rng(20250114);
  std::uniform_real_distribution<double> unit(0, 1);
  std::map<Shape, int> hits, misses;
  int near_contact = 0, within_tol = 0;
  for (int body_index = 0; body_index < 300; ++body_index) {
    const Body body = RandomBody(rng);
    BodyTriangleSat sat(BodyBuilder(body.params, body.rope_length));
    sat.SetBody(body.vertices.data(), body.state[kTheta]);
    // The generic oracle costs O(K²) per triangle: fewer for the finest bodies.
    const int triangles = std::min(400, 6000 / body.params.directions);
    for (int i = 0; i < triangles; ++i) {
      const double pick = unit(rng);
      const Shape shape = pick < 0.6   ? Shape::kGeneric
                          : pick < 0.7 ? Shape::kCollinear
                          : pick < 0.8 ? Shape::kSegment
                          : pick < 0.9 ? Shape::kPoint
                                       : Shape::kSliver;
      std::array<Vec3, 3> t = RandomTriangle(body, shape, rng);
      if (unit(rng) < 0.4) {
        NearContact(body, &t, rng);
        ++near_contact;
      }
      const bool got = sat.Intersects(t[0], t[1], t[2]);
      const bool clipped = ClipOracle(body, t[0], t[1], t[2]);
      const double gap = Separation(body, t[0], t[1], t[2]);
      (got ? hits : misses)[shape]++;
      if (std::abs(gap) <= kContactTol) {
        ++within_tol;
        continue;
      }
      ASSERT_EQ(got, gap < 0) << "body " << body_index << " triangle " << i << " (shape "
                              << static_cast<int>(shape) << "): gap " << gap;
      ASSERT_EQ(got, clipped) << "body " << body_index << " triangle " << i << ": gap " << gap;
    }
  }
  // Every shape is seen meeting and missing the body (fewest: ~900 points meeting it); most
  // cases are decided beyond the tolerance (~4k of 63k are within it), and the near-contact
  // ones reach it.
  for (const Shape s :
       {Shape::kGeneric, Shape::kCollinear, Shape::kSegment, Shape::kPoint, Shape::kSliver}) {
    EXPECT_GE(hits[s], 500) << static_cast<int>(s);
    EXPECT_GE(misses[s], 500) << static_cast<int>(s);
  }
  EXPECT_GE(near_contact, 25000);
  EXPECT_GE(within_tol, 1000);
  EXPECT_LE(within_tol, 10000);
}

// A default body at θ = 0, where the first normal line is exactly x and the cap is exactly y.
Body FlatBody() { return MakeBody(BodyParams{}, 1.2, 0.6, 0, 0); }

TEST(BodyTriangleSat, TouchingIsACollisionAndTheNextDoubleIsFree) {
  const Body body = FlatBody();
  const double t = body.vertices[0].y();  // the +y cap
  // A triangle lying in the cap's plane, spanning the whole profile.
  auto cap = [&](double y) { return Sat(body, Vec3(-2, y, -2), Vec3(2, y, -2), Vec3(0, y, 2)); };
  EXPECT_TRUE(cap(t));
  EXPECT_FALSE(cap(std::nextafter(t, kInf)));
  EXPECT_TRUE(cap(std::nextafter(t, 0.0)));
  // A vertical triangle against the right-most profile vertex (face normal line 0 is x).
  double x_max = -kInf;
  for (const Vec3& v : body.vertices) x_max = std::max(x_max, v.x());
  auto side = [&](double x) { return Sat(body, Vec3(x, -1, -2), Vec3(x, 1, -2), Vec3(x, 0, 2)); };
  EXPECT_TRUE(side(x_max));
  EXPECT_FALSE(side(std::nextafter(x_max, kInf)));
  // A point triangle on that vertex, and just beyond it.
  int right = 0;
  for (int k = 0; k < static_cast<int>(body.vertices.size()); ++k)
    if (body.vertices[k].x() > body.vertices[right].x()) right = k;
  const Vec3 corner = body.vertices[right];
  EXPECT_TRUE(Sat(body, corner, corner, corner));
  const Vec3 beyond(std::nextafter(corner.x(), kInf), corner.y(), corner.z());
  EXPECT_FALSE(Sat(body, beyond, beyond, beyond));
}

TEST(BodyTriangleSat, DegenerateTrianglesAreDecidedExactly) {
  const Body body = FlatBody();
  const Vec3 inside = Vec3::Zero();  // the formation centre, between the UAVs
  const Vec3 outside(0, 0, 5);
  // Points, segments (repeated vertex, in any slot) and collinear triples through or beside
  // the body: each the verdict of its convex hull.
  EXPECT_TRUE(Sat(body, inside, inside, inside));
  EXPECT_FALSE(Sat(body, outside, outside, outside));
  const Vec3 left(-5, 0, 0), right(5, 0, 0), high_left(-5, 0, 5), high_right(5, 0, 5);
  for (const auto& [p, q, hit] : {std::tuple<Vec3, Vec3, bool>{left, right, true},
                                  {high_left, high_right, false},
                                  {left, outside, false},
                                  {left, Vec3(0, 0, 0), true}}) {
    EXPECT_EQ(Sat(body, p, p, q), hit);
    EXPECT_EQ(Sat(body, p, q, p), hit);
    EXPECT_EQ(Sat(body, q, p, p), hit);
    EXPECT_EQ(Sat(body, p, 0.5 * (p + q), q), hit);  // collinear, zero normal
    EXPECT_EQ(Sat(body, p, q, 0.25 * p + 0.75 * q), hit);
  }
}

TEST(BodyTriangleSat, NonFiniteInputIsACollisionNotALoop) {
  const Body body = FlatBody();
  const Vec3 far(10, 10, 10);
  // NaN fails every comparison: no axis separates, so the answer is the conservative one.
  EXPECT_TRUE(Sat(body, Vec3(kNaN, 0, 0), far, far));
  EXPECT_TRUE(Sat(body, Vec3(kNaN, kNaN, kNaN), Vec3(kNaN, kNaN, kNaN), Vec3(kNaN, kNaN, kNaN)));
  // Infinite coordinates return too (load validation keeps them out of every scene).
  Sat(body, Vec3(kInf, 0, 0), far, Vec3(0, -kInf, 0));
  Sat(body, Vec3(kInf, kInf, kInf), Vec3(-kInf, -kInf, -kInf), far);
}

}  // namespace
}  // namespace tetherplan
