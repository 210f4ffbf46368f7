// Variable elimination against brute-force enumeration, elimination planning, and limits.
#include "offboard/semantics/exact_inference.h"

#include <cmath>
#include <random>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "offboard/semantics/test_graphs.h"

namespace avs::offboard::semantics {
namespace {

using ::testing::HasSubstr;
using testing::EnumerateMarginals;
using testing::MaxDifference;

TEST(ExactInference, MatchesEnumerationOnRandomLoopyGraphs) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 25; ++trial) {
    FactorGraph g = testing::RandomLoopy(8, 3, 5, 1.5, rng);
    // A ternary factor too.
    const VariableId triple[3] = {0, 3, 6};
    ASSERT_TRUE(g.AddFactor(triple, testing::RandomTable(g.Cardinality(0) * g.Cardinality(3) * g.Cardinality(6), 1.0, rng)).ok());
    const testing::BruteForce truth = EnumerateMarginals(g);
    for (EliminationHeuristic h : {EliminationHeuristic::kMinFill, EliminationHeuristic::kMinDegree}) {
      absl::StatusOr<ExactResult> r = ExactMarginals(g, {.heuristic = h});
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_LT(MaxDifference(r->marginals, truth.marginals), 1e-12) << "trial " << trial;
      EXPECT_NEAR(r->log_partition, std::log(truth.partition), 1e-9) << "trial " << trial;
      EXPECT_EQ(r->plan.order.size(), 8u);
    }
  }
}

TEST(ExactInference, PlansHaveTheExpectedWidth) {
  std::mt19937_64 rng(1);
  FactorGraph tree = testing::RandomTree(20, 3, 1.0, rng);
  EXPECT_EQ(PlanElimination(tree, EliminationHeuristic::kMinFill).induced_width, 1);
  // A cycle of 6 binary variables: width 2, largest clique 2^3 entries.
  FactorGraph cycle;
  for (int i = 0; i < 6; ++i) (void)cycle.AddVariable(2).value();
  for (int i = 0; i < 6; ++i) {
    const VariableId pair[2] = {i, (i + 1) % 6};
    ASSERT_TRUE(cycle.AddFactor(pair, std::vector<double>{1, 2, 3, 4}).ok());
  }
  for (EliminationHeuristic h : {EliminationHeuristic::kMinFill, EliminationHeuristic::kMinDegree}) {
    const EliminationPlan plan = PlanElimination(cycle, h);
    EXPECT_EQ(plan.induced_width, 2);
    EXPECT_EQ(plan.largest_table_entries, 8);
  }
}

TEST(ExactInference, GridBeyondTheTableLimitIsRefused) {
  // A 7 x 7 grid of ternary variables: induced width 7, tables of 3^8 = 6561 entries.
  std::mt19937_64 rng(2);
  FactorGraph g;
  const int side = 7;
  for (int i = 0; i < side * side; ++i) (void)g.AddVariable(3).value();
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const VariableId v = r * side + c;
      if (c + 1 < side) {
        const VariableId pair[2] = {v, v + 1};
        ASSERT_TRUE(g.AddFactor(pair, testing::RandomTable(9, 0.5, rng)).ok());
      }
      if (r + 1 < side) {
        const VariableId pair[2] = {v, v + side};
        ASSERT_TRUE(g.AddFactor(pair, testing::RandomTable(9, 0.5, rng)).ok());
      }
    }
  }
  absl::StatusOr<ExactResult> small = ExactMarginals(g, {.max_table_entries = 1000});
  EXPECT_EQ(small.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(small.status().message()), HasSubstr("more than the limit of 1000"));
  absl::StatusOr<ExactResult> big = ExactMarginals(g);
  ASSERT_TRUE(big.ok()) << big.status();
  for (VariableId v : g.Variables()) {
    double s = 0.0;
    for (double p : big->marginals[v]) s += p;
    EXPECT_NEAR(s, 1.0, 1e-12);
  }
  // BP on the same grid is close to the exact answer.
  FactorGraph bp = g;
  ASSERT_TRUE(bp.RunBeliefPropagation({.damping = 0.2}).value().converged);
  EXPECT_LT(MaxDifference(testing::Beliefs(bp), big->marginals), 0.05);
}

TEST(ExactInference, IsolatedVariablesAndUnusedIds) {
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value(), b = g.AddVariable(3).value(), c = g.AddVariable(2).value();
  ASSERT_TRUE(g.RemoveVariable(b).ok());
  const VariableId sa[1] = {a};
  ASSERT_TRUE(g.AddFactor(sa, std::vector<double>{1, 3}).ok());
  absl::StatusOr<ExactResult> r = ExactMarginals(g);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->marginals[b].empty());
  EXPECT_THAT(r->marginals[c], ::testing::ElementsAre(0.5, 0.5));
  EXPECT_NEAR(r->marginals[a][1], 0.75, 1e-15);
  // Z = (1 + 3) * 2: the free variable sums over its two states.
  EXPECT_NEAR(r->log_partition, std::log(8.0), 1e-12);
}

TEST(ExactInference, ContradictoryEvidenceIsAnError) {
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value(), b = g.AddVariable(2).value();
  const VariableId sa[1] = {a}, sb[1] = {b}, sab[2] = {a, b};
  ASSERT_TRUE(g.AddFactor(sa, std::vector<double>{1, 0}).ok());
  ASSERT_TRUE(g.AddFactor(sab, std::vector<double>{1, 0, 0, 1}).ok());
  ASSERT_TRUE(g.AddFactor(sb, std::vector<double>{0, 1}).ok());
  EXPECT_EQ(ExactMarginals(g).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(ExactInference, ZerosInFactorsAreHandled) {
  // Hard constraints that leave a unique consistent assignment on a loop.
  FactorGraph g;
  for (int i = 0; i < 4; ++i) (void)g.AddVariable(2).value();
  const std::vector<double> equal{1, 0, 0, 1};
  for (int i = 0; i < 4; ++i) {
    const VariableId pair[2] = {i, (i + 1) % 4};
    ASSERT_TRUE(g.AddFactor(pair, equal).ok());
  }
  const VariableId s0[1] = {0};
  ASSERT_TRUE(g.AddFactor(s0, std::vector<double>{0.0, 1.0}).ok());
  absl::StatusOr<ExactResult> r = ExactMarginals(g);
  ASSERT_TRUE(r.ok()) << r.status();
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(r->marginals[i][1], 1.0) << i;
}

}  // namespace
}  // namespace avs::offboard::semantics
