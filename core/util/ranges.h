#pragma once
// The physical ranges of the numbers tetherplan accepts, in one place: every validation that
// bounds a length, coordinate, duration, speed or acceleration quotes these. Finite, physically
// meaningful bounds keep every derived quantity finite (a 1e300 m rope would make bodies and
// distances overflow to inf and states look valid).

namespace tetherplan::range {

/// Lengths and radii (m): rope, UAV radius, body thickness, formation distances.
inline constexpr double kMinLengthM = 1e-6;
inline constexpr double kMaxLengthM = 1e4;
/// |coordinate| (m) of anything in the world frame: bounds, obstacle vertices, waypoints.
inline constexpr double kMaxCoordinateM = 1e4;
/// Durations (s): time limits, trajectory segments, simulated time.
inline constexpr double kMaxDurationS = 1e5;
/// UAV speed (m/s) and acceleration (m/s²) limits.
inline constexpr double kMinSpeedMps = 1e-3;
inline constexpr double kMaxSpeedMps = 1e3;
inline constexpr double kMinAccelerationMps2 = 1e-3;
inline constexpr double kMaxAccelerationMps2 = 1e4;
/// Masses (kg) of a UAV and linear densities (kg/m) of a rope.
inline constexpr double kMinMassKg = 1e-4;
inline constexpr double kMaxMassKg = 1e3;
inline constexpr double kMaxLinearDensityKgPerM = 1e2;

}  // namespace tetherplan::range
