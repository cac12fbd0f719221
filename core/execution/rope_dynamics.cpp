#include "core/execution/rope_dynamics.h"

#include "core/geometry/catenary.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tetherplan {

void ValidateRopeOptions(const RopeOptions& o, const Validation& v) {
  v.IntInRange(o.nodes, RopeOptions::kMinNodes, RopeOptions::kMaxNodes, "nodes");
  v.InRange(o.radius_m, 0.0, RopeOptions::kMaxRadiusM, "radius_m");
  v.InRange(o.linear_drag_n_s_per_m2, 0.0, RopeOptions::kMaxDragCoefficient,
            "linear_drag_n_s_per_m2");
  v.InRange(o.quadratic_drag_n_s2_per_m3, 0.0, RopeOptions::kMaxDragCoefficient,
            "quadratic_drag_n_s2_per_m3");
  v.InRange(o.compliance_m_per_n, 0.0, 1.0, "compliance_m_per_n");
  v.IntInRange(o.substeps, 1, RopeOptions::kMaxSubsteps, "substeps");
  v.IntInRange(o.max_iterations, 1, RopeOptions::kMaxIterations, "max_iterations");
}

RopeDynamics::RopeDynamics(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                           double length_m, double mass_kg_per_m, double g_mps2,
                           const RopeOptions& options)
    : options_(options), length_(length_m), mass_per_m_(mass_kg_per_m), g_(g_mps2) {
  ValidateRopeOptions(options);
  const Validation v("RopeDynamics::");
  v.Positive(mass_kg_per_m, "mass_kg_per_m");
  v.Positive(g_mps2, "g_mps2");
  const Catenary rope = Catenary::SolveOrThrow(p1_world, p2_world, length_m);
  const int n = options.nodes;
  link_ = length_m / (n - 1);
  node_mass_ = mass_kg_per_m * link_;
  inverse_mass_ = 1.0 / node_mass_;
  x_ = rope.Sample(n);
  v_.assign(n, Eigen::Vector3d::Zero());
  x_pred_ = x_;
  x_new_ = x_;
  n_.assign(n - 1, Eigen::Vector3d::UnitX());
  for (std::vector<double>* a : {&lambda_, &residual_, &lower_, &diag_, &upper_, &delta_}) {
    a->assign(n - 1, 0.0);
  }
  mount_force_[0] = mount_force_[1] = Eigen::Vector3d::Zero();
  // The catenary's chords are a little shorter than the links: project the nodes onto the
  // constraints once (no velocity), or the first substep would turn the correction into speed.
  for (int k = 0; k + 1 < n; ++k) n_[k] = (x_[k + 1] - x_[k]).normalized();
  SolveLinks(1.0);
  x_.swap(x_new_);
  std::fill(lambda_.begin(), lambda_.end(), 0.0);
}

double RopeDynamics::node_mass_kg(int i) const {
  return (i == 0 || i == node_count() - 1) ? 0.5 * node_mass_ : node_mass_;
}

void RopeDynamics::SetState(const std::vector<Eigen::Vector3d>& nodes_world,
                            const std::vector<Eigen::Vector3d>& velocities_mps) {
  if (nodes_world.size() != x_.size() || velocities_mps.size() != x_.size()) {
    throw std::invalid_argument("RopeDynamics::SetState: expected " + std::to_string(x_.size()) +
                                " nodes and velocities");
  }
  x_ = nodes_world;
  v_ = velocities_mps;
}

void RopeDynamics::Step(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                        double dt_s) {
  const Eigen::Vector3d p1_start = x_.front(), p2_start = x_.back();
  const int substeps = options_.substeps;
  const double h = dt_s / substeps;
  Eigen::Vector3d force_sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int s = 1; s <= substeps; ++s) {
    const double f = static_cast<double>(s) / substeps;
    Substep(p1_start + f * (p1_world - p1_start), p2_start + f * (p2_world - p2_start), h);
    force_sum[0] += lambda_.front() * n_.front();
    force_sum[1] -= lambda_.back() * n_.back();
  }
  const Eigen::Vector3d end_weight(0, 0, -0.5 * node_mass_ * g_);
  for (int e = 0; e < 2; ++e) mount_force_[e] = force_sum[e] / substeps + end_weight;
}

void RopeDynamics::Substep(const Eigen::Vector3d& p1_world, const Eigen::Vector3d& p2_world,
                           double h) {
  const int n = node_count();
  const int links = n - 1;
  for (int k = 0; k < links; ++k) {
    const Eigen::Vector3d d = x_[k + 1] - x_[k];
    const double len = d.norm();
    if (len > 1e-12 * link_) n_[k] = d / len;  // else keep the last direction
  }
  // Prediction: drag implicitly on the velocity (a factor in (0, 1]: never adds energy, and
  // none at rest, so that a hanging rope carries its full weight), then gravity.
  const double drag_lin = options_.linear_drag_n_s_per_m2 * link_ * inverse_mass_ * h;
  const double drag_quad = options_.quadratic_drag_n_s2_per_m3 * link_ * inverse_mass_ * h;
  for (int i = 1; i < links; ++i) {
    v_[i] /= 1.0 + drag_lin + drag_quad * v_[i].norm();
    v_[i].z() -= h * g_;
    x_pred_[i] = x_[i] + h * v_[i];
  }
  x_pred_.front() = p1_world;
  x_pred_.back() = p2_world;
  SolveLinks(h);
  for (int i = 1; i < links; ++i) v_[i] = (x_new_[i] - x_[i]) / h;
  v_.front() = (p1_world - x_.front()) / h;
  v_.back() = (p2_world - x_.back()) / h;
  x_.swap(x_new_);
  last_substep_s_ = h;
}

void RopeDynamics::SolveLinks(double h) {
  // Newton on the link constraints |x_{k+1} − x_k| − ℓ − α·λ_k = 0 along the directions n_,
  // warm-started from the last substep's tensions.
  const int links = node_count() - 1;
  const double h2 = h * h;
  const double alpha = options_.compliance_m_per_n;
  const double tolerance = 1e-10 * link_;
  for (int iteration = 0; iteration <= options_.max_iterations; ++iteration) {
    ApplyTensions(h2);
    double worst = 0;
    for (int k = 0; k < links; ++k) {
      const Eigen::Vector3d d = x_new_[k + 1] - x_new_[k];
      const double len = d.norm();
      residual_[k] = len - link_ - alpha * lambda_[k];
      worst = std::max(worst, std::abs(residual_[k]));
      const Eigen::Vector3d e = len > 0 ? Eigen::Vector3d(d / len) : n_[k];
      const double w_k = (k == 0) ? 0.0 : inverse_mass_;
      const double w_k1 = (k + 1 == links) ? 0.0 : inverse_mass_;
      diag_[k] = -h2 * (w_k + w_k1) * e.dot(n_[k]) - alpha;
      lower_[k] = k > 0 ? h2 * w_k * e.dot(n_[k - 1]) : 0.0;
      upper_[k] = k + 1 < links ? h2 * w_k1 * e.dot(n_[k + 1]) : 0.0;
    }
    if (worst <= tolerance || iteration == options_.max_iterations) break;
    SolveTridiagonal();
    for (int k = 0; k < links; ++k) lambda_[k] += delta_[k];
  }
}

void RopeDynamics::ApplyTensions(double h2) {
  const int links = node_count() - 1;
  x_new_.front() = x_pred_.front();
  x_new_.back() = x_pred_.back();
  for (int i = 1; i < links; ++i) {
    x_new_[i] =
        x_pred_[i] + (h2 * inverse_mass_) * (lambda_[i] * n_[i] - lambda_[i - 1] * n_[i - 1]);
  }
}

void RopeDynamics::SolveTridiagonal() {
  // Thomas algorithm on lower·δ_{k−1} + diag·δ_k + upper·δ_{k+1} = −residual; the matrix is
  // diagonally dominant for a chain whose neighbouring links turn by less than 60°.
  const int m = node_count() - 1;
  std::vector<double>& c = upper_;  // overwritten by the forward sweep
  std::vector<double>& d = delta_;
  double beta = diag_[0];
  d[0] = -residual_[0] / beta;
  for (int k = 1; k < m; ++k) {
    c[k - 1] /= beta;
    beta = diag_[k] - lower_[k] * c[k - 1];
    d[k] = (-residual_[k] - lower_[k] * d[k - 1]) / beta;
  }
  for (int k = m - 2; k >= 0; --k) d[k] -= c[k] * d[k + 1];
}

double RopeDynamics::KineticEnergyJ() const {
  double sum = 0;
  for (int i = 1; i + 1 < node_count(); ++i) sum += v_[i].squaredNorm();
  return 0.5 * node_mass_ * sum;
}

double RopeDynamics::PotentialEnergyJ() const {
  double sum = 0;
  for (int i = 1; i + 1 < node_count(); ++i) sum += x_[i].z() - 0.5 * last_substep_s_ * v_[i].z();
  return node_mass_ * g_ * sum;
}

double RopeDynamics::MaxStrain() const {
  double worst = 0;
  for (int k = 0; k + 1 < node_count(); ++k) {
    worst = std::max(worst, std::abs((x_[k + 1] - x_[k]).norm() - link_) / link_);
  }
  return worst;
}

}  // namespace tetherplan
