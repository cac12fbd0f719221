#pragma once
// The rule by which PlanRequest::threads searches race: the winner is the search that solves
// with the fewest collision queries, ties to the lower index.
//
// Why this rule: a search's query count at its solution depends only on its seed (it is the
// work, not the time, it took), so the winner does not depend on which thread the machine ran
// faster. A search can be stopped as soon as it has made more queries than the best solution so
// far without solving — it can no longer win — so the race ends about when the winner would
// have ended alone, and never cuts the winner short. Only the time limit (and cancellation)
// makes the outcome timing-dependent, as it does for a single search.

#include <atomic>
#include <cstdint>
#include <limits>

namespace tetherplan {

/// What raced searches share: the best (queries, index) solution key so far. Thread-safe.
class SearchRace {
 public:
  /// Indices are below this (they share a 64-bit key with the query count).
  static constexpr int kMaxEntrants = 256;

  /// True once a search that beats search `index`, which has made `queries` queries without
  /// solving, has solved: search `index` cannot win any more.
  bool Beaten(long queries, int index) const {
    return abandoned_.load(std::memory_order_acquire) ||
           Key(queries, index) > best_.load(std::memory_order_acquire);
  }
  /// Every search counts as beaten from now on (one of them failed: the race is off).
  void Abandon() { abandoned_.store(true, std::memory_order_release); }
  /// Search `index` solved with `queries` queries.
  void Solved(long queries, int index) {
    const std::uint64_t key = Key(queries, index);
    std::uint64_t best = best_.load(std::memory_order_acquire);
    while (key < best && !best_.compare_exchange_weak(best, key, std::memory_order_acq_rel)) {
    }
  }
  /// The winner's index (-1 while none solved).
  int Winner() const {
    const std::uint64_t best = best_.load(std::memory_order_acquire);
    return best == kNone ? -1 : static_cast<int>(best % kMaxEntrants);
  }

 private:
  static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  /// Orders by queries, then index (precondition: 0 <= index < kMaxEntrants, queries >= 0).
  static std::uint64_t Key(long queries, int index) {
    return static_cast<std::uint64_t>(queries) * kMaxEntrants + static_cast<std::uint64_t>(index);
  }

  std::atomic<std::uint64_t> best_{kNone};
  std::atomic<bool> abandoned_{false};
};

}  // namespace tetherplan
