#include "core/geometry/body.h"

#include "core/util/ranges.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tetherplan {
namespace {

// The rope of a state in the formation plane: mounts at (∓dh/2, ∓dz/2) for UAV2 / UAV1 and a
// catenary whose own horizontal coordinate is u + dh/2.
struct PlaneRope {
  Eigen::Vector2d left_uw, right_uw;  // UAV2, UAV1
  Catenary curve;
  double cos_theta, sin_theta;  // of the state's elevation
};

// `normal` turned by the angle of (cos_a, sin_a): what Eigen::Rotation2Dd(a) * normal computes,
// to the bit, without its sine and cosine.
Eigen::Vector2d Turn(double cos_a, double sin_a, const Eigen::Vector2d& normal) {
  return Eigen::Vector2d(cos_a * normal.x() - sin_a * normal.y(),
                         sin_a * normal.x() + cos_a * normal.y());
}

CatenaryError SolvePlaneRope(const FormationState& state, double rope_length, PlaneRope* out) {
  const double d = state[kDistance];
  if (!std::isfinite(d) || !std::isfinite(state[kTheta])) return CatenaryError::kNonFinite;
  if (!(d > 0) || !(std::abs(state[kTheta]) <= M_PI / 2)) return CatenaryError::kOutOfDomain;
  // d ≥ L is taut even where rounding d·cos θ and d·sin θ puts the mounts just inside L.
  if (!(d < rope_length)) return CatenaryError::kTaut;
  const double cos_theta = std::cos(state[kTheta]), sin_theta = std::sin(state[kTheta]);
  out->cos_theta = cos_theta;
  out->sin_theta = sin_theta;
  const double dh = d * cos_theta;
  const double dz = d * sin_theta;
  out->left_uw = Eigen::Vector2d(-0.5 * dh, -0.5 * dz);
  out->right_uw = Eigen::Vector2d(0.5 * dh, 0.5 * dz);
  return Catenary::Solve(Eigen::Vector3d(-0.5 * dh, 0, -0.5 * dz),
                         Eigen::Vector3d(0.5 * dh, 0, 0.5 * dz), rope_length, &out->curve);
}

// Root of a monotone function on [lo, hi] by Newton's method kept inside a shrinking bracket.
template <typename F>
double BracketedNewton(F&& value_and_derivative, double lo, double hi) {
  double f_lo, df;
  value_and_derivative(lo, &f_lo, &df);
  double t = 0.5 * (lo + hi);
  for (int i = 0; i < 60; ++i) {
    double f;
    value_and_derivative(t, &f, &df);
    if (f == 0) return t;
    if ((f < 0) == (f_lo < 0))
      lo = t;
    else
      hi = t;
    double next = t - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 1e-14 * (1 + std::abs(t))) return next;
    t = next;
  }
  return t;
}

}  // namespace

void ValidateBodyParams(const BodyParams& params, const Validation& v) {
  v.InRange(params.uav_radius_m, range::kMinLengthM, range::kMaxLengthM, "uav_radius_m");
  v.InRange(params.horizontal_offset_m, 0, range::kMaxLengthM, "horizontal_offset_m");
  v.InRange(params.thickness_m, range::kMinLengthM, range::kMaxLengthM, "thickness_m");
  v.InRange(params.vertical_margin_m, 0, range::kMaxLengthM, "vertical_margin_m");
  v.IntInRange(params.directions, 8, kMaxDirections, "directions");
  v.Require(params.directions % 4 == 0, "directions", "a multiple of 4", params.directions);
}

BodyBuilder::BodyBuilder(const BodyParams& params, double rope_length_m)
    : params_(params), rope_length_(rope_length_m) {
  const Validation v("BodyBuilder: ");
  ValidateBodyParams(params, v);
  v.Positive(rope_length_m, "rope_length_m");
  half_thickness_ = std::max(0.5 * params.thickness_m, params.uav_radius_m);
  const int k_count = params.directions;
  const double step = 2 * M_PI / k_count;
  // Directions at multiples of 90° from the UAV line (the table is turned by θ per state):
  // the normals of the discs' common tangents must be among them, or two neighbouring
  // support lines would meet in a roof far above a long, flat-topped body.
  normals_.resize(k_count);
  for (int k = 0; k < k_count; ++k) {
    normals_[k] = Eigen::Vector2d(std::cos(k * step), std::sin(k * step));
  }
  sin_step_ = std::sin(step);

  // Vertices 0..K−1 on the +normal face, K..2K−1 on the −normal face. (u, w, normal) is a
  // left-handed frame, so the +normal cap runs against the profile's counter-clockwise order.
  triangles_.reserve(triangle_count());
  for (int k = 1; k + 1 < k_count; ++k) triangles_.emplace_back(0, k + 1, k);
  for (int k = 1; k + 1 < k_count; ++k)
    triangles_.emplace_back(k_count, k_count + k, k_count + k + 1);
  for (int k = 0; k < k_count; ++k) {
    const int next = (k + 1) % k_count;
    triangles_.emplace_back(k, next, k_count + k);
    triangles_.emplace_back(next, k_count + next, k_count + k);
  }
}

CatenaryError BodyBuilder::Supports(const FormationState& state, double* support_m,
                                    double grow_m) const {
  std::array<Eigen::Vector2d, kMaxDirections> normals;  // stack scratch: no allocation
  return TurnedSupports(state, normals.data(), support_m, grow_m);
}

void BodyBuilder::TurnNormals(double theta_rad, Eigen::Vector2d* normals) const {
  const double cos_theta = std::cos(theta_rad), sin_theta = std::sin(theta_rad);
  for (int k = 0; k < params_.directions; ++k) {
    normals[k] = Turn(cos_theta, sin_theta, normals_[k]);
  }
}

CatenaryError BodyBuilder::TurnedSupports(const FormationState& state, Eigen::Vector2d* normals,
                                          double* support_m, double grow_m) const {
  PlaneRope rope;
  const CatenaryError error = SolvePlaneRope(state, rope_length_, &rope);
  if (error != CatenaryError::kOk) return error;
  const Catenary& curve = rope.curve;
  const double radius = params_.uav_radius_m;
  const double margin = params_.vertical_margin_m;
  const double span = curve.horizontal_span_m();
  const Eigen::Vector2d offset(params_.horizontal_offset_m, 0);
  const Eigen::Vector2d left_offset = rope.left_uw - offset;
  const Eigen::Vector2d right_offset = rope.right_uw + offset;
  const Eigen::Vector2d lowered(0, -margin);
  const Eigen::Vector2d vertical_lowest(0, curve.vertex_height_m() - margin);
  for (int k = 0; k < params_.directions; ++k) {
    const Eigen::Vector2d n = Turn(rope.cos_theta, rope.sin_theta, normals_[k]);
    normals[k] = n;
    double h = std::max(n.dot(rope.left_uw), n.dot(rope.right_uw)) + radius;
    h = std::max(h, std::max(n.dot(left_offset), n.dot(right_offset)));
    if (n.y() < 0) {
      // Facing down, the swept rope's support point is where its slope is −n_u/n_w.
      Eigen::Vector2d contact;
      if (curve.is_vertical()) {
        contact = vertical_lowest;
      } else {
        const Eigen::Vector2d tangency = curve.PointWithNormal(n.x(), n.y());
        const double u = tangency.x();
        if (u <= 0) {
          contact = rope.left_uw + lowered;
        } else if (u >= span) {
          contact = rope.right_uw + lowered;
        } else {
          contact = Eigen::Vector2d(u - 0.5 * span, tangency.y() - margin);
        }
      }
      h = std::max(h, n.dot(contact));
    }
    support_m[k] = h + grow_m;
  }
  return CatenaryError::kOk;
}

double BodyBuilder::SupportBound(const double* support_m, double grow_m,
                                 const Eigen::Vector2d& m_turned, int* cone) const {
  const int k_count = params_.directions;
  auto cross = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
    return p.x() * q.y() - p.y() * q.x();
  };
  int i = ((*cone % k_count) + k_count) % k_count;
  // The cone between n_i and n_(i+1) (less than π wide) holds m iff both crosses are ≥ 0. A
  // negative one says on which side m lies; the walk never turns back, so K steps suffice.
  for (int step = 0; step < k_count; ++step) {
    const int next = i + 1 == k_count ? 0 : i + 1;
    const double beta = cross(normals_[i], m_turned);
    const double alpha = cross(m_turned, normals_[next]);
    if (beta < 0) {
      i = i == 0 ? k_count - 1 : i - 1;
    } else if (alpha < 0) {
      i = next;
    } else {
      *cone = i;
      return (alpha * (support_m[i] + grow_m) + beta * (support_m[next] + grow_m)) / sin_step_;
    }
  }
  return std::numeric_limits<double>::infinity();  // unreachable for a finite m
}

CatenaryError BodyBuilder::Profile(const FormationState& state, Eigen::Vector2d* profile_uw,
                                   double grow_m) const {
  std::array<double, kMaxDirections> support;  // stack scratch: no allocation
  std::array<Eigen::Vector2d, kMaxDirections> normals;
  const CatenaryError error = TurnedSupports(state, normals.data(), support.data());
  if (error != CatenaryError::kOk) return error;
  ProfileFromSupports(normals.data(), support.data(), grow_m, profile_uw);
  return CatenaryError::kOk;
}

void BodyBuilder::ProfileFromSupports(const Eigen::Vector2d* normals, const double* support_m,
                                      double grow_m, Eigen::Vector2d* profile_uw) const {
  const int k_count = params_.directions;
  // Vertex k is where the support lines k and k + 1 meet.
  for (int k = 0; k < k_count; ++k) {
    const int next = k + 1 == k_count ? 0 : k + 1;
    const Eigen::Vector2d& m = normals[k];
    const Eigen::Vector2d& n = normals[next];
    const double h = support_m[k] + grow_m, h_next = support_m[next] + grow_m;
    profile_uw[k] =
        Eigen::Vector2d(h * n.y() - h_next * m.y(), h_next * m.x() - h * n.x()) / sin_step_;
  }
}

CatenaryError BodyBuilder::Vertices(const FormationState& state, Eigen::Vector3d* vertices_world,
                                    double grow_m) const {
  if (!state.allFinite()) return CatenaryError::kNonFinite;
  // Stack scratch, no allocation; the normals turned once for the supports and the profile.
  std::array<double, kMaxDirections> support;
  std::array<Eigen::Vector2d, kMaxDirections> normals;
  const CatenaryError error = TurnedSupports(state, normals.data(), support.data());
  if (error != CatenaryError::kOk) return error;
  VerticesFromTurned(state, normals.data(), support.data(), grow_m, vertices_world);
  return CatenaryError::kOk;
}

void BodyBuilder::VerticesFromSupports(const FormationState& state, const double* support_m,
                                       double grow_m, Eigen::Vector3d* vertices_world) const {
  std::array<Eigen::Vector2d, kMaxDirections> normals;  // stack scratch: no allocation
  TurnNormals(state[kTheta], normals.data());
  VerticesFromTurned(state, normals.data(), support_m, grow_m, vertices_world);
}

void BodyBuilder::VerticesFromTurned(const FormationState& state, const Eigen::Vector2d* normals,
                                     const double* support_m, double grow_m,
                                     Eigen::Vector3d* vertices_world) const {
  const int k_count = params_.directions;
  std::array<Eigen::Vector2d, kMaxDirections> profile;  // stack scratch: no allocation
  ProfileFromSupports(normals, support_m, grow_m, profile.data());
  const Eigen::Vector3d centre = state.head<3>();
  // cos(±0) = 1 and sin(±0) = ±0 exactly: the body frame (yaw 0, Scene's checks) skips them.
  const double yaw = state[kYaw];
  const double cos_yaw = yaw == 0 ? 1.0 : std::cos(yaw);
  const double sin_yaw = yaw == 0 ? yaw : std::sin(yaw);
  const Eigen::Vector3d e_u(cos_yaw, sin_yaw, 0);
  const Eigen::Vector3d across = (half_thickness_ + grow_m) * Eigen::Vector3d(-sin_yaw, cos_yaw, 0);
  for (int k = 0; k < k_count; ++k) {
    const Eigen::Vector3d in_plane =
        centre + profile[k].x() * e_u + Eigen::Vector3d(0, 0, profile[k].y());
    vertices_world[k] = in_plane + across;
    vertices_world[k_count + k] = in_plane - across;
  }
}

BodyMesh BodyBuilder::Mesh(const FormationState& state) const {
  BodyMesh mesh;
  mesh.vertices_world.resize(vertex_count());
  const CatenaryError error = Vertices(state, mesh.vertices_world.data());
  if (error != CatenaryError::kOk) {
    throw std::invalid_argument(std::string("body: no rope for this state: ") + ToString(error));
  }
  mesh.triangles = triangles_;
  return mesh;
}

SeedVProfile BodyBuilder::SeedV(const FormationState& state) const {
  PlaneRope rope;
  const CatenaryError error = SolvePlaneRope(state, rope_length_, &rope);
  if (error != CatenaryError::kOk) {
    throw std::invalid_argument(std::string("body: no rope for this state: ") + ToString(error));
  }
  const Catenary& curve = rope.curve;
  if (curve.is_vertical()) {
    throw std::invalid_argument("body: the seed's V is undefined for vertically aligned UAVs");
  }
  const double span = curve.horizontal_span_m();
  const double shift = 0.5 * span;  // catenary coordinate = u + dh/2
  SeedVProfile v;
  v.inner_left = rope.left_uw;
  v.inner_right = rope.right_uw;
  v.left = rope.left_uw - Eigen::Vector2d(params_.horizontal_offset_m, 0);
  v.right = rope.right_uw + Eigen::Vector2d(params_.horizontal_offset_m, 0);
  const Eigen::Vector3d lowest = curve.LowestPoint();
  v.lower = Eigen::Vector2d(lowest.x(), lowest.z());

  // Tangency from an outer point P: z(t) − P_w − z'(t)(t − P_u) = 0, monotone in t on [0, dh].
  auto tangent_from = [&](const Eigen::Vector2d& p) {
    const double pu = p.x() + shift;
    auto residual = [&](double t, double* f, double* df) {
      const double slope = curve.SlopeAt(t);
      const double curvature = std::sqrt(1 + slope * slope) / curve.a();
      *f = curve.HeightAt(t) - p.y() - slope * (t - pu);
      *df = -curvature * (t - pu);
    };
    double f0, f1, df;
    residual(0, &f0, &df);
    residual(span, &f1, &df);
    double t;
    if ((f0 < 0) == (f1 < 0)) {
      t = std::abs(f0) < std::abs(f1) ? 0 : span;  // no interior tangency: touch at a mount
    } else {
      t = BracketedNewton(residual, 0, span);
    }
    return Eigen::Vector2d(t - shift, curve.HeightAt(t));
  };
  v.tangent_left = tangent_from(v.left);
  v.tangent_right = tangent_from(v.right);
  // Lines left→tangent_left and right→tangent_right meet at P_intersect.
  const Eigen::Vector2d dl = v.tangent_left - v.left;
  const Eigen::Vector2d dr = v.tangent_right - v.right;
  const double denom = dl.x() * dr.y() - dl.y() * dr.x();
  if (std::abs(denom) < 1e-15) {
    v.intersect = 0.5 * (v.tangent_left + v.tangent_right);
  } else {
    const Eigen::Vector2d w = v.right - v.left;
    const double s = (w.x() * dr.y() - w.y() * dr.x()) / denom;
    v.intersect = v.left + s * dl;
  }
  v.area_m2 = std::abs(PolygonArea({v.left, v.inner_left, v.inner_right, v.right, v.intersect}));
  return v;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

}  // namespace tetherplan
