// C entry points for synchronized execution: the follower's time recovery.

#include "core/execution/sync.h"
#include "capi/firewall.h"
#include "capi/handles.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

using tetherplan::capi::Error;
using tetherplan::capi::Guard;
using tetherplan::capi::PolynomialOf;
using tetherplan::capi::RequireFinite;
using tetherplan::capi::RequireNonNull;

struct tp_sync {
  // The follower keeps references into the trajectories; the handle owns copies of them.
  std::unique_ptr<tetherplan::PiecewisePolynomial> leader, follower;
  std::unique_ptr<tetherplan::SyncFollower> sync;
};

extern "C" {

TP_API int tp_sync_create(tp_sync** out, const tp_trajectory* leader, const tp_trajectory* follower,
                          double tolerance) {
  return Guard(__func__, [&] {
    RequireNonNull(out, "out");
    *out = nullptr;
    auto handle = std::make_unique<tp_sync>();
    handle->leader =
        std::make_unique<tetherplan::PiecewisePolynomial>(PolynomialOf(leader, "leader"));
    handle->follower =
        std::make_unique<tetherplan::PiecewisePolynomial>(PolynomialOf(follower, "follower"));
    if (!std::isfinite(tolerance) || !(tolerance > 0)) {
      throw Error(TP_ERR_INVALID_ARGUMENT,
                  "tolerance must be finite and > 0, got " + std::to_string(tolerance));
    }
    handle->sync =
        std::make_unique<tetherplan::SyncFollower>(*handle->leader, *handle->follower, tolerance);
    *out = handle.release();
    return TP_OK;
  });
}

TP_API void tp_sync_free(tp_sync* sync) { delete sync; }

TP_API int tp_sync_lookup(tp_sync* sync, const double leader_waypoint[3], double* out_time,
                          double out_command[3], int* out_exact) {
  return Guard(__func__, [&] {
    RequireNonNull(sync, "sync");
    RequireNonNull(leader_waypoint, "leader_waypoint");
    RequireNonNull(out_time, "out_time");
    RequireNonNull(out_command, "out_command");
    RequireFinite(leader_waypoint, 3, "leader_waypoint");
    const tetherplan::SyncFollower::Result result = sync->sync->Lookup(
        Eigen::Vector3d(leader_waypoint[0], leader_waypoint[1], leader_waypoint[2]));
    *out_time = result.t_s;
    std::copy(result.command.data(), result.command.data() + 3, out_command);
    if (out_exact != nullptr) *out_exact = result.exact ? 1 : 0;
    return TP_OK;
  });
}

}  // extern "C"
