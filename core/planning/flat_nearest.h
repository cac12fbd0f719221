#pragma once
// Nearest-neighbour search of the tree planners over FormationSpace: the states' six numbers in
// flat arrays, partitioned into small leaves with bounding boxes that bound FormationMetric from
// below, so that a query scans only the leaves that can hold its answer. Internal to
// core/planning (OMPL types).
//
// Why not GNAT (OMPL's default): for trees of a few thousand states, GNAT's pruning saves fewer
// distance evaluations than its pointer chasing, priority queues and rebuilds cost; a leaf is
// 16–32 contiguous states whose distances one vectorised loop computes. Both are exact, so they
// return the same neighbours — in the same order — whenever no two distances tie exactly (with
// continuous random samples they do not; tests/python/test_golden_paths.py replays paths bit for
// bit). On an exact tie the earlier-added state comes first, as a full scan in insertion order
// would have it: the pruning never changes a result.

#include "core/planning/formation_space.h"

#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace tetherplan {

/// out[i] = FormationMetric `metric`'s distance from `query` to the state whose components are
/// columns[k][i] (k = kCentreX … kTheta), i < n, rounded exactly as FormationSpace::distance.
/// `yaws_in_range`: every columns[kYaw][i] lies in [−π, π]; then, with the query's yaw there
/// too, the loop is branch-free and vectorised (flat_nearest.cpp).
void ScanDistances(const FormationMetric& metric, const double* const columns[6], std::size_t n,
                   const FormationState& query, bool yaws_in_range, double* out);

/// The states of a FlatNearest by insertion index, and their exact nearest-neighbour queries.
/// Results are insertion indices ordered by (distance, index), the distance rounded exactly as
/// FormationSpace::distance. States added since the last partition form a tail that every query
/// scans in full; the queries re-partition (k-d splits into leaves) when the tail outgrows an
/// eighth of the partitioned part, so an insertion costs O(log n) amortised. Not thread-safe,
/// not even its const queries (they reuse scratch buffers and re-partition): one per planner,
/// as with OMPL's own structures.
class FlatIndex {
 public:
  explicit FlatIndex(const FormationMetric& metric) : metric_(metric) {}

  std::size_t size() const { return columns_[0].size(); }
  void Clear();
  void Add(const FormationState& s);
  /// Removes the state of insertion index `index` < size(); later ones move down by one.
  void Remove(std::size_t index);

  /// The index of the state nearest `query` (the lowest index among exact ties); size() > 0.
  std::size_t Nearest(const FormationState& query) const;
  /// The min(k, size()) nearest, nearest first.
  void NearestK(const FormationState& query, std::size_t k, std::vector<std::size_t>& out) const;
  /// Those within `radius` (inclusive), nearest first.
  void NearestR(const FormationState& query, double radius, std::vector<std::size_t>& out) const;

 private:
  /// A distance and the insertion index it belongs to, ordered as results are.
  struct Hit {
    double distance;
    std::uint32_t index;
    bool operator<(const Hit& o) const {
      return distance < o.distance || (distance == o.distance && index < o.index);
    }
  };
  /// Collects hits: the best one, the best k, or all within a radius.
  struct Collector;
  /// A k-d partition of the first `partitioned` states into leaves: their components regrouped
  /// leaf by leaf, with each leaf's box.
  struct Partition {
    std::size_t partitioned = 0;
    std::array<std::vector<double>, 6> columns;
    std::vector<std::uint32_t> index;     ///< insertion index of each regrouped state
    std::vector<std::uint32_t> leaf_end;  ///< leaf l holds [leaf_end[l−1], leaf_end[l])
    /// Row 2k: the least component k of each leaf; row 2k + 1: the greatest.
    std::vector<double> boxes;
  };

  /// Whether the leaves' bounds apply to `query` (everything finite, every yaw and the
  /// query's in [−π, π]); otherwise a query scans every state.
  bool Prunable(const FormationState& query) const;
  /// Re-partitions when the tail has grown too long for a full scan (mutates only caches).
  void Refresh() const;
  void Repartition() const;
  /// Splits the states in [begin, end) of `order` along their widest component until a leaf
  /// holds at most kLeafSize; appends the leaves to partition_ in order.
  void Split(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end) const;
  void AppendLeaf(const std::vector<std::uint32_t>& order, std::size_t begin,
                  std::size_t end) const;
  /// Offers to `c` every state: the tail scanned in full, the leaves in order of their bound,
  /// skipping those whose bound exceeds the collector's.
  void Search(const FormationState& query, Collector& c) const;
  /// Offers the states [begin, end) of `columns` (indices index[i], or begin + i if null).
  void ScanInto(const double* const columns[6], const std::uint32_t* index, std::size_t begin,
                std::size_t end, const FormationState& query, bool yaws_in_range,
                Collector& c) const;
  /// bounds_[l] ≤ the distance from `query` to every state of leaf l.
  void LeafBounds(const FormationState& query) const;

  FormationMetric metric_;
  std::array<std::vector<double>, 6> columns_;  ///< FormationState components, by insertion index
  bool yaws_in_range_ = true;                   ///< every yaw in columns_ lies in [−π, π]
  bool finite_ = true;                          ///< every component in columns_ is finite
  mutable Partition partition_;                 ///< a cache of columns_, rebuilt by the queries
  mutable std::vector<double> distances_, bounds_;
  mutable std::vector<std::pair<double, std::uint32_t>> candidates_;  ///< (bound, leaf)
  mutable std::vector<Hit> hits_;
};

/// An exact nearest-neighbour structure for elements T with a `state` member holding a state of
/// FormationSpace (the tree planners' Motion*), all distances FormationMetric's. The planner's
/// distance function is not used: the metric is FormationSpace::distance by construction.
template <class T>
class FlatNearest : public ompl::NearestNeighbors<T> {
 public:
  explicit FlatNearest(const FormationMetric& metric) : index_(metric) {}

  bool reportsSortedResults() const override { return true; }
  void clear() override {
    data_.clear();
    index_.Clear();
  }
  void add(const T& data) override {
    data_.push_back(data);
    index_.Add(FromOmpl(data->state));
  }
  /// Keeps the order of the others (ties break by it).
  bool remove(const T& data) override {
    const auto it = std::find(data_.begin(), data_.end(), data);
    if (it == data_.end()) return false;
    index_.Remove(static_cast<std::size_t>(it - data_.begin()));
    data_.erase(it);
    return true;
  }
  T nearest(const T& data) const override {
    if (data_.empty()) throw ompl::Exception("FlatNearest: no elements");
    return data_[index_.Nearest(FromOmpl(data->state))];
  }
  /// The k nearest, nearest first.
  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    index_.NearestK(FromOmpl(data->state), k, found_);
    Gather(nbh);
  }
  /// Those within `radius` (inclusive), nearest first.
  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    index_.NearestR(FromOmpl(data->state), radius, found_);
    Gather(nbh);
  }
  std::size_t size() const override { return data_.size(); }
  void list(std::vector<T>& data) const override { data = data_; }

 private:
  void Gather(std::vector<T>& nbh) const {
    nbh.clear();
    for (const std::size_t i : found_) nbh.push_back(data_[i]);
  }

  std::vector<T> data_;
  FlatIndex index_;
  mutable std::vector<std::size_t> found_;
};

}  // namespace tetherplan
