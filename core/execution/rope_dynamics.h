#pragma once
// A lumped-mass rope between the two UAV mounts: it swings, lags and pulls, unlike the static
// catenary the planner assumes.

#include "core/util/validation.h"

#include <Eigen/Core>

#include <vector>

namespace tetherplan {

/// Settings of RopeDynamics. Defaults: a light string (see Scenario::rope_mass_kg_per_m).
struct RopeOptions {
  static constexpr int kMinNodes = 3;
  static constexpr int kMaxNodes = 1000;
  static constexpr int kMaxSubsteps = 1000;
  static constexpr int kMaxIterations = 100;
  static constexpr double kMaxRadiusM = 1;
  static constexpr double kMaxDragCoefficient = 1e3;

  /// Nodes N including both mounts (N − 1 links of length L / (N − 1)), in
  /// [kMinNodes, kMaxNodes]. At 20 nodes the resting rope lies within 0.5 % of L of the
  /// catenary (test_rope_dynamics.cpp).
  int nodes = 20;
  /// Collision radius of the rope (m, in [0, kMaxRadiusM]): the execution monitor checks its
  /// links as capsules of this radius (conservative: the string itself is ~3 mm thick).
  double radius_m = 0.005;
  /// Linear air drag per metre of rope: each node feels −c·ℓ·v (N·s/m², in
  /// [0, kMaxDragCoefficient]), ℓ its share of the length. 1e-3 damps a swing with time constant
  /// ρ/c = 3 s at 3 g/m, a guess for the internal and viscous losses of a string.
  double linear_drag_n_s_per_m2 = 1e-3;
  /// Quadratic air drag per metre: −c·ℓ·|v|·v (N·s²/m³, in [0, kMaxDragCoefficient]); the default
  /// is ½·ρ_air·C_d·D = ½ · 1.2 kg/m³ · 1.2 · 3 mm for a cylinder across the flow.
  double quadratic_drag_n_s2_per_m3 = 2.2e-3;
  /// Compliance of each link (m/N, in [0, 1]): its stretch under tension T is compliance·T.
  /// 2e-7 m/N is a Dyneema string of EA ≈ 3e5 N at a 6 cm link; 0 makes links rigid.
  double compliance_m_per_n = 2e-7;
  /// Substeps per Step() (in [1, kMaxSubsteps]) and the Newton iterations per substep (in
  /// [1, kMaxIterations]) of the constraint solve.
  int substeps = 2;
  int max_iterations = 8;
};

/// Throws std::invalid_argument (or `v`'s thrower) naming the first bad field.
void ValidateRopeOptions(const RopeOptions& options,
                         const Validation& v = Validation("RopeOptions::"));

/// The rope as N point masses joined by N − 1 nearly inextensible links; node 0 is the mount on
/// UAV1, node N − 1 the mount on UAV2, both kinematic (set from the UAV positions). Interior
/// nodes carry ρ·ℓ, the end nodes ρ·ℓ/2 (carried by the UAVs: their weight is part of the mount
/// force). Gravity and linear + quadratic air drag act on every interior node.
///
/// Method: position-based dynamics in its SHAKE form. Each substep h predicts the nodes with
/// symplectic Euler (gravity; drag implicitly, v /= 1 + h·(c₁ + c₂|v|)·ℓ/m, unconditionally
/// stable), then solves the N − 1 link constraints |x_{k+1} − x_k| = ℓ + α·λ_k exactly for the
/// link tensions λ by Newton's method along the link directions at the start of the substep
/// (the SHAKE projection). A chain couples each link only to its neighbours, so each Newton
/// step is one tridiagonal solve, O(N), and converges in 2–3 iterations: no Gauss–Seidel
/// sweeps, hence none of their stretch that grows with N² and with mass ratios (XPBD's known
/// weakness for long chains), and the tensions λ are the constraint forces themselves (the
/// mount force is an output, not a spring estimate). Stability limits: the projection is
/// unconditionally stable for the links (no stiffness enters the step); what remains explicit is
/// the bending-free transverse wave of the chain, stable for h < 2/ω_max with
/// ω_max ≈ 2·sqrt(T/(ρℓ²)): for the default 1.2 m, 3 g/m, 20-node rope under its own weight
/// ω_max ≈ 100 rad/s, so h ≤ 20 ms; the defaults (500 Hz physics, 2 substeps: h = 1 ms) keep a
/// factor of 20 for tensions 400× larger (fast swings). As SHAKE it is symplectic and
/// time-reversible without drag: the energy oscillates by O(h²) and does not drift (tested over
/// 10 s). Beyond a taut rope (mounts further apart than L) the links stretch by compliance·T:
/// the tension grows to what the stretch demands, and the monitor reports the taut rope.
class RopeDynamics {
 public:
  /// At rest on the static catenary between p1 and p2 (world, m), length_m > 0 longer than
  /// |p1 − p2|, mass_kg_per_m > 0, g_mps2 > 0. @throws std::invalid_argument.
  RopeDynamics(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world, double length_m,
               double mass_kg_per_m, double g_mps2, const RopeOptions& options = {});

  /// Advances by dt_s > 0 with the mounts moving linearly from their current positions to
  /// p1_world, p2_world over the step (options.substeps substeps).
  void Step(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world, double dt_s);

  /// Replaces the state (tests): N positions (m) and velocities (m/s); the mounts are the first
  /// and last position.
  void SetState(const std::vector<Eigen::Vector3d>& nodes_world,
                const std::vector<Eigen::Vector3d>& velocities_mps);

  int node_count() const { return static_cast<int>(x_.size()); }
  const std::vector<Eigen::Vector3d>& nodes_world() const { return x_; }
  const std::vector<Eigen::Vector3d>& velocities_mps() const { return v_; }
  double length_m() const { return length_; }
  double link_length_m() const { return link_; }
  /// Mass of node i (kg): ρ·ℓ inside, ρ·ℓ/2 at the mounts.
  double node_mass_kg(int i) const;

  /// The force (N, world) the rope exerts on mount `end` (0: UAV1, 1: UAV2), averaged over the
  /// last Step: the end link's tension along it plus the weight of the mount's node.
  const Eigen::Vector3d& mount_force_n(int end) const { return mount_force_[end]; }
  /// Tension (N) of link k (nodes k, k + 1) in the last substep.
  double link_tension_n(int k) const { return lambda_[k]; }

  /// Kinetic energy of the interior nodes (J) with their velocities over the last substep, and
  /// their potential energy Σ m·g·z (J, zero at z = 0) at the middle of that substep, where the
  /// leapfrog's velocities live: their sum is the energy the scheme conserves to O(h²).
  double KineticEnergyJ() const;
  double PotentialEnergyJ() const;
  /// Largest |link length − ℓ| / ℓ.
  double MaxStrain() const;

 private:
  void Substep(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world, double h_s);
  // Tensions lambda_ that put x_new_ (x_pred_ moved by them over a substep h) on the links.
  void SolveLinks(double h_s);
  // Positions x_pred + h²·M⁻¹·(constraint forces of lambda_) into x_new_.
  void ApplyTensions(double h2);
  void SolveTridiagonal();

  RopeOptions options_;
  double length_, link_, mass_per_m_, g_;
  double node_mass_, inverse_mass_;
  double last_substep_s_ = 0;
  std::vector<Eigen::Vector3d> x_, v_, x_pred_, x_new_, n_;
  std::vector<double> lambda_, residual_, lower_, diag_, upper_, delta_;
  Eigen::Vector3d mount_force_[2];
};

}  // namespace tetherplan
