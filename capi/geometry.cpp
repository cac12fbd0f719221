// C entry points for the rope, the formation state and the V body.

#include "capi/firewall.h"
#include "core/geometry/body.h"
#include "core/geometry/catenary.h"
#include "core/geometry/formation.h"
#include "core/util/validation.h"

#include <Eigen/Core>

#include <algorithm>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;
using tetherplan::capi::RequireVersion;

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
constexpr size_t kMaxRopePoints = 10000000;  // tp_rope_points' documented bound

Eigen::Vector3d ToVector(const double* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

void Write(const Eigen::Vector3d& v, double* out) { std::copy(v.data(), v.data() + 3, out); }

int StatusOf(tetherplan::CatenaryError error) {
  switch (error) {
    case tetherplan::CatenaryError::kOk:
      return TP_OK;
    case tetherplan::CatenaryError::kTaut:
      return TP_ERR_TAUT_ROPE;
    default:
      return TP_ERR_INVALID_ARGUMENT;
  }
}

tetherplan::Catenary SolveRope(const double* p1, const double* p2, double length) {
  RequireNonNull(p1, "p1");
  RequireNonNull(p2, "p2");
  RequireFinite(p1, 3, "p1");
  RequireFinite(p2, 3, "p2");
  if (!std::isfinite(length) || !(length > 0)) {
    throw Error(TP_ERR_INVALID_ARGUMENT,
                "rope length must be finite and > 0, got " + std::to_string(length));
  }
  tetherplan::Catenary rope;
  const tetherplan::CatenaryError error =
      tetherplan::Catenary::Solve(ToVector(p1), ToVector(p2), length, &rope);
  if (error != tetherplan::CatenaryError::kOk) {
    throw Error(StatusOf(error), std::string(tetherplan::ToString(error)) + " (|p1 - p2| = " +
                                     std::to_string((ToVector(p2) - ToVector(p1)).norm()) +
                                     " m, length = " + std::to_string(length) + " m)");
  }
  return rope;
}

tetherplan::FormationState ToState(const double* state) {
  RequireNonNull(state, "state");
  RequireFinite(state, 6, "state");
  return Eigen::Map<const tetherplan::FormationState>(state);
}

tetherplan::BodyParams ToBodyParams(const tp_body_options* opts) {
  tetherplan::BodyParams params;
  if (opts == nullptr) return params;
  RequireVersion(opts->version, TP_BODY_OPTIONS_VERSION, "tp_body_options");
  params.uav_radius_m = opts->uav_radius;
  params.horizontal_offset_m = opts->horizontal_offset;
  params.thickness_m = opts->thickness;
  params.vertical_margin_m = opts->vertical_margin;
  params.directions = opts->directions;
  return params;
}

}  // namespace

extern "C" {

TP_API const char* tp_version(void) { return TETHERPLAN_VERSION_STRING; }

TP_API int tp_version_number(void) { return TP_VERSION_NUMBER; }

TP_API const char* tp_status_string(int status) {
  switch (status) {
    case TP_OK:
      return "ok";
    case TP_ERR_NULL_POINTER:
      return "null pointer";
    case TP_ERR_INVALID_ARGUMENT:
      return "invalid argument";
    case TP_ERR_TAUT_ROPE:
      return "taut rope";
    case TP_ERR_BUFFER_TOO_SMALL:
      return "buffer too small";
    case TP_ERR_VERSION:
      return "unsupported options version";
    case TP_ERR_IO:
      return "i/o error";
    case TP_ERR_PARSE:
      return "parse error";
    case TP_ERR_CANCELLED:
      return "cancelled";
    case TP_ERR_INTERNAL:
      return "internal error";
    default:
      return "unknown status";
  }
}

TP_API int tp_catenary_solve(const double p1[3], const double p2[3], double length,
                             tp_catenary* out) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    const tetherplan::Catenary rope = SolveRope(p1, p2, length);
    tp_catenary result;
    result.a = rope.a();
    result.b = rope.b();
    result.c = rope.c();
    result.horizontal_span = rope.horizontal_span_m();
    Write(rope.horizontal_direction(), result.direction);
    Write(rope.LowestPoint(), result.lowest_point);
    result.sag = rope.Sag();
    result.vertical = rope.is_vertical() ? 1 : 0;
    *out = result;
    return TP_OK;
  });
}

TP_API int tp_rope_points(const double p1[3], const double p2[3], double length, size_t n,
                          double* out_xyz, size_t capacity, size_t* required) {
  return Guard(__func__, [&] {
    // Two rules, not one range: bindings match "n must be >= 2".
    const tetherplan::Validation v("");
    v.Require(n >= 2, "n", ">= 2", static_cast<double>(n));
    v.Require(n <= kMaxRopePoints, "n", "<= " + std::to_string(kMaxRopePoints),
              static_cast<double>(n));
    const tetherplan::Catenary rope = SolveRope(p1, p2, length);
    RequireCapacity(n, capacity, required, "out_xyz");
    RequireNonNull(out_xyz, "out_xyz");
    for (size_t i = 0; i < n; ++i) {
      const double s = (i + 1 == n) ? length : length * static_cast<double>(i) / (n - 1);
      Write(rope.PointAtArcLength(s), out_xyz + 3 * i);
    }
    return TP_OK;
  });
}

TP_API int tp_formation_compose(const double p1[3], const double p2[3], double out_state[6]) {
  return Guard(__func__, [&] {
    RequireNonNull(p1, "p1");
    RequireNonNull(p2, "p2");
    RequireNonNull(out_state, "out_state");
    RequireFinite(p1, 3, "p1");
    RequireFinite(p2, 3, "p2");
    const tetherplan::FormationState state = tetherplan::Compose(ToVector(p1), ToVector(p2));
    std::copy(state.data(), state.data() + 6, out_state);
    return TP_OK;
  });
}

TP_API int tp_formation_decompose(const double state[6], double out_p1[3], double out_p2[3]) {
  return Guard(__func__, [&] {
    RequireNonNull(out_p1, "out_p1");
    RequireNonNull(out_p2, "out_p2");
    const tetherplan::FormationState s = ToState(state);
    // Decompose would mirror a negative d and wrap a theta beyond the poles: no such formation.
    const tetherplan::Validation v("");
    v.Positive(s[tetherplan::kDistance], "state[4] (d)");
    v.InRange(s[tetherplan::kTheta], -kHalfPi, kHalfPi, "state[5] (theta)");
    const tetherplan::UavPositions uavs = tetherplan::Decompose(s);
    Write(uavs.p1_world, out_p1);
    Write(uavs.p2_world, out_p2);
    return TP_OK;
  });
}

TP_API int tp_formation_check_limits(const tp_formation_limits* limits, double rope_length,
                                     const double state[6], int* out_rule) {
  return Guard(__func__, [&] {
    RequireNonNull(limits, "limits");
    RequireNonNull(state, "state");
    RequireNonNull(out_rule, "out_rule");
    const tetherplan::FormationLimits core_limits{limits->distance_min, limits->distance_max,
                                                  limits->theta_min, limits->theta_max};
    tetherplan::ValidateLimits(
        core_limits, rope_length,
        tetherplan::Validation("").Renamed({{"distance_min_m", "limits->distance_min"},
                                            {"distance_max_m", "limits->distance_max"},
                                            {"theta_min_rad", "limits->theta_min"},
                                            {"theta_max_rad", "limits->theta_max"},
                                            {"rope_length_m", "rope_length"}}));
    *out_rule = static_cast<int>(
        tetherplan::CheckLimits(core_limits, Eigen::Map<const tetherplan::FormationState>(state)));
    return TP_OK;
  });
}

TP_API int tp_body_options_init(tp_body_options* opts, unsigned int version) {
  return Guard(__func__, [&] {
    RequireNonNull(opts, "opts");
    RequireVersion(version, TP_BODY_OPTIONS_VERSION, "tp_body_options");
    const tetherplan::BodyParams defaults;
    opts->version = version;
    opts->uav_radius = defaults.uav_radius_m;
    opts->horizontal_offset = defaults.horizontal_offset_m;
    opts->thickness = defaults.thickness_m;
    opts->vertical_margin = defaults.vertical_margin_m;
    opts->directions = defaults.directions;
    return TP_OK;
  });
}

TP_API int tp_body_mesh(const double state[6], double rope_length, const tp_body_options* opts,
                        double* vertices_xyz, size_t vertex_capacity, size_t* vertex_count,
                        int32_t* triangles, size_t triangle_capacity, size_t* triangle_count) {
  return Guard(__func__, [&] {
    const tetherplan::FormationState s = ToState(state);
    const tetherplan::BodyBuilder builder(ToBodyParams(opts), rope_length);
    const size_t vertices_needed = static_cast<size_t>(builder.vertex_count());
    const size_t triangles_needed = static_cast<size_t>(builder.triangle_count());
    if (vertex_count != nullptr) *vertex_count = vertices_needed;
    RequireCapacity(triangles_needed, triangle_capacity, triangle_count, "triangles");
    RequireCapacity(vertices_needed, vertex_capacity, vertex_count, "vertices_xyz");
    RequireNonNull(vertices_xyz, "vertices_xyz");
    RequireNonNull(triangles, "triangles");
    std::vector<Eigen::Vector3d> vertices(vertices_needed);
    const tetherplan::CatenaryError error = builder.Vertices(s, vertices.data());
    if (error != tetherplan::CatenaryError::kOk) {
      throw Error(StatusOf(error), std::string("no rope for this state: ") +
                                       tetherplan::ToString(error) +
                                       " (d = " + std::to_string(s[tetherplan::kDistance]) +
                                       " m, rope length = " + std::to_string(rope_length) + " m)");
    }
    for (size_t i = 0; i < vertices_needed; ++i) Write(vertices[i], vertices_xyz + 3 * i);
    for (size_t t = 0; t < triangles_needed; ++t) {
      for (int j = 0; j < 3; ++j) triangles[3 * t + j] = builder.triangles()[t][j];
    }
    return TP_OK;
  });
}

}  // extern "C"
