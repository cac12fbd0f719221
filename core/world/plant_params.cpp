#include "core/world/plant_params.h"

namespace tetherplan {

bool PlantParams::is_nominal() const {
  return drag_scale == 1.0 && attitude_time_constant_scale == 1.0 && attitude_gain_scale == 1.0 &&
         thrust_lag_s == 0.0 && command_delay_s == 0.0;
}

void ValidatePlantParams(const PlantParams& p, const Validation& v) {
  v.InRange(p.drag_scale, 0.0, PlantParams::kMaxScale, "drag_scale");
  v.InRange(p.attitude_time_constant_scale, PlantParams::kMinScale, PlantParams::kMaxScale,
            "attitude_time_constant_scale");
  v.InRange(p.attitude_gain_scale, PlantParams::kMinScale, PlantParams::kMaxScale,
            "attitude_gain_scale");
  v.InRange(p.thrust_lag_s, 0.0, PlantParams::kMaxLagS, "thrust_lag_s");
  v.InRange(p.command_delay_s, 0.0, PlantParams::kMaxLagS, "command_delay_s");
}

}  // namespace tetherplan
