// Tests for core/planning/flat_nearest: FlatNearest against a brute-force oracle that computes
// FormationSpace::distance to every state in insertion order and orders by (distance, insertion
// index) — the answers must be the same elements in the same order, whatever the pruning does.
// Trees of several sizes (queries interleaved with insertion, so that the partition is rebuilt
// under them), random walks like RRT's across yaw ±π, lattices full of exact ties, duplicates,
// removals, and yaws outside [−π, π]. Fixed seeds.

#include "core/planning/flat_nearest.h"

#include "core/geometry/formation_segment.h"

#include <ompl/base/spaces/SO2StateSpace.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

namespace tetherplan {
namespace {

namespace ob = ompl::base;

/// A tree node as the planners' Motion: FlatNearest reads `state`.
struct Node {
  ob::State* state;
};

class FlatNearestTest : public ::testing::Test {
 protected:
  FlatNearestTest() {
    SpaceParams params;
    params.bounds_min = Eigen::Vector3d(-2, -1, 0);
    params.bounds_max = Eigen::Vector3d(2, 1, 2);
    params.distance_weight = DistanceWeight(params.limits, 1.2);
    space_ = std::make_shared<FormationSpace>(params);
  }
  ~FlatNearestTest() override {
    for (Node* node : owned_) {
      space_->freeState(node->state);
      delete node;
    }
  }

  /// A node at `s`, its yaw stored as given (no wrapping, so that −π stays −π).
  Node* Make(const FormationState& s) {
    Node* node = new Node{space_->allocState()};
    owned_.push_back(node);
    ToOmpl(s, node->state);
    node->state->as<ob::CompoundState>()->as<ob::SO2StateSpace::StateType>(1)->value = s[kYaw];
    return node;
  }
  FormationState Uniform(std::mt19937& rng) const {
    std::uniform_real_distribution<double> u(0, 1);
    const FormationLimits limits;
    FormationState s;
    s << -2 + 4 * u(rng), -1 + 2 * u(rng), 2 * u(rng), -M_PI + 2 * M_PI * u(rng),
        limits.distance_min_m + (limits.distance_max_m - limits.distance_min_m) * u(rng),
        limits.theta_min_rad + (limits.theta_max_rad - limits.theta_min_rad) * u(rng);
    return s;
  }
  /// A step of up to `reach` from `from` per component, yaw wrapped: an RRT-like tree.
  static FormationState Near(const FormationState& from, double reach, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-reach, reach);
    FormationState s = from;
    for (int k = 0; k < 6; ++k) s[k] += u(rng);
    s[kYaw] = WrapAngle(s[kYaw]);
    return s;
  }

  /// Checks nearest, nearestK and nearestR of `nn` (holding `nodes` in insertion order) at
  /// `query` against the oracle.
  void ExpectOracle(const FlatNearest<Node*>& nn, const std::vector<Node*>& nodes,
                    Node* query) const {
    ASSERT_EQ(nn.size(), nodes.size());
    std::vector<double> d(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      d[i] = space_->distance(query->state, nodes[i]->state);
    }
    std::vector<std::size_t> order(nodes.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&d](std::size_t a, std::size_t b) { return d[a] < d[b]; });
    ASSERT_EQ(nn.nearest(query), nodes[order[0]]);
    std::vector<Node*> got;
    for (const std::size_t k :
         {std::size_t{1}, std::size_t{3}, std::size_t{17}, nodes.size() + 2}) {
      nn.nearestK(query, k, got);
      const std::size_t m = std::min(k, nodes.size());
      ASSERT_EQ(got.size(), m) << "k " << k;
      for (std::size_t i = 0; i < m; ++i) ASSERT_EQ(got[i], nodes[order[i]]) << "k " << k;
    }
    // Radii exactly at a distance (inclusive) and between distances.
    for (const std::size_t rank : {std::size_t{0}, std::size_t{9}, nodes.size() / 3}) {
      if (rank >= nodes.size()) continue;
      for (const double radius : {d[order[rank]], 0.5 * (d[order[rank]] + d[order.back()])}) {
        nn.nearestR(query, radius, got);
        const std::size_t m = static_cast<std::size_t>(
            std::upper_bound(order.begin(), order.end(), radius,
                             [&d](double r, std::size_t i) { return r < d[i]; }) -
            order.begin());
        ASSERT_EQ(got.size(), m) << "radius " << radius;
        for (std::size_t i = 0; i < m; ++i) ASSERT_EQ(got[i], nodes[order[i]]);
      }
    }
  }

  std::shared_ptr<FormationSpace> space_;
  std::vector<Node*> owned_;
};

TEST_F(FlatNearestTest, MatchesTheOracleOnUniformTreesWhileTheyGrow) {
  std::mt19937 rng(14);
  for (const std::size_t n : {1, 2, 63, 65, 130, 700, 4000}) {
    FlatNearest<Node*> nn(space_->metric());
    std::vector<Node*> nodes;
    std::size_t next_check = 1;
    while (nodes.size() < n) {
      nodes.push_back(Make(Uniform(rng)));
      nn.add(nodes.back());
      if (nodes.size() == next_check || nodes.size() == n) {
        for (int q = 0; q < 20; ++q) ExpectOracle(nn, nodes, Make(Uniform(rng)));
        next_check = next_check * 3 / 2 + 1;
      }
    }
  }
}

TEST_F(FlatNearestTest, MatchesTheOracleOnRandomWalksAcrossYawPi) {
  std::mt19937 rng(15);
  for (const double reach : {0.05, 0.3}) {
    FlatNearest<Node*> nn(space_->metric());
    std::vector<Node*> nodes;
    FormationState root = Uniform(rng);
    root[kYaw] = M_PI - 0.01;  // the walk crosses ±π at once
    nodes.push_back(Make(root));
    nn.add(nodes.back());
    while (nodes.size() < 3000) {
      const Node* from =
          nodes[std::uniform_int_distribution<std::size_t>(0, nodes.size() - 1)(rng)];
      nodes.push_back(Make(Near(FromOmpl(from->state), reach, rng)));
      nn.add(nodes.back());
      if (nodes.size() % 500 == 0) {
        for (int q = 0; q < 40; ++q) {
          // Queries near the tree (often across ±π from their neighbour) and far from it.
          const Node* at =
              nodes[std::uniform_int_distribution<std::size_t>(0, nodes.size() - 1)(rng)];
          ExpectOracle(nn, nodes,
                       Make(q % 4 == 0 ? Uniform(rng) : Near(FromOmpl(at->state), reach, rng)));
        }
      }
    }
  }
}

TEST_F(FlatNearestTest, BreaksExactTiesByInsertionOnALattice) {
  // Coarse lattice values (exact in binary but for the yaws) make many distances tie exactly;
  // yaw ±π are the same angle and tie at distance 0.
  std::mt19937 rng(16);
  std::uniform_int_distribution<int> step(0, 4);
  const double yaws[] = {-M_PI, -M_PI / 2, 0, M_PI / 2, M_PI};
  auto lattice = [&] {
    FormationState s;
    s << -2 + step(rng), -1 + 0.5 * step(rng), 0.5 * step(rng), yaws[step(rng)],
        0.3 + 0.125 * step(rng), -0.5 + 0.25 * step(rng);
    return s;
  };
  FlatNearest<Node*> nn(space_->metric());
  std::vector<Node*> nodes;
  for (int i = 0; i < 2500; ++i) {
    nodes.push_back(Make(lattice()));
    nn.add(nodes.back());
  }
  for (int q = 0; q < 150; ++q) ExpectOracle(nn, nodes, Make(lattice()));
}

TEST_F(FlatNearestTest, ReturnsTheFirstOfDuplicates) {
  std::mt19937 rng(17);
  std::vector<FormationState> distinct;
  for (int i = 0; i < 5; ++i) distinct.push_back(Uniform(rng));
  FlatNearest<Node*> nn(space_->metric());
  std::vector<Node*> nodes;
  for (int i = 0; i < 1500; ++i) {
    nodes.push_back(Make(distinct[static_cast<std::size_t>(i) % distinct.size()]));
    nn.add(nodes.back());
  }
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    Node* query = Make(distinct[i]);
    EXPECT_EQ(nn.nearest(query), nodes[i]);
    ExpectOracle(nn, nodes, query);
  }
  for (int q = 0; q < 20; ++q) ExpectOracle(nn, nodes, Make(Uniform(rng)));
}

TEST_F(FlatNearestTest, MatchesTheOracleAfterRemovalsAndClear) {
  std::mt19937 rng(18);
  FlatNearest<Node*> nn(space_->metric());
  std::vector<Node*> nodes;
  for (int i = 0; i < 2000; ++i) {
    nodes.push_back(Make(Uniform(rng)));
    nn.add(nodes.back());
  }
  ExpectOracle(nn, nodes, Make(Uniform(rng)));  // partitions
  for (int i = 0; i < 600; ++i) {
    const std::size_t at = std::uniform_int_distribution<std::size_t>(0, nodes.size() - 1)(rng);
    ASSERT_TRUE(nn.remove(nodes[at]));
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(at));
    if (i % 150 == 0) ExpectOracle(nn, nodes, Make(Uniform(rng)));
  }
  EXPECT_FALSE(nn.remove(Make(Uniform(rng))));
  for (int q = 0; q < 20; ++q) ExpectOracle(nn, nodes, Make(Uniform(rng)));
  for (int i = 0; i < 500; ++i) {
    nodes.push_back(Make(Uniform(rng)));
    nn.add(nodes.back());
  }
  for (int q = 0; q < 20; ++q) ExpectOracle(nn, nodes, Make(Uniform(rng)));
  nn.clear();
  EXPECT_EQ(nn.size(), 0u);
  std::vector<Node*> got{nodes[0]};
  nn.nearestK(nodes[0], 3, got);
  EXPECT_TRUE(got.empty());
  nodes.assign(1, Make(Uniform(rng)));
  nn.add(nodes[0]);
  ExpectOracle(nn, nodes, Make(Uniform(rng)));
}

TEST_F(FlatNearestTest, ScansEverythingWhenAYawLiesOutsidePi) {
  // Not from OMPL's SO(2): the leaves' yaw bounds would not hold, so every query scans in full.
  std::mt19937 rng(19);
  FlatNearest<Node*> nn(space_->metric());
  std::vector<Node*> nodes;
  for (int i = 0; i < 1000; ++i) {
    FormationState s = Uniform(rng);
    if (i == 400) s[kYaw] = 5.0;
    nodes.push_back(Make(s));
    nn.add(nodes.back());
    if (i == 300 || i == 999) {
      for (int q = 0; q < 20; ++q) ExpectOracle(nn, nodes, Make(Uniform(rng)));
    }
  }
  FormationState query = Uniform(rng);
  query[kYaw] = -7.0;
  ExpectOracle(nn, nodes, Make(query));
}

TEST_F(FlatNearestTest, ScansEverythingWhenAStateIsNotFinite) {
  std::mt19937 rng(21);
  FlatNearest<Node*> nn(space_->metric());
  std::vector<Node*> nodes;
  for (int i = 0; i < 500; ++i) {
    FormationState s = Uniform(rng);
    if (i == 7) s[kCentreX] = std::nan("");
    nodes.push_back(Make(s));
    nn.add(nodes.back());
  }
  // Every other state is found as among finite states (the NaN distance compares to nothing).
  for (int q = 0; q < 20; ++q) {
    Node* query = Make(Uniform(rng));
    std::vector<std::pair<double, std::size_t>> finite;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double d = space_->distance(query->state, nodes[i]->state);
      if (!std::isnan(d)) finite.emplace_back(d, i);
    }
    std::sort(finite.begin(), finite.end());
    EXPECT_EQ(nn.nearest(query), nodes[finite[0].second]);
    std::vector<Node*> got;
    nn.nearestK(query, 17, got);
    ASSERT_EQ(got.size(), 17u);
    for (std::size_t i = 0; i < 17; ++i) EXPECT_EQ(got[i], nodes[finite[i].second]);
  }
  // A NaN query answers some element (every distance is NaN), not an invalid one.
  FormationState query = Uniform(rng);
  query[kDistance] = std::nan("");
  EXPECT_EQ(nn.nearest(Make(query)), nodes[0]);
}

TEST_F(FlatNearestTest, AnEmptyStructureThrowsOnNearest) {
  FlatNearest<Node*> nn(space_->metric());
  std::mt19937 rng(20);
  EXPECT_THROW(nn.nearest(Make(Uniform(rng))), ompl::Exception);
  std::vector<Node*> got;
  nn.nearestR(Make(Uniform(rng)), 10, got);
  EXPECT_TRUE(got.empty());
}

}  // namespace
}  // namespace tetherplan
