// Belief propagation on hand-computed graphs, on random trees (exact) and loopy graphs
// (approximate), against brute-force enumeration; damping, warm starts, structure edits and
// bad input.
#include "offboard/semantics/factor_graph.h"

#include <random>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "offboard/semantics/test_graphs.h"

namespace avs::offboard::semantics {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::Beliefs;
using testing::EnumerateMarginals;
using testing::MaxDifference;

TEST(FactorGraph, SingleVariableBeliefIsItsNormalisedUnary) {
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value();
  const VariableId scope[1] = {a};
  ASSERT_TRUE(g.AddFactor(scope, std::vector<double>{1.0, 3.0}).ok());
  absl::StatusOr<BpResult> r = g.RunBeliefPropagation();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->converged);
  EXPECT_THAT(g.Belief(a).value(), ElementsAre(DoubleNear(0.25, 1e-15), DoubleNear(0.75, 1e-15)));
}

TEST(FactorGraph, HandComputedTwoVariableChain) {
  // p(A, B) ∝ u(A) ψ(A, B) v(B), u = [0.8, 0.2], ψ = [[0.9, 0.1], [0.2, 0.8]], v = [0.5, 1].
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value(), b = g.AddVariable(2).value();
  const VariableId sa[1] = {a}, sb[1] = {b}, sab[2] = {a, b};
  ASSERT_TRUE(g.AddFactor(sa, std::vector<double>{0.8, 0.2}).ok());
  ASSERT_TRUE(g.AddFactor(sab, std::vector<double>{0.9, 0.1, 0.2, 0.8}).ok());
  ASSERT_TRUE(g.AddFactor(sb, std::vector<double>{0.5, 1.0}).ok());
  ASSERT_TRUE(g.RunBeliefPropagation().ok());
  // A: 0.8 (0.9·0.5 + 0.1·1) = 0.44 and 0.2 (0.2·0.5 + 0.8·1) = 0.18 -> 0.44 / 0.62.
  EXPECT_NEAR(g.Belief(a).value()[0], 0.44 / 0.62, 1e-12);
  // B: 0.5 (0.8·0.9 + 0.2·0.2) = 0.38 and 1 (0.8·0.1 + 0.2·0.8) = 0.24 -> 0.38 / 0.62.
  EXPECT_NEAR(g.Belief(b).value()[0], 0.38 / 0.62, 1e-12);
  // Joint of the pairwise factor: entries u ψ v / Z.
  const std::vector<double> joint = g.FactorBelief(1).value();
  EXPECT_NEAR(joint[1], 0.8 * 0.1 * 1.0 / 0.62, 1e-12);
  EXPECT_NEAR(joint[2], 0.2 * 0.2 * 0.5 / 0.62, 1e-12);
}

TEST(FactorGraph, TreesAreExactAfterTwoSweeps) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    FactorGraph g = testing::RandomTree(9, 4, 1.5, rng);
    ASSERT_TRUE(g.IsForest());
    absl::StatusOr<BpResult> r = g.RunBeliefPropagation();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->converged);
    // Backward sweep, forward sweep, and a third that changes nothing.
    EXPECT_LE(r->iterations, 3) << "trial " << trial;
    EXPECT_LT(MaxDifference(Beliefs(g), EnumerateMarginals(g).marginals), 1e-6) << "trial " << trial;
  }
}

TEST(FactorGraph, HigherArityFactorsOnATree) {
  std::mt19937_64 rng(11);
  FactorGraph g;
  std::vector<VariableId> v;
  for (int i = 0; i < 6; ++i) v.push_back(g.AddVariable(2 + i % 3).value());
  auto add = [&](std::vector<VariableId> scope) {
    size_t size = 1;
    for (VariableId x : scope) size *= g.Cardinality(x);
    ASSERT_TRUE(g.AddFactor(scope, testing::RandomTable(size, 1.0, rng)).ok());
  };
  add({v[0], v[1], v[2]});
  add({v[2], v[3]});
  add({v[3], v[4], v[5]});
  add({v[5]});
  add({v[0]});
  ASSERT_TRUE(g.IsForest());
  ASSERT_TRUE(g.RunBeliefPropagation().ok());
  EXPECT_LT(MaxDifference(Beliefs(g), EnumerateMarginals(g).marginals), 1e-6);
}

TEST(FactorGraph, LoopyGraphsAreApproximateButClose) {
  std::mt19937_64 rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    FactorGraph g = testing::RandomLoopy(9, 3, 3, 0.5, rng);
    absl::StatusOr<BpResult> r = g.RunBeliefPropagation({.damping = 0.2});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->converged) << "trial " << trial;
    worst = std::max(worst, MaxDifference(Beliefs(g), EnumerateMarginals(g).marginals));
  }
  RecordProperty("max_marginal_error", std::to_string(worst));
  // Weak couplings, few loops: BP is a good approximation (but not exact).
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(worst, 1e-9);
}

TEST(FactorGraph, DampingReachesTheSameFixedPointMoreSlowly) {
  std::mt19937_64 rng(5);
  FactorGraph plain = testing::RandomTree(12, 3, 1.0, rng);
  FactorGraph damped = plain;
  const BpResult r0 = plain.RunBeliefPropagation({.damping = 0.0}).value();
  const BpResult r1 = damped.RunBeliefPropagation({.damping = 0.5, .tolerance = 1e-12}).value();
  EXPECT_TRUE(r1.converged);
  EXPECT_GT(r1.iterations, r0.iterations);
  EXPECT_LT(MaxDifference(Beliefs(plain), Beliefs(damped)), 1e-9);
}

TEST(FactorGraph, ReportsNonConvergence) {
  std::mt19937_64 rng(9);
  FactorGraph g = testing::RandomLoopy(10, 3, 6, 1.0, rng);
  const BpResult r = g.RunBeliefPropagation({.max_iterations = 1}).value();
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_GT(r.max_change, 1e-9);
}

TEST(FactorGraph, WarmStartNeedsFewerSweeps) {
  std::mt19937_64 rng(21);
  FactorGraph g = testing::RandomLoopy(30, 3, 8, 0.6, rng);
  const BpOptions options{.damping = 0.3, .tolerance = 1e-10};
  const BpResult cold = g.RunBeliefPropagation(options).value();
  ASSERT_TRUE(cold.converged);
  // Nothing changed: one sweep confirms the fixed point.
  EXPECT_EQ(g.RunBeliefPropagation(options).value().iterations, 1);
  // A small change to one unary factor: restart from the old messages.
  const FactorId unary = g.FactorsOf(4)[0];
  ASSERT_EQ(g.Scope(unary).size(), 1u);
  std::vector<double> t(g.Table(unary).begin(), g.Table(unary).end());
  t[0] *= 1.2;
  ASSERT_TRUE(g.SetFactorTable(unary, t).ok());
  FactorGraph fresh = g;
  const BpResult warm = g.RunBeliefPropagation(options).value();
  BpOptions cold_options = options;
  cold_options.warm_start = false;
  const BpResult restart = fresh.RunBeliefPropagation(cold_options).value();
  EXPECT_TRUE(warm.converged);
  EXPECT_LT(warm.iterations, restart.iterations);
  EXPECT_LT(MaxDifference(Beliefs(g), Beliefs(fresh)), 1e-8);
}

TEST(FactorGraph, ContradictoryEvidenceIsAnError) {
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value(), b = g.AddVariable(2).value();
  const VariableId sa[1] = {a}, sb[1] = {b}, sab[2] = {a, b};
  ASSERT_TRUE(g.AddFactor(sa, std::vector<double>{1.0, 0.0}).ok());
  ASSERT_TRUE(g.AddFactor(sab, std::vector<double>{1.0, 0.0, 0.0, 1.0}).ok());  // A == B
  ASSERT_TRUE(g.AddFactor(sb, std::vector<double>{0.0, 1.0}).ok());
  absl::StatusOr<BpResult> r = g.RunBeliefPropagation();
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("contradictory evidence"));
}

TEST(FactorGraph, RejectsBadInput) {
  FactorGraph g;
  EXPECT_FALSE(g.AddVariable(0).ok());
  const VariableId a = g.AddVariable(2).value();
  const VariableId unknown[1] = {5}, repeated[2] = {a, a}, sa[1] = {a};
  EXPECT_THAT(std::string(g.AddFactor(unknown, std::vector<double>{1, 1}).status().message()), HasSubstr("unknown variable 5"));
  EXPECT_THAT(std::string(g.AddFactor(repeated, std::vector<double>(4, 1.0)).status().message()), HasSubstr("repeats"));
  EXPECT_THAT(std::string(g.AddFactor(sa, std::vector<double>{1, 1, 1}).status().message()), HasSubstr("has 3 entries"));
  EXPECT_THAT(std::string(g.AddFactor(sa, std::vector<double>{1, -1}).status().message()), HasSubstr("entry 1 is -1"));
  EXPECT_FALSE(g.AddFactor(sa, std::vector<double>{1, std::nan("")}).ok());
  EXPECT_FALSE(g.AddFactor(std::span<const VariableId>(), std::vector<double>{1}).ok());
  EXPECT_FALSE(g.SetFactorTable(3, std::vector<double>{1, 1}).ok());
  EXPECT_FALSE(g.RunBeliefPropagation({.damping = 1.0}).ok());
  EXPECT_FALSE(g.RunBeliefPropagation({.tolerance = 0.0}).ok());
  EXPECT_FALSE(g.RunBeliefPropagation({.max_iterations = 0}).ok());
  EXPECT_FALSE(g.Belief(9).ok());
}

TEST(FactorGraph, RemovingAndReusingIdsKeepsTheRestIntact) {
  FactorGraph g;
  const VariableId a = g.AddVariable(2).value(), b = g.AddVariable(3).value(), c = g.AddVariable(2).value();
  const VariableId ab[2] = {a, b}, bc[2] = {b, c}, ca[2] = {c, a};
  const FactorId f_ab = g.AddFactor(ab, std::vector<double>(6, 1.0)).value();
  ASSERT_TRUE(g.AddFactor(bc, std::vector<double>(6, 1.0)).ok());
  EXPECT_TRUE(g.IsForest());
  const FactorId f_ca = g.AddFactor(ca, std::vector<double>{2, 1, 1, 2}).value();
  EXPECT_FALSE(g.IsForest());
  EXPECT_EQ(g.RemoveVariable(a).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(g.RemoveFactor(f_ca).ok());
  EXPECT_TRUE(g.IsForest());
  ASSERT_TRUE(g.RemoveFactor(f_ab).ok());
  ASSERT_TRUE(g.RemoveVariable(a).ok());
  EXPECT_FALSE(g.IsVariable(a));
  EXPECT_EQ(g.num_variables(), 2);
  EXPECT_EQ(g.num_factors(), 1);
  // The freed ids are handed out again, the most recently freed first.
  const VariableId d = g.AddVariable(4).value();
  EXPECT_EQ(d, a);
  const VariableId db[2] = {d, b};
  EXPECT_EQ(g.AddFactor(db, std::vector<double>(12, 1.0)).value(), f_ab);
  EXPECT_THAT(g.Variables(), ElementsAre(a, b, c));
  ASSERT_TRUE(g.RunBeliefPropagation().ok());
  EXPECT_EQ(g.Belief(d).value().size(), 4u);
}

TEST(FactorGraph, HundredsOfNeighboursDoNotUnderflow) {
  // A hub with 800 neighbours, each a factor mildly favouring hub state 2 of 3: the product
  // of 800 normalised messages (entries near 1/3) is about 1e-377 and would underflow
  // without rescaling.
  constexpr int kLeaves = 800;
  FactorGraph g;
  const VariableId hub = g.AddVariable(3).value();
  for (int i = 0; i < kLeaves; ++i) {
    const VariableId leaf = g.AddVariable(3).value();
    const VariableId pair[2] = {hub, leaf};
    ASSERT_TRUE(g.AddFactor(pair, std::vector<double>{1, 1, 1, 1, 1, 1, 1.02, 1.02, 1.02}).ok());
  }
  ASSERT_TRUE(g.RunBeliefPropagation().ok());
  const std::vector<double> b = g.Belief(hub).value();
  const double w = std::pow(1.02, kLeaves);
  EXPECT_NEAR(b[2], w / (2.0 + w), 1e-9);
  EXPECT_NEAR(b[0], 1.0 / (2.0 + w), 1e-9);
  EXPECT_NEAR(g.Belief(1).value()[0], 1.0 / 3, 1e-12);
}

}  // namespace
}  // namespace avs::offboard::semantics
