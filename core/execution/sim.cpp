#include "core/execution/sim.h"

#include "core/execution/sync.h"
#include "core/geometry/catenary.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace tetherplan {
namespace {

using Clock = std::chrono::steady_clock;

[[noreturn]] void ThrowOption(const std::string& field, const char* requirement) {
  throw std::invalid_argument("SimOptions::" + field + " must be " + requirement);
}

bool FinitePositive(double v) { return std::isfinite(v) && v > 0; }
bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0; }

// period / dt as a whole number of physics steps (>= 1), or throws naming `field`.
long StepsOf(double period_s, double dt_s, const char* field) {
  const double ratio = period_s / dt_s;
  const long steps = std::lround(ratio);
  if (steps < 1 || std::abs(ratio - steps) > 1e-6 * std::max(1.0, ratio)) {
    ThrowOption(field, "a whole multiple of the physics step 1/physics_rate_hz");
  }
  return steps;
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
    // T·(cos φ sin θ, −sin φ, cos φ cos θ) = a + g·e_z + D·v.
    const Eigen::Vector3d f(a.x() + model.drag_x * v.x(), a.y() + model.drag_y * v.y(),
                            a.z() + model.g_mps2 + model.drag_z * v.z());
    const double thrust = f.norm();
    if (thrust > 1e-9) {
      x[6] = std::asin(std::clamp(-f.y() / thrust, -1.0, 1.0));
      x[7] = std::atan2(f.x(), f.z());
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
  const double thrust = a.norm();
  if (!(thrust > 1e-9)) return u;
  return Eigen::Vector3d(
      std::clamp(thrust, mpc.thrust_min_mps2, mpc.thrust_max_mps2),
      std::clamp(std::asin(std::clamp(-a.y() / thrust, -1.0, 1.0)) / model.gain_roll,
                 -mpc.roll_ref_max_rad, mpc.roll_ref_max_rad),
      std::clamp(std::atan2(a.x(), a.z()) / model.gain_pitch, -mpc.pitch_ref_max_rad,
                 mpc.pitch_ref_max_rad));
}

// One classical RK4 step of the model plus a constant acceleration w.
Vector8d Rk4(const QuadrotorModel& model, const Vector8d& x, const Eigen::Vector3d& u,
             const Eigen::Vector3d& w, double dt) {
  const auto f = [&](const Vector8d& s) {
    Vector8d ds = model.Derivative(s, u);
    ds.segment<3>(3) += w;
    return ds;
  };
  const Vector8d k1 = f(x);
  const Vector8d k2 = f(x + 0.5 * dt * k1);
  const Vector8d k3 = f(x + 0.5 * dt * k2);
  const Vector8d k4 = f(x + dt * k3);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1,
                            static_cast<size_t>(std::ceil(q * values.size())) - (q > 0 ? 1 : 0));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace

MpcOptions DefaultSimMpcOptions() {
  MpcOptions mpc;
  // Looser stopping tolerances than the MpcOptions defaults (1e-6 / 1e-5): on the shipped
  // scenarios they cut the evaluations per solve from ~21 to ~9 undisturbed and from ~41 to
  // ~14 with DefaultDisturbance() (noise defeats the warm start) for < 1 mm more RMS error.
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
  if (!FinitePositive(o.physics_rate_hz)) ThrowOption("physics_rate_hz", "finite and > 0");
  if (!FinitePositive(o.control_rate_hz)) ThrowOption("control_rate_hz", "finite and > 0");
  if (!FinitePositive(o.publish_period_s)) ThrowOption("publish_period_s", "finite and > 0");
  if (!FinitePositive(o.log_rate_hz)) ThrowOption("log_rate_hz", "finite and > 0");
  const double dt = 1.0 / o.physics_rate_hz;
  StepsOf(1.0 / o.control_rate_hz, dt, "control_rate_hz");
  StepsOf(o.publish_period_s, dt, "publish_period_s");
  StepsOf(1.0 / o.log_rate_hz, dt, "log_rate_hz");
  if (!FiniteNonNegative(o.position_noise_m)) ThrowOption("position_noise_m", "finite and >= 0");
  if (!o.wind_mps2.allFinite()) ThrowOption("wind_mps2", "finite");
  if (!FiniteNonNegative(o.wind_gust_mps2)) ThrowOption("wind_gust_mps2", "finite and >= 0");
  if (!FinitePositive(o.gust_time_constant_s)) {
    ThrowOption("gust_time_constant_s", "finite and > 0");
  }
  if (!FiniteNonNegative(o.command_delay_s)) ThrowOption("command_delay_s", "finite and >= 0");
  if (!FiniteNonNegative(o.hover_after_s)) ThrowOption("hover_after_s", "finite and >= 0");
  if (!(o.observer_gain > 0 && o.observer_gain <= 1)) ThrowOption("observer_gain", "in (0, 1]");
  if (!FinitePositive(o.observer_limit_mps2)) {
    ThrowOption("observer_limit_mps2", "finite and > 0");
  }
  if (!FiniteNonNegative(o.separation_margin_m)) {
    ThrowOption("separation_margin_m", "finite and >= 0");
  }
  o.model.Validate();
  o.mpc.Validate();
  if (std::abs(o.control_rate_hz * o.mpc.step_s - 1.0) > 1e-9) {
    ThrowOption("control_rate_hz", "1 / mpc.step_s (the MPC solves once per prediction step)");
  }
}

SimResult Simulate(const Scene& scene, const SynchronizedTrajectories& trajectories,
                   const SimOptions& options,
                   const std::function<void(double fraction)>& progress) {
  const Clock::time_point wall_start = Clock::now();
  ValidateSimOptions(options);
  if (trajectories.uav.size() != 2) {
    throw std::invalid_argument("Simulate: expected 2 trajectories (UAV1, UAV2), got " +
                                std::to_string(trajectories.uav.size()));
  }
  const PiecewisePolynomial& tr1 = trajectories.uav[0];
  const PiecewisePolynomial& tr2 = trajectories.uav[1];
  if ((tr1.Evaluate(0) - tr2.Evaluate(0)).norm() <= 1e-9) {
    throw std::invalid_argument("Simulate: the trajectories start with both UAVs at one point");
  }
  const Scenario& scenario = scene.scenario();
  const double rope_length = scenario.rope_length_m;
  const QuadrotorModel& model = options.model;

  MpcOptions mpc_options = options.mpc;
  if (options.separation_from_scene) {
    mpc_options.separation_min_m =
        std::max(0.0, scenario.limits.distance_min_m - options.separation_margin_m);
    mpc_options.separation_max_m =
        std::max(mpc_options.separation_min_m + 1e-3, rope_length - options.separation_margin_m);
  }
  Mpc mpc1(model, mpc_options);
  Mpc mpc2(model, mpc_options);
  SyncFollower follower(tr1, tr2);
  CollisionScratch scratch(scene);

  const double dt = 1.0 / options.physics_rate_hz;
  const long control_steps = StepsOf(1.0 / options.control_rate_hz, dt, "control_rate_hz");
  const long publish_steps = StepsOf(options.publish_period_s, dt, "publish_period_s");
  const long log_steps = StepsOf(1.0 / options.log_rate_hz, dt, "log_rate_hz");
  const long delay_steps = std::lround(options.command_delay_s / dt);
  const double flight_time = std::max(tr1.duration_s(), tr2.duration_s());
  const double end_time = flight_time + options.hover_after_s;
  const long total_steps = static_cast<long>(std::ceil(end_time / dt - 1e-9));
  const int horizon = mpc_options.horizon_steps;
  const double h = mpc_options.step_s;

  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  // State of both UAVs: at rest, level, on their trajectories' starts.
  std::array<Vector8d, 2> x;
  x[0] = Vector8d::Zero();
  x[1] = Vector8d::Zero();
  x[0].head<3>() = tr1.Evaluate(0);
  x[1].head<3>() = tr2.Evaluate(0);
  // The MPC's latest applied input, and what reaches the motors (compensated).
  std::array<Eigen::Vector3d, 2> mpc_input{{model.HoverInput(), model.HoverInput()}};
  std::array<Eigen::Vector3d, 2> input = mpc_input;
  // Disturbance observer: estimate, model predictor since the last solve, and the attitude
  // share of the compensation (roll, pitch) that the MPC must not see.
  std::array<Eigen::Vector3d, 2> w_hat{{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  std::array<Vector8d, 2> predictor = x;
  std::array<Eigen::Vector2d, 2> attitude_offset{
      {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}};
  // RK4's factor for ẏ = −y/τ over one physics step (the plant's attitude loop is linear).
  const auto rk4_decay = [dt](double tau) {
    const double r = dt / tau;
    return 1 - r + r * r / 2 - r * r * r / 6 + r * r * r * r / 24;
  };
  const Eigen::Vector2d attitude_decay(rk4_decay(model.tau_roll_s), rk4_decay(model.tau_pitch_s));
  const Eigen::Vector2d attitude_gain(model.gain_roll, model.gain_pitch);
  const double control_period = control_steps * dt;
  std::array<Eigen::Vector3d, 2> gust{{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  std::array<std::deque<std::pair<long, Eigen::Vector3d>>, 2> pending;
  const double gust_decay = std::exp(-dt / options.gust_time_constant_s);
  const double gust_kick =
      options.wind_gust_mps2 * std::sqrt(std::max(0.0, 1.0 - gust_decay * gust_decay));

  std::vector<Vector8d> ref1(horizon + 1), ref2(horizon + 1);
  std::vector<Eigen::Vector3d> other1(horizon + 1), other2(horizon + 1);

  // Follower's view of the time line.
  double sync_t_s = 0;      // recovered time of the latest publication
  double sync_pub_t_s = 0;  // when it was published
  double mpc_ms[2] = {0, 0};

  SimResult result;
  SimSummary& sum = result.summary;
  result.rows.reserve(static_cast<size_t>(total_steps / log_steps) + 2);
  std::vector<double> solve_ms;
  solve_ms.reserve(static_cast<size_t>(2 * (total_steps / control_steps + 2)));
  double sync_error_sum = 0;
  double evaluations = 0;
  double lookup_s_sum = 0;
  double sq1 = 0, sq2 = 0;
  sum.min_clearance_m = options.monitor_clearance ? std::numeric_limits<double>::infinity()
                                                  : std::numeric_limits<double>::quiet_NaN();
  const long progress_every = std::max(1L, total_steps / 100);

  for (long n = 0; n <= total_steps; ++n) {
    const double t = n * dt;

    // UAV1 publishes; UAV2 recovers the time.
    if (n % publish_steps == 0) {
      const Eigen::Vector3d wp1 = tr1.Evaluate(t);
      const Clock::time_point start = Clock::now();
      const std::optional<SyncFollower::Result> r = follower.TryLookup(wp1);
      lookup_s_sum += std::chrono::duration<double>(Clock::now() - start).count();
      ++sum.sync_lookups;
      if (r) {
        sync_t_s = r->t_s;
        sync_pub_t_s = t;
        if (!r->exact) ++sum.sync_inexact;
        const double error = std::abs(r->t_s - std::min(t, tr1.duration_s()));
        sync_error_sum += error;
        sum.sync_error_max_s = std::max(sum.sync_error_max_s, error);
      }
    }

    // Both MPCs solve.
    if (n % control_steps == 0) {
      const double t1 = t;
      const double t2 = sync_t_s + (t - sync_pub_t_s);
      for (int k = 0; k <= horizon; ++k) {
        ref1[k] = ReferenceState(tr1, t1 + k * h, model, options.attitude_feedforward);
        other1[k] = tr2.Evaluate(t1 + k * h);
        ref2[k] = ReferenceState(tr2, t2 + k * h, model, options.attitude_feedforward);
        other2[k] = tr1.Evaluate(t2 + k * h);
      }
      Mpc* mpcs[2] = {&mpc1, &mpc2};
      const std::vector<Vector8d>* refs[2] = {&ref1, &ref2};
      const std::vector<Eigen::Vector3d>* others[2] = {&other1, &other2};
      for (int i = 0; i < 2; ++i) {
        Vector8d measured = x[i];
        if (options.position_noise_m > 0) {
          for (int j = 0; j < 3; ++j) measured[j] += options.position_noise_m * normal(rng);
        }
        if (options.disturbance_observer) {
          if (n > 0) {
            w_hat[i] += (options.observer_gain / control_period) *
                        (measured.segment<3>(3) - predictor[i].segment<3>(3));
            const double norm = w_hat[i].norm();
            if (norm > options.observer_limit_mps2) w_hat[i] *= options.observer_limit_mps2 / norm;
          }
          predictor[i] = measured;
          measured.tail<2>() -= attitude_offset[i];
        }
        const Mpc::Solution s = mpcs[i]->Solve(measured, *refs[i], others[i]);
        mpc_ms[i] = 1e3 * s.solve_time_s;
        solve_ms.push_back(mpc_ms[i]);
        ++sum.mpc_solves;
        if (s.nlopt_result < 0) ++sum.mpc_failures;
        evaluations += s.evaluations;
        pending[i].emplace_back(n + delay_steps, s.u0);
      }
    }
    for (int i = 0; i < 2; ++i) {
      while (!pending[i].empty() && pending[i].front().first <= n) {
        mpc_input[i] = pending[i].front().second;
        pending[i].pop_front();
      }
      input[i] = options.disturbance_observer
                     ? Compensate(mpc_input[i], w_hat[i], model, mpc_options)
                     : mpc_input[i];
    }

    // Execution monitor and log.
    if (n % log_steps == 0) {
      SimRow row;
      row.t_s = t;
      row.p1 = x[0].head<3>();
      row.p2 = x[1].head<3>();
      row.r1 = tr1.Evaluate(t);
      row.r2 = tr2.Evaluate(t);
      const double distance = (row.p1 - row.p2).norm();
      row.taut = distance >= rope_length;
      if (distance > 1e-9 && row.p1.allFinite() && row.p2.allFinite()) {
        const FormationState actual = Compose(row.p1, row.p2);
        row.yaw = actual[kYaw];
        row.d = actual[kDistance];
        row.theta = actual[kTheta];
        row.rule = scene.Check(actual, &scratch);
        row.clearance_m = options.monitor_clearance ? scene.Clearance(actual, &scratch)
                                                    : std::numeric_limits<double>::quiet_NaN();
      } else {
        row.rule = row.p1.allFinite() && row.p2.allFinite() ? StateRule::kDistanceBelowMin
                                                            : StateRule::kNonFinite;
        row.d = distance;
        row.clearance_m = std::numeric_limits<double>::quiet_NaN();
      }
      const FormationState planned = Compose(row.r1, row.r2);
      row.yaw_ref = planned[kYaw];
      row.d_ref = planned[kDistance];
      row.theta_ref = planned[kTheta];
      row.sync_error_s =
          std::min(sync_t_s + (t - sync_pub_t_s), tr1.duration_s()) - std::min(t, tr1.duration_s());
      row.mpc_ms1 = mpc_ms[0];
      row.mpc_ms2 = mpc_ms[1];
      Catenary rope;
      row.rope_low_z = Catenary::Solve(row.p1, row.p2, rope_length, &rope) == CatenaryError::kOk
                           ? rope.LowestPoint().z()
                           : std::numeric_limits<double>::quiet_NaN();

      const double e1 = (row.p1 - row.r1).norm();
      const double e2 = (row.p2 - row.r2).norm();
      sum.position_error_max_m[0] = std::max(sum.position_error_max_m[0], e1);
      sum.position_error_max_m[1] = std::max(sum.position_error_max_m[1], e2);
      sq1 += e1 * e1;
      sq2 += e2 * e2;
      sum.yaw_error_max_rad =
          std::max(sum.yaw_error_max_rad, std::abs(WrapAngle(row.yaw - row.yaw_ref)));
      sum.distance_error_max_m = std::max(sum.distance_error_max_m, std::abs(row.d - row.d_ref));
      sum.theta_error_max_rad =
          std::max(sum.theta_error_max_rad, std::abs(row.theta - row.theta_ref));
      if (row.rule == StateRule::kCollision || row.rule == StateRule::kInsideObstacle) {
        ++sum.collisions;
      } else if (row.rule != StateRule::kValid) {
        ++sum.rule_violations;
      }
      if (row.taut) ++sum.taut_samples;
      if (options.monitor_clearance && !std::isnan(row.clearance_m)) {
        sum.min_clearance_m = std::min(sum.min_clearance_m, row.clearance_m);
      }
      result.rows.push_back(row);
    }
    if (n == total_steps) break;

    // Physics: RK4 with the held input and the disturbance of this step.
    for (int i = 0; i < 2; ++i) {
      if (options.wind_gust_mps2 > 0) {
        for (int j = 0; j < 3; ++j) gust[i][j] = gust_decay * gust[i][j] + gust_kick * normal(rng);
      }
      x[i] = Rk4(model, x[i], input[i], options.wind_mps2 + gust[i], dt);
      if (options.disturbance_observer) {
        predictor[i] = Rk4(model, predictor[i], input[i], w_hat[i], dt);
        const Eigen::Vector2d shift =
            attitude_gain.cwiseProduct(input[i].tail<2>() - mpc_input[i].tail<2>());
        attitude_offset[i] = attitude_decay.cwiseProduct(attitude_offset[i]) +
                             (Eigen::Vector2d::Ones() - attitude_decay).cwiseProduct(shift);
      }
    }
    if (progress && n % progress_every == 0) progress(static_cast<double>(n) / total_steps);
  }
  if (progress) progress(1.0);

  sum.flight_time_s = flight_time;
  sum.simulated_time_s = total_steps * dt;
  sum.samples = static_cast<int>(result.rows.size());
  const double samples = std::max(1, sum.samples);
  sum.position_error_rms_m[0] = std::sqrt(sq1 / samples);
  sum.position_error_rms_m[1] = std::sqrt(sq2 / samples);
  sum.position_error_max_overall_m =
      std::max(sum.position_error_max_m[0], sum.position_error_max_m[1]);
  sum.position_error_rms_overall_m = std::sqrt((sq1 + sq2) / (2 * samples));
  sum.mpc_ms_median = Percentile(solve_ms, 0.5);
  sum.mpc_ms_p99 = Percentile(solve_ms, 0.99);
  sum.mpc_ms_max = solve_ms.empty() ? 0 : *std::max_element(solve_ms.begin(), solve_ms.end());
  sum.mpc_evaluations_mean = sum.mpc_solves > 0 ? evaluations / sum.mpc_solves : 0;
  sum.sync_error_mean_s = sum.sync_lookups > 0 ? sync_error_sum / sum.sync_lookups : 0;
  sum.sync_lookup_us_mean = sum.sync_lookups > 0 ? 1e6 * lookup_s_sum / sum.sync_lookups : 0;
  sum.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  sum.real_time_factor = sum.wall_time_s > 0 ? sum.simulated_time_s / sum.wall_time_s : 0;
  return result;
}

const char* SimCsvHeader() {
  return "t,x1,y1,z1,x2,y2,z2,rx1,ry1,rz1,rx2,ry2,rz2,yaw,d,theta,yaw_ref,d_ref,theta_ref,"
         "sync_error_s,mpc_ms1,mpc_ms2,clearance,rule,taut,rope_low_z";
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
        << r.rope_low_z << '\n';
  }
  out.precision(precision);
  out.flags(flags);
}

}  // namespace tetherplan
