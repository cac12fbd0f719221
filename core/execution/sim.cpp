#include "core/execution/sim.h"

#include "core/execution/rope_log.h"

#include "core/execution/sync.h"
#include "core/geometry/catenary.h"
#include "core/util/validation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace tetherplan {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kWholeFraction[] = "a whole fraction of physics_rate_hz";
constexpr char kWholeMultiple[] = "a whole multiple of the physics step 1/physics_rate_hz";

// period_s / dt_s as a whole number of physics steps (>= 1); fails naming `field` (whose value
// is `value`) otherwise.
long StepsOf(double period_s, double dt_s, std::string_view field, std::string_view rule,
             double value) {
  const double ratio = period_s / dt_s;
  const long steps = std::lround(ratio);
  const bool whole = steps >= 1 && !(std::abs(ratio - steps) > 1e-6 * std::max(1.0, ratio));
  Validation("SimOptions::").Require(whole, field, rule, value);
  return steps;
}

// The loop's periods in physics steps.
struct Schedule {
  double dt_s = 0;
  long control_steps = 0, publish_steps = 0, log_steps = 0, delay_steps = 0, total_steps = 0;
  double flight_time_s = 0;
};

// The control, publish and log periods as whole numbers of physics steps of schedule->dt_s.
void SetPeriodSteps(const SimOptions& o, Schedule* s) {
  s->control_steps = StepsOf(1.0 / o.control_rate_hz, s->dt_s, "control_rate_hz", kWholeFraction,
                             o.control_rate_hz);
  s->publish_steps =
      StepsOf(o.publish_period_s, s->dt_s, "publish_period_s", kWholeMultiple, o.publish_period_s);
  s->log_steps =
      StepsOf(1.0 / o.log_rate_hz, s->dt_s, "log_rate_hz", kWholeFraction, o.log_rate_hz);
}

// The schedule of valid options `o` for a flight of flight_time_s.
// The plant adds plant_delay_s to the command delay.
Schedule ScheduleOf(const SimOptions& o, double flight_time_s, double plant_delay_s) {
  Schedule s;
  s.dt_s = 1.0 / o.physics_rate_hz;
  SetPeriodSteps(o, &s);
  s.delay_steps = std::lround((o.command_delay_s + plant_delay_s) / s.dt_s);
  s.flight_time_s = flight_time_s;
  const double end_time = flight_time_s + o.hover_after_s;
  s.total_steps = static_cast<long>(std::ceil(end_time / s.dt_s - 1e-9));
  return s;
}

// The MPC reference state of a trajectory at t (clamped to its duration): position, velocity
// and, with feed-forward, the roll and pitch that produce its acceleration under the model.
Vector8d ReferenceState(const PiecewisePolynomial& tr, double t_s, const QuadrotorModel& model,
                        bool attitude_feedforward) {
  Vector8d x = Vector8d::Zero();
  x.head<3>() = tr.Evaluate(t_s, 0);
  x.segment<3>(3) = tr.Evaluate(t_s, 1);
  if (attitude_feedforward) {
    const Eigen::Vector3d a = tr.Evaluate(t_s, 2);
    const Eigen::Vector3d v = x.segment<3>(3);
    // The thrust vector that gives a: a + g·e_z + D·v.
    const Eigen::Vector3d f(a.x() + model.drag_x * v.x(), a.y() + model.drag_y * v.y(),
                            a.z() + model.g_mps2 + model.drag_z * v.z());
    if (const std::optional<Eigen::Vector3d> attitude = ThrustAndAttitude(f)) {
      x.tail<2>() = attitude->tail<2>();
    }
  }
  return x;
}

// The input whose steady-state acceleration T·R(K_φ·φ_ref, K_θ·θ_ref)·e_z is that of `u` minus
// `w_hat`, within the MPC's input bounds.
Eigen::Vector3d Compensate(const Eigen::Vector3d& u, const Eigen::Vector3d& w_hat,
                           const QuadrotorModel& model, const MpcOptions& mpc) {
  if (w_hat.isZero(0.0)) return u;  // keeps an undisturbed run bit-identical
  if (std::abs(model.gain_roll) < 1e-9 || std::abs(model.gain_pitch) < 1e-9) return u;
  const double phi = model.gain_roll * u[1];
  const double theta = model.gain_pitch * u[2];
  const Eigen::Vector3d a = u[0] * Eigen::Vector3d(std::cos(phi) * std::sin(theta), -std::sin(phi),
                                                   std::cos(phi) * std::cos(theta)) -
                            w_hat;
  const std::optional<Eigen::Vector3d> attitude = ThrustAndAttitude(a);
  if (!attitude) return u;
  return Eigen::Vector3d(
      std::clamp((*attitude)[0], mpc.thrust_min_mps2, mpc.thrust_max_mps2),
      std::clamp((*attitude)[1] / model.gain_roll, -mpc.roll_ref_max_rad, mpc.roll_ref_max_rad),
      std::clamp((*attitude)[2] / model.gain_pitch, -mpc.pitch_ref_max_rad, mpc.pitch_ref_max_rad));
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1,
                            static_cast<size_t>(std::ceil(q * values.size())) - (q > 0 ? 1 : 0));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// RK4's factor for ẏ = −y/τ over one step dt (the plant's attitude loop is linear).
double Rk4Decay(double dt_s, double tau_s) {
  const double r = dt_s / tau_s;
  return 1 - r + r * r / 2 - r * r * r / 6 + r * r * r * r / 24;
}

// options.mpc, with the scene's separation band when options.separation_from_scene.
MpcOptions SimMpcOptions(const Scene& scene, const SimOptions& options) {
  MpcOptions mpc = options.mpc;
  if (options.separation_from_scene) {
    const Scenario& scenario = scene.scenario();
    mpc.separation_min_m =
        std::max(0.0, scenario.limits.distance_min_m - options.separation_margin_m);
    mpc.separation_max_m =
        std::max(mpc.separation_min_m + 1e-3, scenario.rope_length_m - options.separation_margin_m);
  }
  return mpc;
}

// The UAV that options.plant_model selects in `scenario`.
Plant SimPlant(const SimOptions& options, const Scenario& scenario) {
  return Plant(
      options.model,
      options.plant_model == PlantModel::kScenario ? scenario.plant : PlantParams::Nominal(),
      scenario.uav_mass_kg);
}

// What every step of a UAV's control loop reads besides that UAV's own state.
struct LoopContext {
  LoopContext(const SimOptions& sim_options, const MpcOptions& mpc_options, Plant sim_plant,
              Schedule loop_schedule)
      : options(sim_options),
        model(sim_options.model),
        plant(sim_plant),
        mpc(mpc_options),
        schedule(loop_schedule),
        attitude_decay(Rk4Decay(loop_schedule.dt_s, model.tau_roll_s),
                       Rk4Decay(loop_schedule.dt_s, model.tau_pitch_s)),
        attitude_gain(model.gain_roll, model.gain_pitch),
        control_period_s(loop_schedule.control_steps * loop_schedule.dt_s),
        gust_decay(std::exp(-loop_schedule.dt_s / sim_options.gust_time_constant_s)),
        gust_kick(sim_options.wind_gust_mps2 *
                  std::sqrt(std::max(0.0, 1.0 - gust_decay * gust_decay))) {}

  const SimOptions& options;
  const QuadrotorModel& model;  // the MPC's and the observer's
  Plant plant;                  // the flown UAV
  const MpcOptions& mpc;        // with the separation band in use
  Schedule schedule;
  Eigen::Vector2d attitude_decay;  // per physics step, roll and pitch
  Eigen::Vector2d attitude_gain;   // K_φ, K_θ
  double control_period_s;
  double gust_decay, gust_kick;  // Ornstein–Uhlenbeck factors per physics step
};

// The run's one noise source: position noise and gusts draw from it in loop order.
struct Noise {
  explicit Noise(std::uint32_t seed) : rng(seed) {}
  double Draw() { return normal(rng); }
  std::mt19937 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
};

// One UAV's control loop: its true state, its MPC with the references of the horizon, the
// delayed and compensated inputs, the disturbance observer and its gust.
struct UavLoop {
  UavLoop(const PiecewisePolynomial& own_trajectory, const PiecewisePolynomial& other_trajectory,
          const QuadrotorModel& model, const MpcOptions& mpc_options)
      : own(own_trajectory),
        other(other_trajectory),
        mpc(model, mpc_options),
        mpc_input(model.HoverInput()),
        input(mpc_input),
        reference(mpc_options.horizon_steps + 1),
        other_reference(mpc_options.horizon_steps + 1) {
    state.x.head<3>() = own.Evaluate(0);
    state.thrust_mps2 = model.g_mps2;
    predictor = state.x;
  }

  const PiecewisePolynomial& own;    // this UAV's trajectory
  const PiecewisePolynomial& other;  // the other UAV's (the separation term's references)
  Mpc mpc;
  PlantState state;           // true state: at rest, level, on the trajectory's start, hover thrust
  Eigen::Vector3d mpc_input;  // the MPC's latest applied input
  Eigen::Vector3d input;      // what reaches the motors (compensated)
  // Disturbance observer: estimate, model predictor since the last solve, and the attitude
  // share of the compensation (roll, pitch) that the MPC must not see.
  Eigen::Vector3d w_hat = Eigen::Vector3d::Zero();
  Vector8d predictor;
  Eigen::Vector2d attitude_offset = Eigen::Vector2d::Zero();
  Eigen::Vector3d gust = Eigen::Vector3d::Zero();
  std::deque<std::pair<long, Eigen::Vector3d>> pending;  // (physics step to apply at, input)
  std::vector<Vector8d> reference;
  std::vector<Eigen::Vector3d> other_reference;
  double mpc_ms = 0;  // last solve time
};

// The UAV's MPC solve at physics step n against its trajectory from t_ref_s: the horizon's
// references, the (noisy) measurement corrected by the observer, then the solve, whose input is
// applied after the command delay.
Mpc::Solution SolveMpc(const LoopContext& c, long n, double t_ref_s, Noise* noise, UavLoop* uav) {
  const double h = c.mpc.step_s;
  for (int k = 0; k <= c.mpc.horizon_steps; ++k) {
    uav->reference[k] =
        ReferenceState(uav->own, t_ref_s + k * h, c.model, c.options.attitude_feedforward);
    uav->other_reference[k] = uav->other.Evaluate(t_ref_s + k * h);
  }
  Vector8d measured = uav->state.x;
  if (c.options.position_noise_m > 0) {
    for (int j = 0; j < 3; ++j) measured[j] += c.options.position_noise_m * noise->Draw();
  }
  if (c.options.disturbance_observer) {
    if (n > 0) {
      uav->w_hat += (c.options.observer_gain / c.control_period_s) *
                    (measured.segment<3>(3) - uav->predictor.segment<3>(3));
      const double norm = uav->w_hat.norm();
      if (norm > c.options.observer_limit_mps2) uav->w_hat *= c.options.observer_limit_mps2 / norm;
    }
    uav->predictor = measured;
    measured.tail<2>() -= uav->attitude_offset;
  }
  Mpc::Solution s = uav->mpc.Solve(measured, uav->reference, &uav->other_reference);
  uav->mpc_ms = 1e3 * s.solve_time_s;
  uav->pending.emplace_back(n + c.schedule.delay_steps, s.u0);
  return s;
}

// Applies the inputs due at physics step n and compensates them for the estimated disturbance.
void ApplyDueInputs(const LoopContext& c, long n, UavLoop* uav) {
  while (!uav->pending.empty() && uav->pending.front().first <= n) {
    uav->mpc_input = uav->pending.front().second;
    uav->pending.pop_front();
  }
  uav->input = c.options.disturbance_observer
                   ? Compensate(uav->mpc_input, uav->w_hat, c.model, c.mpc)
                   : uav->mpc_input;
}

// One physics step of the plant: RK4 with the held input, this step's disturbance and the rope's
// force rope_n (N, world), and the observer's predictor and attitude share alongside.
void StepPhysics(const LoopContext& c, Noise* noise, const Eigen::Vector3d& rope_n, UavLoop* uav) {
  const double dt = c.schedule.dt_s;
  if (c.options.wind_gust_mps2 > 0) {
    for (int j = 0; j < 3; ++j)
      uav->gust[j] = c.gust_decay * uav->gust[j] + c.gust_kick * noise->Draw();
  }
  Eigen::Vector3d w = c.options.wind_mps2 + uav->gust;
  if (!rope_n.isZero(0.0)) w += rope_n / c.plant.mass_kg();  // keeps a static run bit-identical
  c.plant.Step(uav->input, dt, w, &uav->state);
  if (c.options.disturbance_observer) {
    uav->predictor = c.model.Rk4Step(uav->predictor, uav->input, dt, uav->w_hat);
    const Eigen::Vector2d shift =
        c.attitude_gain.cwiseProduct(uav->input.tail<2>() - uav->mpc_input.tail<2>());
    uav->attitude_offset = c.attitude_decay.cwiseProduct(uav->attitude_offset) +
                           (Eigen::Vector2d::Ones() - c.attitude_decay).cwiseProduct(shift);
  }
}

// UAV2's view of the time line: the time recovered from UAV1's latest published set-point,
// advanced by the time since publication.
struct FollowerClock {
  FollowerClock(const PiecewisePolynomial& tr1, const PiecewisePolynomial& tr2)
      : follower(tr1, tr2) {}
  double Now(double t_s) const { return recovered_t_s + (t_s - published_at_s); }
  SyncFollower follower;
  double recovered_t_s = 0;   // recovered time of the latest publication
  double published_at_s = 0;  // when it was published
};

// Running figures of the summary, finished when the run ends.
class SummaryAccumulator {
 public:
  SummaryAccumulator(bool monitor_clearance, const Schedule& schedule)
      : monitor_clearance_(monitor_clearance) {
    sum_.min_clearance_m = monitor_clearance ? std::numeric_limits<double>::infinity()
                                             : std::numeric_limits<double>::quiet_NaN();
    solve_ms_.reserve(static_cast<size_t>(2 * (schedule.total_steps / schedule.control_steps + 2)));
  }

  // A lookup of the follower (nullptr: the set-point was not finite) at the true time
  // true_time_s (clamped to the leader's duration), which took lookup_s of wall-clock time.
  void AddLookup(const SyncFollower::Result* r, double true_time_s, double lookup_s) {
    lookup_s_sum_ += lookup_s;
    ++sum_.sync_lookups;
    if (r == nullptr) return;
    if (!r->exact) ++sum_.sync_inexact;
    if (r->ambiguous) ++sum_.sync_ambiguous;
    if (r->rule == SyncRule::kNearestExpected) ++sum_.sync_by_expected;
    if (r->rule == SyncRule::kStamp) ++sum_.sync_by_stamp;
    const double error = std::abs(r->t_s - true_time_s);
    sync_error_sum_ += error;
    sum_.sync_error_max_s = std::max(sum_.sync_error_max_s, error);
  }

  void AddSolve(const Mpc::Solution& s) {
    solve_ms_.push_back(1e3 * s.solve_time_s);
    ++sum_.mpc_solves;
    if (s.nlopt_result < 0) ++sum_.mpc_failures;
    evaluations_ += s.evaluations;
  }

  void AddRow(const SimRow& row);

  SimSummary Finish(const Schedule& schedule, size_t rows, Clock::time_point wall_start);

 private:
  bool monitor_clearance_;
  SimSummary sum_;
  std::vector<double> solve_ms_;
  double sync_error_sum_ = 0;
  double evaluations_ = 0;
  double lookup_s_sum_ = 0;
  double sq1_ = 0, sq2_ = 0;
};

void SummaryAccumulator::AddRow(const SimRow& row) {
  const double e1 = (row.p1 - row.r1).norm();
  const double e2 = (row.p2 - row.r2).norm();
  sum_.position_error_max_m[0] = std::max(sum_.position_error_max_m[0], e1);
  sum_.position_error_max_m[1] = std::max(sum_.position_error_max_m[1], e2);
  sq1_ += e1 * e1;
  sq2_ += e2 * e2;
  sum_.yaw_error_max_rad =
      std::max(sum_.yaw_error_max_rad, std::abs(WrapAngle(row.yaw - row.yaw_ref)));
  sum_.distance_error_max_m = std::max(sum_.distance_error_max_m, std::abs(row.d - row.d_ref));
  sum_.theta_error_max_rad =
      std::max(sum_.theta_error_max_rad, std::abs(row.theta - row.theta_ref));
  if (row.rule == StateRule::kCollision || row.rule == StateRule::kInsideObstacle) {
    ++sum_.collisions;
  } else if (row.rule != StateRule::kValid) {
    ++sum_.rule_violations;
  }
  if (row.taut) ++sum_.taut_samples;
  if (monitor_clearance_ && !std::isnan(row.clearance_m)) {
    sum_.min_clearance_m = std::min(sum_.min_clearance_m, row.clearance_m);
  }
  if (!row.rope_nodes_world.empty()) sum_.rope.Add(row.rope);
}

SimSummary SummaryAccumulator::Finish(const Schedule& schedule, size_t rows,
                                      Clock::time_point wall_start) {
  SimSummary sum = sum_;
  sum.flight_time_s = schedule.flight_time_s;
  sum.simulated_time_s = schedule.total_steps * schedule.dt_s;
  sum.samples = static_cast<int>(rows);
  const double samples = std::max(1, sum.samples);
  sum.position_error_rms_m[0] = std::sqrt(sq1_ / samples);
  sum.position_error_rms_m[1] = std::sqrt(sq2_ / samples);
  sum.position_error_max_overall_m =
      std::max(sum.position_error_max_m[0], sum.position_error_max_m[1]);
  sum.position_error_rms_overall_m = std::sqrt((sq1_ + sq2_) / (2 * samples));
  sum.mpc_ms_median = Percentile(solve_ms_, 0.5);
  sum.mpc_ms_p99 = Percentile(solve_ms_, 0.99);
  sum.mpc_ms_max = solve_ms_.empty() ? 0 : *std::max_element(solve_ms_.begin(), solve_ms_.end());
  sum.mpc_evaluations_mean = sum.mpc_solves > 0 ? evaluations_ / sum.mpc_solves : 0;
  sum.sync_error_mean_s = sum.sync_lookups > 0 ? sync_error_sum_ / sum.sync_lookups : 0;
  sum.sync_lookup_us_mean = sum.sync_lookups > 0 ? 1e6 * lookup_s_sum_ / sum.sync_lookups : 0;
  sum.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  sum.real_time_factor = sum.wall_time_s > 0 ? sum.simulated_time_s / sum.wall_time_s : 0;
  return sum;
}

// The execution monitor: each logged sample of the true positions, classified by
// Scene::CheckUavs (plus Scene::Clearance and the rope), beside the plan at the true time.
class ExecutionMonitor {
 public:
  ExecutionMonitor(const Scene& scene, const PiecewisePolynomial& tr1,
                   const PiecewisePolynomial& tr2, bool clearance)
      : scene_(scene), tr1_(tr1), tr2_(tr2), clearance_(clearance), scratch_(scene) {}

  // The row of time t_s without the loop's own columns (sync error, solve times).
  SimRow Sample(double t_s, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

 private:
  const Scene& scene_;
  const PiecewisePolynomial& tr1_;
  const PiecewisePolynomial& tr2_;
  bool clearance_;
  CollisionScratch scratch_;
};

SimRow ExecutionMonitor::Sample(double t_s, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double rope_length = scene_.scenario().rope_length_m;
  SimRow row;
  row.t_s = t_s;
  row.p1 = p1;
  row.p2 = p2;
  row.r1 = tr1_.Evaluate(t_s);
  row.r2 = tr2_.Evaluate(t_s);
  const double distance = (row.p1 - row.p2).norm();
  row.taut = distance >= rope_length;
  // CheckUavs writes the state only when the formation exists; Compose's d is never NaN then.
  FormationState actual = FormationState::Constant(kNaN);
  row.rule = scene_.CheckUavs(row.p1, row.p2, &scratch_, &actual);
  if (!std::isnan(actual[kDistance])) {
    row.yaw = actual[kYaw];
    row.d = actual[kDistance];
    row.theta = actual[kTheta];
    row.clearance_m = clearance_ ? scene_.Clearance(actual, &scratch_) : kNaN;
  } else {
    row.d = distance;
    row.clearance_m = kNaN;
  }
  const FormationState planned = Compose(row.r1, row.r2);
  row.yaw_ref = planned[kYaw];
  row.d_ref = planned[kDistance];
  row.theta_ref = planned[kTheta];
  Catenary rope;
  row.rope_low_z = Catenary::Solve(row.p1, row.p2, rope_length, &rope) == CatenaryError::kOk
                       ? rope.LowestPoint().z()
                       : kNaN;
  return row;
}

// UAV1 publishes its set-point at t_s (with t_s as its stamp if `stamp`); UAV2's clock
// recovers the time from it, expecting its own time since the previous publication to have
// passed.
void Publish(double t_s, bool stamp, const PiecewisePolynomial& tr1, FollowerClock* clock,
             SummaryAccumulator* summary) {
  const LeaderMessage message{tr1.Evaluate(t_s), stamp ? std::optional(t_s) : std::nullopt};
  const Clock::time_point start = Clock::now();
  const std::optional<SyncFollower::Result> r =
      clock->follower.TryLookup(message, t_s - clock->published_at_s);
  const double lookup_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (r) {
    clock->recovered_t_s = r->t_s;
    clock->published_at_s = t_s;
  }
  summary->AddLookup(r ? &*r : nullptr, std::min(t_s, tr1.duration_s()), lookup_s);
}

// The rope monitor's columns of `row` (positions and plan filled in) for the flown rope.
void SampleRope(const FlownRope& rope, RopeMonitor* monitor, SimRow* row) {
  row->rope_nodes_world = rope.Nodes(row->p1, row->p2);
  row->rope = monitor->Sample(row->rope_nodes_world, Compose(row->r1, row->r2));
  for (int e = 0; e < 2; ++e) row->rope.tension_n[e] = rope.MountForce(e).norm();
}

void RequireTwoSeparateStarts(const SynchronizedTrajectories& trajectories) {
  if (trajectories.uav.size() != 2) {
    throw std::invalid_argument("Simulate: expected 2 trajectories (UAV1, UAV2), got " +
                                std::to_string(trajectories.uav.size()));
  }
  if ((trajectories.uav[0].Evaluate(0) - trajectories.uav[1].Evaluate(0)).norm() <= 1e-9) {
    throw std::invalid_argument("Simulate: the trajectories start with both UAVs at one point");
  }
}

}  // namespace

const char* ToString(PlantModel model) {
  return model == PlantModel::kScenario ? "scenario" : "nominal";
}

MpcOptions DefaultSimMpcOptions() {
  MpcOptions mpc;
  // Looser stopping tolerances than the MpcOptions defaults (1e-6 / 1e-5). Gauss–Newton (the
  // default algorithm) reads only xtol_rel: its last step then moves no input by more than
  // 1e-4 of the input's range, still well inside the 1e-3 of the range to which bench_mpc and
  // test_mpc hold the first input. For L-BFGS, ftol_rel = 1e-5 cut the evaluations per solve
  // from ~21 to ~9 on the shipped scenarios.
  mpc.ftol_rel = 1e-5;
  mpc.xtol_rel = 1e-4;
  return mpc;
}

SimOptions DefaultDisturbance() {
  SimOptions options;
  options.wind_mps2 = Eigen::Vector3d(0.3, 0.0, 0.0);
  options.wind_gust_mps2 = 0.2;
  options.gust_time_constant_s = 1.0;
  options.position_noise_m = 0.005;
  return options;
}

void ValidateSimOptions(const SimOptions& o) {
  const Validation v("SimOptions::");
  // (0, hi]: a rate or period, finite and > 0 and bounded so that the loop ends.
  const auto positive_up_to = [&v](double value, double hi, const char* field) {
    v.Require(value > 0 && value <= hi, field, "in (0, " + FormatValue(hi) + "]", value);
  };
  positive_up_to(o.physics_rate_hz, SimOptions::kMaxRate_hz, "physics_rate_hz");
  positive_up_to(o.control_rate_hz, SimOptions::kMaxRate_hz, "control_rate_hz");
  positive_up_to(o.publish_period_s, SimOptions::kMaxDuration_s, "publish_period_s");
  positive_up_to(o.log_rate_hz, SimOptions::kMaxRate_hz, "log_rate_hz");
  Schedule periods;
  periods.dt_s = 1.0 / o.physics_rate_hz;
  SetPeriodSteps(o, &periods);
  v.InRange(o.position_noise_m, 0.0, SimOptions::kMaxPositionNoise_m, "position_noise_m");
  v.Require(o.wind_mps2.allFinite() &&
                o.wind_mps2.cwiseAbs().maxCoeff() <= SimOptions::kMaxAcceleration_mps2,
            "wind_mps2",
            "finite, each |component| <= " + FormatValue(SimOptions::kMaxAcceleration_mps2));
  v.InRange(o.wind_gust_mps2, 0.0, SimOptions::kMaxAcceleration_mps2, "wind_gust_mps2");
  positive_up_to(o.gust_time_constant_s, SimOptions::kMaxDuration_s, "gust_time_constant_s");
  v.InRange(o.command_delay_s, 0.0, SimOptions::kMaxDuration_s, "command_delay_s");
  v.InRange(o.hover_after_s, 0.0, SimOptions::kMaxDuration_s, "hover_after_s");
  v.Require(o.observer_gain > 0 && o.observer_gain <= 1, "observer_gain", "in (0, 1]",
            o.observer_gain);
  positive_up_to(o.observer_limit_mps2, SimOptions::kMaxAcceleration_mps2, "observer_limit_mps2");
  v.InRange(o.separation_margin_m, 0.0, SimOptions::kMaxSeparationMargin_m, "separation_margin_m");
  ValidateRopeOptions(o.rope, Validation("SimOptions::rope."));
  v.InRange(o.certified_margin_m, 0.0, SimOptions::kMaxCertifiedMargin_m, "certified_margin_m");
  v.InRange(o.rope_clearance_exact_below_m, 0.0, std::numeric_limits<double>::infinity(),
            "rope_clearance_exact_below_m");
  o.model.Validate();
  o.mpc.Validate();
  v.Require(!(std::abs(o.control_rate_hz * o.mpc.step_s - 1.0) > 1e-9), "control_rate_hz",
            "1 / mpc.step_s (the MPC solves once per prediction step)", o.control_rate_hz);
}

SimResult Simulate(const Scene& scene, const SynchronizedTrajectories& trajectories,
                   const SimOptions& options, const std::function<void(double fraction)>& progress,
                   const CancelToken* cancel) {
  const Clock::time_point wall_start = Clock::now();
  ValidateSimOptions(options);
  RequireTwoSeparateStarts(trajectories);
  const PiecewisePolynomial& tr1 = trajectories.uav[0];
  const PiecewisePolynomial& tr2 = trajectories.uav[1];
  const MpcOptions mpc_options = SimMpcOptions(scene, options);
  Plant plant = SimPlant(options, scene.scenario());
  const double plant_delay_s = plant.params().command_delay_s;
  const LoopContext c(
      options, mpc_options, plant,
      ScheduleOf(options, std::max(tr1.duration_s(), tr2.duration_s()), plant_delay_s));
  const Schedule& schedule = c.schedule;
  std::array<UavLoop, 2> uavs{{UavLoop(tr1, tr2, options.model, mpc_options),
                               UavLoop(tr2, tr1, options.model, mpc_options)}};
  FollowerClock clock(tr1, tr2);
  ExecutionMonitor monitor(scene, tr1, tr2, options.monitor_clearance);
  FlownRope rope(options.rope_model, options.rope, scene.scenario().rope_length_m,
                 scene.scenario().rope_mass_kg_per_m, options.model.g_mps2, tr1.Evaluate(0),
                 tr2.Evaluate(0));
  RopeMonitor rope_monitor(scene, options.certified_margin_m, options.rope.radius_m,
                           options.rope_clearance_exact_below_m);
  Noise noise(options.seed);
  SummaryAccumulator summary(options.monitor_clearance, schedule);

  SimResult result;
  result.rows.reserve(static_cast<size_t>(schedule.total_steps / schedule.log_steps) + 2);
  const long total_steps = schedule.total_steps;
  const long progress_every = std::max(1L, total_steps / 100);
  for (long n = 0; n <= total_steps; ++n) {
    const double t = n * schedule.dt_s;
    if (n % schedule.publish_steps == 0) Publish(t, options.publish_stamp, tr1, &clock, &summary);
    if (n % schedule.control_steps == 0) {
      ThrowIfCancelled(cancel, "simulation");
      // UAV1 at the true time, UAV2 at the time it recovered.
      summary.AddSolve(SolveMpc(c, n, t, &noise, &uavs[0]));
      summary.AddSolve(SolveMpc(c, n, clock.Now(t), &noise, &uavs[1]));
    }
    for (UavLoop& uav : uavs) ApplyDueInputs(c, n, &uav);
    if (n % schedule.log_steps == 0) {
      SimRow row = monitor.Sample(t, uavs[0].state.x.head<3>(), uavs[1].state.x.head<3>());
      if (options.monitor_rope) SampleRope(rope, &rope_monitor, &row);
      row.sync_error_s = std::min(clock.Now(t), tr1.duration_s()) - std::min(t, tr1.duration_s());
      row.mpc_ms1 = uavs[0].mpc_ms;
      row.mpc_ms2 = uavs[1].mpc_ms;
      summary.AddRow(row);
      result.rows.push_back(row);
    }
    if (n == total_steps) break;
    for (int i = 0; i < 2; ++i) StepPhysics(c, &noise, rope.MountForce(i), &uavs[i]);
    rope.Step(uavs[0].state.x.head<3>(), uavs[1].state.x.head<3>(), schedule.dt_s);
    if (progress && n % progress_every == 0) progress(static_cast<double>(n) / total_steps);
  }
  if (progress) progress(1.0);
  result.summary = summary.Finish(schedule, result.rows.size(), wall_start);
  result.summary.rope.clearance_queries = rope_monitor.exact_queries();
  return result;
}

const char* SimLogHeader() {
  return "t,x1,y1,z1,x2,y2,z2,rx1,ry1,rz1,rx2,ry2,rz2,yaw,d,theta,yaw_ref,d_ref,theta_ref,"
         "sync_error_s,mpc_ms1,mpc_ms2,clearance,rule,taut,rope_low_z";
}

const char* SimCsvHeader() {
  static const std::string header = std::string(SimLogHeader()) + ',' + RopeLogHeader();
  return header.c_str();
}

void WriteSimCsv(const SimResult& result, std::ostream& out) {
  const std::streamsize precision = out.precision();
  const std::ios_base::fmtflags flags = out.flags();
  out.precision(10);
  out.unsetf(std::ios_base::floatfield);
  out << SimCsvHeader() << '\n';
  for (const SimRow& r : result.rows) {
    out << r.t_s;
    for (const Eigen::Vector3d* v : {&r.p1, &r.p2, &r.r1, &r.r2}) {
      out << ',' << (*v)[0] << ',' << (*v)[1] << ',' << (*v)[2];
    }
    out << ',' << r.yaw << ',' << r.d << ',' << r.theta << ',' << r.yaw_ref << ',' << r.d_ref << ','
        << r.theta_ref << ',' << r.sync_error_s << ',' << r.mpc_ms1 << ',' << r.mpc_ms2 << ','
        << r.clearance_m << ',' << static_cast<int>(r.rule) << ',' << (r.taut ? 1 : 0) << ','
        << r.rope_low_z;
    for (double x : RopeLogValues(r.rope)) out << ',' << x;
    out << '\n';
  }
  out.precision(precision);
  out.flags(flags);
}

}  // namespace tetherplan
