#pragma once
// Closed-loop simulation of the two tethered UAVs: one MPC per UAV on the quadrotor model,
// leader/follower synchronisation, disturbances, and an execution monitor on the real states.

#include "core/execution/flown_rope.h"
#include "core/execution/mpc.h"
#include "core/execution/plant.h"
#include "core/execution/quadrotor.h"
#include "core/execution/rope_dynamics.h"
#include "core/execution/rope_monitor.h"
#include "core/execution/trajectory.h"
#include "core/geometry/formation.h"
#include "core/util/cancel_token.h"
#include "core/util/ranges.h"
#include "core/world/scene.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <ostream>
#include <vector>

namespace tetherplan {

/// The MPC settings Simulate uses by default: the MpcOptions defaults (N = 40, dt = 0.05 s,
/// weights unchanged: they track the shipped scenarios' 1 m/s flights to < 1 cm RMS) with
/// looser stopping tolerances ftol_rel = 1e-5 (NLopt algorithms only), xtol_rel = 1e-4 (the
/// Gauss–Newton default stops when its step moves no input by more than 1e-4 of its range);
/// the separation band is set per scene (see SimOptions::separation_from_scene).
MpcOptions DefaultSimMpcOptions();

/// Which UAV Simulate flies.
enum class PlantModel {
  kNominal,   ///< the MPC's own `model` (RK4 of the same equations, same parameters)
  kScenario,  ///< the scene's Scenario::plant (its defaults: PlantParams{}), a different UAV
};

/// "nominal" / "scenario".
const char* ToString(PlantModel model);

/// Settings of Simulate. Rates must be integer fractions of physics_rate_hz.
struct SimOptions {
  /// Upper bounds of the fields below: past them a run would not end in useful time (rates,
  /// durations) or the physics would leave double range (disturbances).
  static constexpr double kMaxRate_hz = 1e5;
  static constexpr double kMaxDuration_s = range::kMaxDurationS;
  static constexpr double kMaxPositionNoise_m = 10.0;
  static constexpr double kMaxAcceleration_mps2 = 1e3;
  static constexpr double kMaxSeparationMargin_m = 10.0;
  static constexpr double kMaxCertifiedMargin_m = 1.0;

  /// RK4 integration rate of both UAVs (Hz), in (0, kMaxRate_hz].
  double physics_rate_hz = 500;
  /// MPC solve rate (Hz), in (0, kMaxRate_hz]; must equal 1 / mpc.step_s (the MPC's warm start
  /// and the reference sampling assume it).
  double control_rate_hz = 20;
  /// UAV1 publishes its set-point wp1 = tr1(t1) at t1 = i·publish_period_s (s, in
  /// (0, kMaxDuration_s]); UAV2 recovers the time by SyncFollower::Lookup and advances it by the
  /// time since publication.
  double publish_period_s = 0.05;
  /// When true UAV1 sends its trajectory time with each set-point (LeaderMessage::stamp_s),
  /// which UAV2 uses where the set-point is ambiguous (see SyncFollower); default false: the
  /// seed's set-point alone, UAV2 then resolves ambiguities by its expected time.
  bool publish_stamp = false;
  /// Rows of the log and monitor samples (Hz), in (0, kMaxRate_hz].
  double log_rate_hz = 100;
  /// Standard deviation (m) of the white Gaussian noise on each measured position coordinate
  /// fed to the MPC (the true state drives the physics and the monitor), in
  /// [0, kMaxPositionNoise_m].
  double position_noise_m = 0;
  /// Constant acceleration disturbance on both UAVs (m/s², world frame), e.g. wind drag; each
  /// |component| <= kMaxAcceleration_mps2.
  Eigen::Vector3d wind_mps2 = Eigen::Vector3d::Zero();
  /// Standard deviation (m/s², per axis) of a random gust acceleration, independent per UAV:
  /// an Ornstein–Uhlenbeck process with time constant gust_time_constant_s; in
  /// [0, kMaxAcceleration_mps2].
  double wind_gust_mps2 = 0;
  double gust_time_constant_s = 1.0;  ///< in (0, kMaxDuration_s].
  /// Time (s, in [0, kMaxDuration_s]) from an MPC solve to the application of its input
  /// (rounded to physics steps).
  double command_delay_s = 0;
  std::uint32_t seed = 1;  ///< Seeds the per-run noise and gust generator.
  /// Simulated time after the trajectories end, holding the final set-points (s), in
  /// [0, kMaxDuration_s].
  double hover_after_s = 1.0;
  /// When true (default) the MPC separation band becomes
  /// [distance_min − separation_margin_m, rope_length − separation_margin_m] of the scene,
  /// replacing mpc.separation_min_m / separation_max_m; the other UAV's reference positions
  /// are always fed to the MPC.
  bool separation_from_scene = true;
  double separation_margin_m = 0.05;  ///< in [0, kMaxSeparationMargin_m].
  /// When true (default) the MPC references carry the roll and pitch of the trajectory's
  /// acceleration (differential flatness of the model, drag included); else zero attitude.
  bool attitude_feedforward = true;
  /// Offset-free control (default on): each UAV estimates the unmodelled acceleration ŵ from
  /// the velocity innovation of a model predictor between solves (ŵ += gain·Δv / control
  /// period) and applies the MPC's input with ŵ cancelled at the force level; the MPC is given
  /// the attitude without the compensation's share, so it keeps seeing its nominal model.
  /// Without disturbances the estimate stays exactly zero.
  bool disturbance_observer = true;
  double observer_gain = 0.5;        ///< in (0, 1]
  double observer_limit_mps2 = 3.0;  ///< |ŵ| bound (m/s²), in (0, kMaxAcceleration_mps2]
  /// When true (default) every logged sample also gets Scene::Clearance (fcl::distance).
  bool monitor_clearance = true;
  MpcOptions mpc = DefaultSimMpcOptions();
  QuadrotorModel model;
  /// The rope and the UAV that are flown. The defaults (static rope, nominal plant) reproduce
  /// the flights recorded before the dynamic rope existed, bit for bit; kDynamic rope pulls on
  /// each UAV with RopeDynamics' mount force / Scenario::uav_mass_kg, and the MPC (which keeps
  /// `model`) sees it as a disturbance that the observer compensates.
  RopeModel rope_model = RopeModel::kStatic;
  RopeOptions rope;  ///< nodes, radius, drag and solver of the rope (both models' monitor)
  PlantModel plant_model = PlantModel::kNominal;
  /// When true (default) every logged sample also gets the RopeMonitor: rope and UAV clearance
  /// (FCL capsules and spheres), deviation from the static catenary, and distance outside the
  /// certified body.
  bool monitor_rope = true;
  /// The rope monitor's clearances are exact at or below this (m, in [0, +inf]) and lower
  /// bounds above it, which saves their FCL queries while the rope is far from the obstacles
  /// (RopeMonitor); +inf queries every sample.
  double rope_clearance_exact_below_m = RopeMonitor::kDefaultExactBelow_m;
  /// The margin (m, in [0, kMaxCertifiedMargin_m]) by which the trajectories' body was grown
  /// when they were certified: the rope monitor measures against that body. FlyPath and
  /// PlanAndFly set it to their tracking margin.
  double certified_margin_m = 0;
};

/// The documented default disturbance: wind (0.3, 0, 0) m/s² plus 0.2 m/s² gusts (1 s time
/// constant) and 5 mm position noise; everything else as SimOptions defaults.
SimOptions DefaultDisturbance();

/// Throws std::invalid_argument naming the first bad field.
void ValidateSimOptions(const SimOptions& options);

/// One logged sample. Positions in m, angles in rad, times in s.
struct SimRow {
  double t_s = 0;
  Eigen::Vector3d p1, p2;            ///< actual positions
  Eigen::Vector3d r1, r2;            ///< planned positions tr1(t), tr2(t) on the true time line
  double yaw = 0, d = 0, theta = 0;  ///< Compose(p1, p2)
  double yaw_ref = 0, d_ref = 0, theta_ref = 0;  ///< Compose(r1, r2)
  double sync_error_s = 0;                       ///< UAV2's recovered time minus the true time
  double mpc_ms1 = 0, mpc_ms2 = 0;               ///< last solve time of each MPC (ms)
  double clearance_m = 0;  ///< Scene::Clearance of the actual formation (NaN if not built)
  StateRule rule = StateRule::kValid;  ///< Scene::Check of the actual formation
  bool taut = false;                   ///< |p1 − p2| >= rope length
  double rope_low_z = 0;               ///< height of the rope's lowest point (NaN when taut)
  /// The rope monitor's sample (zeros unless SimOptions::monitor_rope) and the rope's nodes
  /// (world, m; node 0 at UAV1, the last at UAV2; empty unless monitor_rope).
  RopeSample rope;
  std::vector<Eigen::Vector3d> rope_nodes_world;
};

struct SimSummary {
  double flight_time_s = 0;     ///< trajectory duration
  double simulated_time_s = 0;  ///< flight plus hover_after_s
  int samples = 0;              ///< logged (monitored) samples
  /// |p_i − tr_i(t)| over the logged samples, per UAV (index 0: UAV1) and over both.
  std::array<double, 2> position_error_max_m{{0, 0}};
  std::array<double, 2> position_error_rms_m{{0, 0}};
  double position_error_max_overall_m = 0;
  double position_error_rms_overall_m = 0;
  double yaw_error_max_rad = 0;  ///< max |wrap(yaw − yaw_ref)|
  double distance_error_max_m = 0;
  double theta_error_max_rad = 0;
  int collisions = 0;               ///< samples with kCollision or kInsideObstacle
  int taut_samples = 0;             ///< samples with |p1 − p2| >= rope length
  int rule_violations = 0;          ///< samples breaking another rule (bounds, d or θ limits)
  double min_clearance_m = 0;       ///< min Clearance over the samples (+inf without obstacles)
  int mpc_solves = 0;               ///< both UAVs
  int mpc_failures = 0;             ///< solves with a negative nlopt_result
  double mpc_evaluations_mean = 0;  ///< cost+gradient evaluations per solve
  double mpc_ms_median = 0, mpc_ms_p99 = 0, mpc_ms_max = 0;
  double sync_error_max_s = 0;   ///< max |recovered − true time| at publication
  double sync_error_mean_s = 0;  ///< mean |recovered − true time| at publication
  int sync_lookups = 0;
  int sync_inexact = 0;            ///< lookups that fell back to the closest point
  int sync_ambiguous = 0;          ///< lookups whose set-point was ambiguous (see SyncFollower)
  int sync_by_expected = 0;        ///< ambiguous lookups answered by the expected time
  int sync_by_stamp = 0;           ///< ambiguous lookups answered by UAV1's stamp
  double sync_lookup_us_mean = 0;  ///< wall-clock cost of one lookup (µs)
  double wall_time_s = 0;
  double real_time_factor = 0;  ///< simulated_time_s / wall_time_s
  /// The rope monitor's worst values (defaults unless SimOptions::monitor_rope).
  RopeSummary rope;
};

struct SimResult {
  std::vector<SimRow> rows;
  SimSummary summary;
};

/// Flies trajectories.uav[0] (UAV1, the leader) and uav[1] (UAV2, the follower) in closed loop:
/// RK4 at physics rate on `options.model` plus disturbances; at control rate each UAV's Mpc
/// solves from its (noisy) measured state against its trajectory sampled every mpc.step_s over
/// the horizon (positions, velocities and feed-forward attitude) — UAV1 at the true time, UAV2
/// at the time recovered from UAV1's latest published set-point — with the other UAV's
/// reference positions for the separation term; inputs are held between solves and applied
/// after command_delay_s. The rope hangs as the catenary between the actual positions. The
/// execution monitor checks every logged sample with Scene::Check, the taut-rope rule and
/// Scene::Clearance. `progress`, if set, is called with the completed fraction in [0, 1].
/// Thread-safe: no shared state; noise is drawn from a generator seeded by options.seed.
/// `cancel` (may be null) is polled once per control step.
/// @throws std::invalid_argument for invalid options or anything but 2 trajectories, or
///         trajectories that start with the UAVs at one point; Cancelled once `cancel` is
///         requested.
SimResult Simulate(const Scene& scene, const SynchronizedTrajectories& trajectories,
                   const SimOptions& options = {},
                   const std::function<void(double fraction)>& progress = {},
                   const CancelToken* cancel = nullptr);

/// Writes the rows as CSV with the header SimCsvHeader(): SimLogHeader()'s columns
/// t,x1,y1,z1,x2,y2,z2,rx1,ry1,rz1,rx2,ry2,rz2,yaw,d,theta,yaw_ref,d_ref,theta_ref,
/// sync_error_s,mpc_ms1,mpc_ms2,clearance,rule,taut,rope_low_z
/// (rule: the StateRule number, 0 = valid; taut: 0/1; non-finite values as inf / nan), then
/// the rope monitor's RopeLogHeader() columns
/// rope_clearance_m,rope_deviation_m,rope_outside_body_m,tension1_n,tension2_n.
void WriteSimCsv(const SimResult& result, std::ostream& out);

/// The CSV header line written by WriteSimCsv (without the newline).
const char* SimCsvHeader();

/// The columns of a row without the rope monitor's (the C ABI's stable tp_flight_log).
const char* SimLogHeader();

}  // namespace tetherplan
