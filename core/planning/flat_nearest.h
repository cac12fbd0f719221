#pragma once
// Nearest-neighbour search of the tree planners over FormationSpace: the states' six numbers in
// flat arrays, scanned in full with FormationMetric. Internal to core/planning (OMPL types).
//
// Why not GNAT (OMPL's default): for trees of a few thousand states, GNAT's pruning saves fewer
// distance evaluations than its pointer chasing, priority queues and rebuilds cost; the scan
// reads 48 contiguous bytes per state and vectorises. Both are exact, so they return the same
// neighbours — in the same order — whenever no two distances tie exactly (with continuous
// random samples they do not; tests/python/test_golden_paths.py replays paths bit for bit).
// On an exact tie the scan returns the earlier-added state.

#include "core/planning/formation_space.h"

#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <utility>
#include <vector>

namespace tetherplan {

/// out[i] = FormationMetric `metric`'s distance from `query` to the state whose components are
/// columns[k][i] (k = kCentreX … kTheta), i < n, rounded exactly as FormationSpace::distance.
/// `yaws_in_range`: every columns[kYaw][i] lies in [−π, π]; then, with the query's yaw there
/// too, the loop is branch-free and vectorised (flat_nearest.cpp).
void ScanDistances(const FormationMetric& metric, const double* const columns[6], std::size_t n,
                   const FormationState& query, bool yaws_in_range, double* out);

/// An exact nearest-neighbour structure for elements T with a `state` member holding a state of
/// FormationSpace (the tree planners' Motion*), all distances FormationMetric's. The planner's
/// distance function is not used: the metric is FormationSpace::distance by construction.
template <class T>
class FlatNearest : public ompl::NearestNeighbors<T> {
 public:
  explicit FlatNearest(const FormationMetric& metric) : metric_(metric) {}

  bool reportsSortedResults() const override { return true; }
  void clear() override {
    data_.clear();
    for (std::vector<double>& column : columns_) column.clear();
    yaws_in_range_ = true;
  }
  void add(const T& data) override {
    data_.push_back(data);
    const FormationState s = FromOmpl(data->state);
    for (int i = 0; i < 6; ++i) columns_[i].push_back(s[i]);
    yaws_in_range_ = yaws_in_range_ && std::abs(s[kYaw]) <= M_PI;
  }
  /// Keeps the order of the others (ties break by it).
  bool remove(const T& data) override {
    const auto it = std::find(data_.begin(), data_.end(), data);
    if (it == data_.end()) return false;
    const auto index = it - data_.begin();
    data_.erase(it);
    for (std::vector<double>& column : columns_) column.erase(column.begin() + index);
    return true;
  }
  T nearest(const T& data) const override {
    if (data_.empty()) throw ompl::Exception("FlatNearest: no elements");
    Scan(data);
    return data_[std::min_element(distances_.begin(), distances_.end()) - distances_.begin()];
  }
  /// The k nearest, nearest first.
  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    nbh.clear();
    if (k == 0 || data_.empty()) return;
    Scan(data);
    k = std::min(k, data_.size());
    order_.resize(data_.size());
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    std::partial_sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(k), order_.end(),
                      Closer());
    for (std::size_t i = 0; i < k; ++i) nbh.push_back(data_[order_[i]]);
  }
  /// Those within `radius` (inclusive), nearest first.
  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    nbh.clear();
    if (data_.empty()) return;
    Scan(data);
    order_.clear();
    for (std::size_t i = 0; i < data_.size(); ++i) {
      if (distances_[i] <= radius) order_.push_back(i);
    }
    std::sort(order_.begin(), order_.end(), Closer());
    for (const std::size_t i : order_) nbh.push_back(data_[i]);
  }
  std::size_t size() const override { return data_.size(); }
  void list(std::vector<T>& data) const override { data = data_; }

 private:
  /// Orders indices by distance, then by insertion.
  struct CloserIndex {
    const std::vector<double>* d;
    bool operator()(std::size_t a, std::size_t b) const {
      return (*d)[a] < (*d)[b] || ((*d)[a] == (*d)[b] && a < b);
    }
  };
  CloserIndex Closer() const { return CloserIndex{&distances_}; }

  /// distances_[i] = the metric's distance from `data` to element i.
  void Scan(const T& data) const {
    distances_.resize(data_.size());
    const double* columns[6];
    for (int i = 0; i < 6; ++i) columns[i] = columns_[i].data();
    ScanDistances(metric_, columns, data_.size(), FromOmpl(data->state), yaws_in_range_,
                  distances_.data());
  }

  FormationMetric metric_;
  std::vector<T> data_;
  std::vector<double> columns_[6];  ///< FormationState components of data_, by index
  bool yaws_in_range_ = true;       ///< every yaw in columns_ lies in [−π, π]
  mutable std::vector<double> distances_;
  mutable std::vector<std::size_t> order_;
};

}  // namespace tetherplan
