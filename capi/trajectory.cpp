// C entry points for trajectories: minimum snap, synchronized pairs, evaluation, pieces.

#include "core/execution/trajectory.h"
#include "capi/firewall.h"
#include "capi/handles.h"
#include "capi/points.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::Points;
using tetherplan::capi::PolynomialOf;
using tetherplan::capi::RequireCapacity;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;

extern "C" {

TP_API int tp_trajectory_create(tp_trajectory** out, const double* waypoints, size_t n,
                                const double* durations) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    if (n < 2)
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "at least 2 waypoints are needed, got " + std::to_string(n));
    const std::vector<Eigen::Vector3d> points = Points(waypoints, n, "waypoints");
    RequireNonNull(durations, "durations");
    const std::vector<double> times(durations, durations + n - 1);
    *out = new tp_trajectory{tetherplan::MinimumSnap(points, times)};
    return TP_OK;
  });
}

TP_API void tp_trajectory_free(tp_trajectory* trajectory) { delete trajectory; }

TP_API int tp_trajectory_duration(const tp_trajectory* trajectory, double* out_duration) {
  return Guard(__func__, [&] {
    const auto& polynomial = PolynomialOf(trajectory, "trajectory");
    RequireNonNull(out_duration, "out_duration");
    *out_duration = polynomial.duration_s();
    return TP_OK;
  });
}

TP_API int tp_trajectory_evaluate(const tp_trajectory* trajectory, const double* times, size_t n,
                                  int derivative, double* out) {
  return Guard(__func__, [&] {
    const auto& polynomial = PolynomialOf(trajectory, "trajectory");
    RequireNonNull(times, "times");
    RequireNonNull(out, "out");
    RequireFinite(times, n, "times");
    if (derivative < 0 || derivative > tetherplan::PiecewisePolynomial::kDegree) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "derivative must be within 0..7, got " + std::to_string(derivative));
    }
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d value = polynomial.Evaluate(times[i], derivative);
      std::copy(value.data(), value.data() + 3, out + 3 * i);
    }
    return TP_OK;
  });
}

TP_API int tp_trajectory_durations(const tp_trajectory* trajectory, double* out, size_t capacity,
                                   size_t* count) {
  return Guard(__func__, [&] {
    const auto& durations = PolynomialOf(trajectory, "trajectory").durations_s();
    RequireCapacity(durations.size(), capacity, count, "out");
    RequireNonNull(out, "out");
    std::copy(durations.begin(), durations.end(), out);
    return TP_OK;
  });
}

TP_API int tp_trajectory_pieces(const tp_trajectory* trajectory, double* out, size_t capacity,
                                size_t* count) {
  return Guard(__func__, [&] {
    const auto& polynomial = PolynomialOf(trajectory, "trajectory");
    const auto& durations = polynomial.durations_s();
    RequireCapacity(durations.size(), capacity, count, "out");
    RequireNonNull(out, "out");
    constexpr int kOrder = tetherplan::PiecewisePolynomial::kDegree + 1;
    static_assert(1 + 3 * kOrder == TP_TRAJECTORY_PIECE_COLUMNS, "piece row layout");
    for (size_t k = 0; k < durations.size(); ++k) {
      double* row = out + k * TP_TRAJECTORY_PIECE_COLUMNS;
      row[0] = durations[k];
      const auto& c = polynomial.coefficients(static_cast<int>(k));  // c(i, axis): τ^i
      for (int axis = 0; axis < 3; ++axis) {
        for (int i = 0; i < kOrder; ++i) row[1 + axis * kOrder + i] = c(i, axis);
      }
    }
    return TP_OK;
  });
}

TP_API int tp_trajectory_pair_create(tp_trajectory** out_uav1, tp_trajectory** out_uav2,
                                     const double* waypoints1, const double* waypoints2, size_t n,
                                     double v_max, double a_max) {
  return Guard(__func__, [&] {
    if (out_uav1 != nullptr) *out_uav1 = nullptr;
    if (out_uav2 != nullptr) *out_uav2 = nullptr;
    RequireNonNull(out_uav1, "out_uav1");
    RequireNonNull(out_uav2, "out_uav2");
    if (n < 2)
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "at least 2 waypoints are needed, got " + std::to_string(n));
    const tetherplan::SynchronizedTrajectories pair = tetherplan::PlanSynchronized(
        {Points(waypoints1, n, "waypoints1"), Points(waypoints2, n, "waypoints2")},
        tetherplan::TrajectoryLimits{v_max, a_max});
    auto first = std::make_unique<tp_trajectory>(tp_trajectory{pair.uav[0]});
    auto second = std::make_unique<tp_trajectory>(tp_trajectory{pair.uav[1]});
    *out_uav1 = first.release();
    *out_uav2 = second.release();
    return TP_OK;
  });
}

}  // extern "C"
