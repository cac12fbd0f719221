#include "core/planning/motion_check.h"

#include "core/geometry/catenary.h"
#include "core/geometry/formation_segment.h"
#include "core/util/validation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tetherplan {
namespace {

/// Intervals of fewer samples are checked sample by sample: a grown query there saves little.
constexpr int kMinGrowSamples = 3;
/// Largest growth margin tried (m) beyond the clearance: a grown query then covers about 0.2 m
/// of motion around its sample. Larger margins reach obstacles the motion never comes near. On
/// inclined_hole (rrt, 100 seeds) 0.1 and 0.2 m gave the same median, 0.05 m was 8 % slower.
constexpr double kMaxMarginM = 0.1;
/// Margin asked for: the overhang of the interval's ends over the anchor times this, plus
/// kMarginPadM, so that interior samples (which overhang about as much) are covered as well.
constexpr double kMarginSlack = 1.1;
constexpr double kMarginPadM = 1e-3;
/// After a grown query fails at a margin below this many resolutions, the sub-intervals are
/// checked sample by sample: the motion runs that close to an obstacle.
constexpr double kRetryMarginResolutions = 3;
/// Relative slack for rounding: a certified overhang is below margin·(1 − kRoundingSlack).
constexpr double kRoundingSlack = 1e-9;

}  // namespace

MotionChecker::MotionChecker(const Scene& scene, double resolution_m, double clearance_m)
    : scene_(scene), resolution_m_(resolution_m), clearance_m_(clearance_m), scratch_(scene) {
  const Validation v("MotionChecker: ");
  v.Positive(resolution_m, "resolution_m");
  v.NonNegative(clearance_m, "clearance_m");
  anchor_support_.resize(scene.body().params().directions);
  anchor_normal_.resize(scene.body().params().directions);
  probe_support_.resize(scene.body().params().directions);
}

void MotionChecker::ExemptEnd(const FormationState& state) { exempt_.push_back(state); }

FormationState MotionChecker::Sample(int k) const {
  return k == n_ ? b_ : Interpolate(a_, b_, double(k) / n_);
}

double MotionChecker::ClearanceFor(int k) const {
  return k == n_ && end_exempt_ ? 0.0 : clearance_m_;
}

void MotionChecker::Begin(const FormationState& a, const FormationState& b) {
  a_ = a;
  b_ = b;
  n_ = SegmentCount(a, b, scene_.scenario().rope_length_m, resolution_m_);
  end_exempt_ = std::find(exempt_.begin(), exempt_.end(), b) != exempt_.end();
}

bool MotionChecker::SetAnchor(int mid) {
  const BodyBuilder& body = scene_.body();
  const FormationState anchor = Sample(mid);
  if (!anchor.allFinite() || body.Supports(anchor, anchor_support_.data()) != CatenaryError::kOk) {
    return false;
  }
  for (int k = 0; k < body.params().directions; ++k) {
    anchor_normal_[k] = body.SupportNormal(k, anchor[kTheta]);
  }
  anchor_centre_ = anchor.head<3>();
  anchor_yaw_ = anchor[kYaw];
  anchor_theta_ = anchor[kTheta];
  anchor_cos_yaw_ = std::cos(anchor[kYaw]);
  anchor_sin_yaw_ = std::sin(anchor[kYaw]);
  return true;
}

// Why this bounds: the anchor's body grown by g is the intersection of K + 2 half-spaces, the
// K support lines of its profile pushed out by g (normals N_j = n_u·e_u + n_w·e_z in the
// anchor's frame) and its two faces across the plane pushed out by g. Sample k's grown body B
// lies in a half-space {x : N·x ≤ o} iff its support value h_B(N) ≤ o, so the least g is
// max(0, max over the K + 2 normals of h_B(N) − the ungrown offset). B is the sample's grown
// profile P (in the sample's plane, at its centre c and yaw ψ) extruded by ±t across it, so
//   h_B(N) = N·c + h_P(N·e_u(ψ), N·e_z) + t·|N·e_across(ψ)|
// exactly (a product of convex sets in orthogonal directions), and h_P is bounded from above,
// exactly up to rounding, by BodyBuilder::SupportBound from the sample's support values. So the
// returned value is never below the true overhang: certification stays sound.
double MotionChecker::Overhang(int k) {
  const BodyBuilder& body = scene_.body();
  const FormationState s = Sample(k);
  if (!s.allFinite() || body.Supports(s, probe_support_.data()) != CatenaryError::kOk) {
    return std::numeric_limits<double>::infinity();
  }
  const double grow = ClearanceFor(k);
  const double across = body.half_thickness_m() + grow;
  const double turn = s[kYaw] - anchor_yaw_;
  const double cos_turn = std::cos(turn), sin_turn = std::sin(turn);
  const double cos_theta = std::cos(s[kTheta]), sin_theta = std::sin(s[kTheta]);
  // m in the sample's (u, w) frame, turned by −θ into the table frame of SupportBound.
  auto turned = [&](double m_u, double m_w) {
    return Eigen::Vector2d(cos_theta * m_u + sin_theta * m_w, -sin_theta * m_u + cos_theta * m_w);
  };
  const Eigen::Vector3d offset = s.head<3>() - anchor_centre_;
  const double off_u = anchor_cos_yaw_ * offset.x() + anchor_sin_yaw_ * offset.y();
  const double off_y = -anchor_sin_yaw_ * offset.x() + anchor_cos_yaw_ * offset.y();
  const double off_w = offset.z();
  const int k_count = body.params().directions;
  const double step = 2 * M_PI / k_count;
  // The cone of the first normal, about j + (θ_anchor − θ) / step; the walk corrects the rest.
  int cone = static_cast<int>(std::floor((anchor_theta_ - s[kTheta]) / step));
  double over = 0;
  for (int j = 0; j < k_count; ++j) {
    const Eigen::Vector2d& n = anchor_normal_[j];
    const double h =
        body.SupportBound(probe_support_.data(), grow, turned(n.x() * cos_turn, n.y()), &cone);
    over = std::max(over, n.x() * off_u + n.y() * off_w + h + across * std::abs(n.x() * sin_turn) -
                              anchor_support_[j]);
    ++cone;
  }
  // The faces across the anchor's plane, normals ±e_across(ψ_anchor).
  for (const double sign : {1.0, -1.0}) {
    cone = static_cast<int>(std::floor(((sign * sin_turn >= 0 ? 0 : M_PI) - s[kTheta]) / step));
    const double h =
        body.SupportBound(probe_support_.data(), grow, turned(sign * sin_turn, 0), &cone);
    over = std::max(over, sign * off_y + h + across * std::abs(cos_turn) - body.half_thickness_m());
  }
  return over;
}

int MotionChecker::Decide(int lo, int hi, bool ordered, bool may_grow, StateRule* rule) {
  if (lo > hi) return 0;
  const int mid = lo + (hi - lo) / 2;
  const FormationState anchor = Sample(mid);
  double radius = 0;
  bool grow_below = may_grow;
  // The ends' overhangs, kept for the sweep below (which would compute them again).
  double need_lo = -1, need_hi = -1;
  if (may_grow && hi - lo + 1 >= kMinGrowSamples && SetAnchor(mid)) {
    need_lo = Overhang(lo);
    need_hi = Overhang(hi);
    const double need = std::max(need_lo, need_hi);
    const double margin = std::max(
        ClearanceFor(mid), std::min(kMaxMarginM + clearance_m_, kMarginSlack * need + kMarginPadM));
    if (scene_.CheckWithMargin(anchor, margin, &scratch_) == StateRule::kValid) {
      radius = margin;
    } else if (margin < kRetryMarginResolutions * resolution_m_ + clearance_m_) {
      grow_below = false;
    }
  }
  int left_end = mid - 1, right_begin = mid + 1;
  if (radius > 0) {
    // The anchor set above holds until the recursion below.
    const double certified = radius * (1 - kRoundingSlack);
    auto covered = [&](int k) {
      const double known = k == lo ? need_lo : k == hi ? need_hi : -1;
      return (known >= 0 ? known : Overhang(k)) < certified;
    };
    for (; left_end >= lo && covered(left_end); --left_end) ++certified_;
    for (; right_begin <= hi && covered(right_begin); ++right_begin) ++certified_;
  } else if (const StateRule r = scene_.CheckWithMargin(anchor, ClearanceFor(mid), &scratch_);
             r != StateRule::kValid) {
    if (ordered) {
      if (const int earlier = Decide(lo, mid - 1, ordered, grow_below, rule)) return earlier;
    }
    *rule = r;
    return mid;
  }
  if (const int found = Decide(lo, left_end, ordered, grow_below, rule)) return found;
  return Decide(right_begin, hi, ordered, grow_below, rule);
}

MotionChecker::Verdict MotionChecker::FirstInvalid(const FormationState& a,
                                                   const FormationState& b) {
  Begin(a, b);
  Verdict verdict;
  verdict.samples = n_;
  if (scene_.CheckRules(a) != StateRule::kValid || scene_.CheckRules(b) != StateRule::kValid) {
    // The rules need not hold between the ends: no certification, every sample in turn.
    for (int k = 1; k <= n_; ++k) {
      if (const StateRule r = scene_.CheckWithMargin(Sample(k), ClearanceFor(k), &scratch_);
          r != StateRule::kValid) {
        verdict.first_invalid = k;
        verdict.rule = r;
        return verdict;
      }
    }
    return verdict;
  }
  verdict.first_invalid = Decide(1, n_, /*ordered=*/true, /*may_grow=*/true, &verdict.rule);
  return verdict;
}

bool MotionChecker::IsValid(const FormationState& a, const FormationState& b) {
  Begin(a, b);
  if (scene_.CheckWithMargin(b, ClearanceFor(n_), &scratch_) != StateRule::kValid) return false;
  if (scene_.CheckRules(a) != StateRule::kValid) {
    for (int k = 1; k < n_; ++k) {
      if (scene_.CheckWithMargin(Sample(k), clearance_m_, &scratch_) != StateRule::kValid)
        return false;
    }
    return true;
  }
  StateRule rule;
  return Decide(1, n_ - 1, /*ordered=*/false, /*may_grow=*/true, &rule) == 0;
}

}  // namespace tetherplan
