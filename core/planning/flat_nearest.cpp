// Compiled with -fno-math-errno and -fno-trapping-math (CMakeLists.txt): std::sqrt then needs no
// errno branch and the selects of the leaves' bounds may be if-converted, so the loops vectorise;
// neither flag changes a rounding, so the distances are the same bits as FormationSpace::distance
// computes.

#include "core/planning/flat_nearest.h"

#include "core/geometry/formation_segment.h"

#include <cmath>
#include <limits>
#include <numeric>

namespace tetherplan {
namespace {

constexpr std::size_t kLeafSize = 32;  ///< most states in a leaf (median splits: 16–32)
constexpr std::size_t kMinTail = 64;   ///< the tail is scanned in full up to this length
/// Leaves' bounds are scaled by this before they are compared: see LeafBounds.
constexpr double kBoundShrink = 1 - 1e-12;

/// The gap from q to [low, high]: fl(low − q) when q < low, fl(q − high) when q > high, else 0.
inline double Gap(double low, double high, double q) {
  const double below = low - q, above = q - high;
  const double gap = below > above ? below : above;
  return gap > 0 ? gap : 0.0;
}

/// out[l] ≤ FormationMetric `metric`'s distance (as ScanDistances rounds it, yaws in [−π, π])
/// from `query` to every state in box l < n: component k lies in
/// [box[2k·n + l], box[(2k + 1)·n + l]]. (One array, not twelve: GCC 12 then vectorises.)
void BoxBounds(FormationMetric metric, const double* __restrict box, std::size_t n,
               const FormationState& query, double* __restrict out) {
  const double qx = query[kCentreX], qy = query[kCentreY], qz = query[kCentreZ];
  const double qyaw = query[kYaw], qd = query[kDistance], qtheta = query[kTheta];
  const double* low = box;
  const double* high = box + n;
  for (std::size_t l = 0; l < n; ++l) {
    // A state's turn is min(t, fl(2π − t)) with t = |fl(yaw − q)|, and t lies between the yaw
    // gap and the larger |fl(edge − q)| (rounding is monotone).
    const double yaw_low = low[6 * n + l], yaw_high = high[6 * n + l];
    const double abs_low = std::abs(yaw_low - qyaw), abs_high = std::abs(yaw_high - qyaw);
    const double other = 2 * M_PI - (abs_low > abs_high ? abs_low : abs_high);
    const double nearest = Gap(yaw_low, yaw_high, qyaw);
    // Each gap is at most the state's |difference| as the scan rounds it, and the metric's
    // every operation is monotone in them: the same formula bounds the state's distance from
    // below, bit for bit. The shrink keeps it below should a compiler contract the two loops
    // into FMAs differently.
    out[l] = kBoundShrink * metric.Distance(Gap(low[l], high[l], qx),
                                            Gap(low[2 * n + l], high[2 * n + l], qy),
                                            Gap(low[4 * n + l], high[4 * n + l], qz),
                                            other < nearest ? other : nearest,
                                            Gap(low[8 * n + l], high[8 * n + l], qd),
                                            Gap(low[10 * n + l], high[10 * n + l], qtheta));
  }
}

}  // namespace

void ScanDistances(const FormationMetric& metric, const double* const columns[6], std::size_t n,
                   const FormationState& query, bool yaws_in_range, double* out) {
  const double* __restrict x = columns[kCentreX];
  const double* __restrict y = columns[kCentreY];
  const double* __restrict z = columns[kCentreZ];
  const double* __restrict yaw = columns[kYaw];
  const double* __restrict d = columns[kDistance];
  const double* __restrict theta = columns[kTheta];
  double* __restrict result = out;
  const double qx = query[kCentreX], qy = query[kCentreY], qz = query[kCentreZ];
  const double qyaw = query[kYaw], qd = query[kDistance], qtheta = query[kTheta];
  if (!yaws_in_range || !(std::abs(qyaw) <= M_PI)) {  // not all from OMPL's SO(2)
    for (std::size_t i = 0; i < n; ++i) {
      result[i] = metric.Distance(x[i] - qx, y[i] - qy, z[i] - qz, AngleDistance(qyaw, yaw[i]),
                                  d[i] - qd, theta[i] - qtheta);
    }
    return;
  }
  // Both yaws in [−π, π]: their difference δ is at most 2π, where AngleDistance's
  // δ <= π ? δ : 2π − δ equals the branch-free min(δ, 2π − δ).
  for (std::size_t i = 0; i < n; ++i) {
    const double turn = std::abs(yaw[i] - qyaw);
    const double other = 2 * M_PI - turn;
    result[i] = metric.Distance(x[i] - qx, y[i] - qy, z[i] - qz, other < turn ? other : turn,
                                d[i] - qd, theta[i] - qtheta);
  }
}

/// The best hit (k == 1 without a radius), the best k, or every hit within a radius. Limit() is
/// the largest distance a new hit may have to change the result: a leaf whose bound exceeds it
/// holds nothing to offer.
struct FlatIndex::Collector {
  enum class Mode { kBest, kBestK, kRadius } mode;
  std::size_t k = 1;
  double radius = 0;
  Hit best{std::numeric_limits<double>::infinity(), std::numeric_limits<std::uint32_t>::max()};
  std::vector<Hit>* hits = nullptr;  ///< kBestK: a max-heap; kRadius: in any order

  double Limit() const {
    switch (mode) {
      case Mode::kBest:
        return best.distance;
      case Mode::kBestK:
        return hits->size() < k ? std::numeric_limits<double>::infinity() : hits->front().distance;
      case Mode::kRadius:
        break;
    }
    return radius;
  }
  void Offer(const Hit& hit) {
    switch (mode) {
      case Mode::kBest:
        if (hit < best) best = hit;
        return;
      case Mode::kBestK:
        if (hits->size() < k) {
          hits->push_back(hit);
          std::push_heap(hits->begin(), hits->end());
        } else if (hit < hits->front()) {
          std::pop_heap(hits->begin(), hits->end());
          hits->back() = hit;
          std::push_heap(hits->begin(), hits->end());
        }
        return;
      case Mode::kRadius:
        if (hit.distance <= radius) hits->push_back(hit);
        return;
    }
  }
};

void FlatIndex::Clear() {
  for (std::vector<double>& column : columns_) column.clear();
  yaws_in_range_ = true;
  finite_ = true;
  partition_ = Partition{};
}

void FlatIndex::Add(const FormationState& s) {
  for (int i = 0; i < 6; ++i) columns_[i].push_back(s[i]);
  yaws_in_range_ = yaws_in_range_ && std::abs(s[kYaw]) <= M_PI;
  finite_ = finite_ && s.allFinite();
}

void FlatIndex::Remove(std::size_t index) {
  for (std::vector<double>& column : columns_) {
    column.erase(column.begin() + static_cast<std::ptrdiff_t>(index));
  }
  // Indices moved: the next query re-partitions (once for a run of removals).
  partition_ = Partition{};
}

std::size_t FlatIndex::Nearest(const FormationState& query) const {
  Collector c{Collector::Mode::kBest};
  Search(query, c);
  return c.best.index < size() ? c.best.index : 0;  // 0 when every distance is NaN
}

void FlatIndex::NearestK(const FormationState& query, std::size_t k,
                         std::vector<std::size_t>& out) const {
  out.clear();
  if (k == 0 || size() == 0) return;
  hits_.clear();
  Collector c{Collector::Mode::kBestK};
  c.k = k;
  c.hits = &hits_;
  Search(query, c);
  std::sort_heap(hits_.begin(), hits_.end());
  for (const Hit& hit : hits_) out.push_back(hit.index);
}

void FlatIndex::NearestR(const FormationState& query, double radius,
                         std::vector<std::size_t>& out) const {
  out.clear();
  if (size() == 0) return;
  hits_.clear();
  Collector c{Collector::Mode::kRadius};
  c.radius = radius;
  c.hits = &hits_;
  Search(query, c);
  std::sort(hits_.begin(), hits_.end());
  for (const Hit& hit : hits_) out.push_back(hit.index);
}

bool FlatIndex::Prunable(const FormationState& query) const {
  return yaws_in_range_ && finite_ && std::abs(query[kYaw]) <= M_PI && query.allFinite();
}

void FlatIndex::Refresh() const {
  if (!yaws_in_range_ || !finite_) return;  // no bounds for the leaves: queries scan in full
  const std::size_t tail = size() - partition_.partitioned;
  if (tail > std::max(kMinTail, partition_.partitioned / 8)) Repartition();
}

void FlatIndex::Repartition() const {
  Partition& p = partition_;
  for (std::vector<double>& column : p.columns) column.clear();
  p.index.clear();
  p.leaf_end.clear();
  std::vector<std::uint32_t> order(size());
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  Split(order, 0, order.size());
  p.partitioned = size();
  const std::size_t leaves = p.leaf_end.size();
  p.boxes.resize(12 * leaves);
  std::uint32_t begin = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    for (int k = 0; k < 6; ++k) {
      const auto [low, high] =
          std::minmax_element(p.columns[k].begin() + begin, p.columns[k].begin() + p.leaf_end[l]);
      p.boxes[2 * k * leaves + l] = *low;
      p.boxes[(2 * k + 1) * leaves + l] = *high;
    }
    begin = p.leaf_end[l];
  }
}

void FlatIndex::Split(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end) const {
  if (end - begin <= kLeafSize) {
    AppendLeaf(order, begin, end);
    return;
  }
  // The widest component in metres of the metric (yaw and θ count d_max/2 per rad, d its weight),
  // judged from at most about 64 of the states: any choice keeps the search exact.
  const double weight[6] = {1, 1, 1, metric_.half_dmax, metric_.distance_weight, metric_.half_dmax};
  const std::size_t stride = std::max<std::size_t>(1, (end - begin) / 64);
  int widest = 0;
  double widest_m = -1;
  for (int k = 0; k < 6; ++k) {
    const std::vector<double>& column = columns_[k];
    double low = column[order[begin]], high = low;
    for (std::size_t i = begin + stride; i < end; i += stride) {
      low = std::min(low, column[order[i]]);
      high = std::max(high, column[order[i]]);
    }
    if (weight[k] * (high - low) > widest_m) {
      widest = k;
      widest_m = weight[k] * (high - low);
    }
  }
  const std::vector<double>& column = columns_[widest];
  const std::size_t mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(begin),
                   order.begin() + static_cast<std::ptrdiff_t>(mid),
                   order.begin() + static_cast<std::ptrdiff_t>(end),
                   [&column](std::uint32_t a, std::uint32_t b) { return column[a] < column[b]; });
  Split(order, begin, mid);
  Split(order, mid, end);
}

void FlatIndex::AppendLeaf(const std::vector<std::uint32_t>& order, std::size_t begin,
                           std::size_t end) const {
  Partition& p = partition_;
  for (int k = 0; k < 6; ++k) {
    for (std::size_t i = begin; i < end; ++i) p.columns[k].push_back(columns_[k][order[i]]);
  }
  p.index.insert(p.index.end(), order.begin() + static_cast<std::ptrdiff_t>(begin),
                 order.begin() + static_cast<std::ptrdiff_t>(end));
  p.leaf_end.push_back(static_cast<std::uint32_t>(p.index.size()));
}

void FlatIndex::Search(const FormationState& query, Collector& c) const {
  Refresh();
  const bool prunable = Prunable(query);
  const double* tail[6];
  for (int k = 0; k < 6; ++k) tail[k] = columns_[k].data();
  ScanInto(tail, nullptr, prunable ? partition_.partitioned : 0, size(), query, yaws_in_range_, c);
  const Partition& p = partition_;
  if (!prunable || p.leaf_end.empty()) return;
  const double* columns[6];
  for (int k = 0; k < 6; ++k) columns[k] = p.columns[k].data();
  const auto scan_leaf = [&](std::size_t l) {
    ScanInto(columns, p.index.data(), l == 0 ? 0 : p.leaf_end[l - 1], p.leaf_end[l], query, true,
             c);
  };
  LeafBounds(query);
  // The leaf of least bound first: it most likely holds the answer, which then prunes the rest.
  const std::size_t first =
      static_cast<std::size_t>(std::min_element(bounds_.begin(), bounds_.end()) - bounds_.begin());
  if (bounds_[first] <= c.Limit()) scan_leaf(first);
  candidates_.clear();
  for (std::size_t l = 0; l < bounds_.size(); ++l) {
    if (l != first && bounds_[l] <= c.Limit()) {
      candidates_.emplace_back(bounds_[l], static_cast<std::uint32_t>(l));
    }
  }
  std::sort(candidates_.begin(), candidates_.end());
  for (const auto& [bound, leaf] : candidates_) {
    if (bound > c.Limit()) break;  // an equal bound may still hide an earlier-added tie
    scan_leaf(leaf);
  }
}

void FlatIndex::ScanInto(const double* const columns[6], const std::uint32_t* index,
                         std::size_t begin, std::size_t end, const FormationState& query,
                         bool yaws_in_range, Collector& c) const {
  if (begin >= end) return;
  const std::size_t n = end - begin;
  distances_.resize(std::max(distances_.size(), n));
  const double* from[6];
  for (int k = 0; k < 6; ++k) from[k] = columns[k] + begin;
  ScanDistances(metric_, from, n, query, yaws_in_range, distances_.data());
  const double* d = distances_.data();
  double limit = c.Limit();
  for (std::size_t i = 0; i < n; ++i) {
    if (d[i] <= limit) {  // rarely: no dependency chain through the other iterations
      c.Offer({d[i], index != nullptr ? index[begin + i] : static_cast<std::uint32_t>(begin + i)});
      limit = c.Limit();
    }
  }
}

void FlatIndex::LeafBounds(const FormationState& query) const {
  bounds_.resize(partition_.leaf_end.size());
  BoxBounds(metric_, partition_.boxes.data(), bounds_.size(), query, bounds_.data());
}

}  // namespace tetherplan
