// The generic planner on tasks that have nothing to do with object search: hand-checked
// trade-offs of the objective, the assumption rules of §VII-B, and optimality against an
// exhaustive enumeration of front-loaded plans on random tasks.
#include "offboard/planner/task_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "offboard/planner/task.h"

namespace avs::offboard::planner {
namespace {

// A commute: drive (slow, certain) or walk to the station and take a train that runs with
// p = 0.7, or a taxi from the station.
struct Commute {
  Task task;
  int drive, walk, train, taxi, assume_running;
};

Commute MakeCommute() {
  Commute c;
  Task& t = c.task;
  t.variables = {{"at", {"home", "station", "office"}, false}, {"train", {"unknown", "running"}, true}};
  t.initial_state = {0, 0};
  t.goal = {{0, 2}};
  const auto add = [&](Operator op) {
    t.operators.push_back(std::move(op));
    return static_cast<int>(t.operators.size()) - 1;
  };
  c.drive = add({"drive", OperatorKind::kAction, {{0, 0}}, {{0, 2}}, 1800.0, 1.0});
  c.walk = add({"walk", OperatorKind::kAction, {{0, 0}}, {{0, 1}}, 600.0, 1.0});
  c.train = add({"train", OperatorKind::kAction, {{0, 1}, {1, 1}}, {{0, 2}}, 900.0, 1.0});
  c.taxi = add({"taxi", OperatorKind::kAction, {{0, 1}}, {{0, 2}}, 1500.0, 1.0});
  c.assume_running = add({"assume-train-running", OperatorKind::kAssumption, {{1, 0}}, {{1, 1}}, 0.0, 0.7});
  return c;
}

TEST(TaskPlannerTest, SmallRewardTakesTheCheapUncertainTrain) {
  const Commute c = MakeCommute();
  PlannerOptions options;
  options.reward = 500.0;
  options.allow_give_up = false;
  absl::StatusOr<Plan> plan = SolveTask(c.task, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->outcome, PlanOutcome::kPlan);
  EXPECT_EQ(plan->assumptions, std::vector<int>{c.assume_running});
  EXPECT_EQ(plan->actions, (std::vector<int>{c.walk, c.train}));
  EXPECT_DOUBLE_EQ(plan->cost, 1500.0);
  EXPECT_DOUBLE_EQ(plan->probability, 0.7);
  EXPECT_NEAR(plan->objective, 1500.0 + 500.0 * 0.3, 1e-9);  // < 1800 (drive)
  EXPECT_TRUE(plan->optimal);
}

TEST(TaskPlannerTest, LargeRewardPaysForTheCertainCar) {
  const Commute c = MakeCommute();
  PlannerOptions options;
  options.reward = 2000.0;  // train: 1500 + 600 = 2100 > drive: 1800
  absl::StatusOr<Plan> plan = SolveTask(c.task, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->outcome, PlanOutcome::kPlan);
  EXPECT_TRUE(plan->assumptions.empty());
  EXPECT_EQ(plan->actions, std::vector<int>{c.drive});
  EXPECT_DOUBLE_EQ(plan->objective, 1800.0);
}

TEST(TaskPlannerTest, GivesUpWhenNothingBeatsTheReward) {
  const Commute c = MakeCommute();
  PlannerOptions options;
  options.reward = 500.0;  // every plan costs more than failing outright
  absl::StatusOr<Plan> plan = SolveTask(c.task, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->outcome, PlanOutcome::kGiveUp);
  EXPECT_DOUBLE_EQ(plan->objective, 500.0);
  EXPECT_TRUE(plan->actions.empty());
}

TEST(TaskPlannerTest, MutexAssumptionsAreNeverCombined) {
  // The photo needs sunshine, the cheap bus needs rain: a plan may not assume both.
  Task t;
  t.variables = {{"at", {"home", "office"}, false},
                 {"photo", {"no", "yes"}, false},
                 {"weather", {"unknown", "sunny", "rainy"}, true}};
  t.initial_state = {0, 0, 0};
  t.goal = {{0, 1}, {1, 1}};
  t.operators = {
      {"sunny", OperatorKind::kAssumption, {{2, 0}}, {{2, 1}}, 0.0, 0.6},
      {"rainy", OperatorKind::kAssumption, {{2, 0}}, {{2, 2}}, 0.0, 0.4},
      {"photo", OperatorKind::kAction, {{0, 0}, {2, 1}, {1, 0}}, {{1, 1}}, 100.0, 1.0},
      {"bike", OperatorKind::kAction, {{0, 0}, {2, 1}}, {{0, 1}}, 600.0, 1.0},
      {"bus", OperatorKind::kAction, {{0, 0}, {2, 2}}, {{0, 1}}, 100.0, 1.0},
      {"drive", OperatorKind::kAction, {{0, 0}}, {{0, 1}}, 2000.0, 1.0},
  };
  PlannerOptions options;
  options.reward = 1000.0;
  options.allow_give_up = false;
  absl::StatusOr<Plan> plan = SolveTask(t, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->outcome, PlanOutcome::kPlan);
  // Sunny: photo + bike = 700 + 1000 * 0.4 = 1100 (photo + bus would be 200 + 1000 * 0.76 = 960
  // but needs both weathers).
  EXPECT_NEAR(plan->objective, 1100.0, 1e-9);
  EXPECT_EQ(plan->assumptions, std::vector<int>{0});
  EXPECT_EQ(plan->actions, (std::vector<int>{2, 3}));
  // And the plan, re-evaluated, is what the planner says.
  absl::StatusOr<PlanEvaluation> eval = EvaluatePlan(t, plan->Operators(), options.reward);
  ASSERT_TRUE(eval.ok()) << eval.status();
  EXPECT_TRUE(eval->reaches_goal);
  EXPECT_NEAR(eval->objective, plan->objective, 1e-12);
}

TEST(TaskPlannerTest, GoalOnAnAssumableFactIsAssumed) {
  Task t;
  t.variables = {{"lottery", {"unknown", "won"}, true}, {"ticket", {"no", "yes"}, false}};
  t.initial_state = {0, 0};
  t.goal = {{0, 1}, {1, 1}};
  t.operators = {{"buy", OperatorKind::kAction, {{1, 0}}, {{1, 1}}, 2.0, 1.0},
                 {"win", OperatorKind::kAssumption, {{0, 0}}, {{0, 1}}, 0.0, 0.25}};
  PlannerOptions options;
  options.reward = 100.0;
  absl::StatusOr<Plan> plan = SolveTask(t, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->outcome, PlanOutcome::kPlan);
  EXPECT_EQ(plan->assumptions, std::vector<int>{1});
  EXPECT_EQ(plan->actions, std::vector<int>{0});
  EXPECT_NEAR(plan->objective, 2.0 + 75.0, 1e-9);
}

TEST(TaskPlannerTest, UnreachableGoalIsReportedAsNoPlan) {
  Task t;
  t.variables = {{"x", {"a", "b", "c"}, false}};
  t.initial_state = {0};
  t.goal = {{0, 2}};
  t.operators = {{"ab", OperatorKind::kAction, {{0, 0}}, {{0, 1}}, 1.0, 1.0}};
  PlannerOptions options;
  options.allow_give_up = false;
  absl::StatusOr<Plan> plan = SolveTask(t, options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->outcome, PlanOutcome::kNoPlan);
  EXPECT_TRUE(std::isinf(plan->objective));
}

TEST(TaskPlannerTest, BudgetExhaustionIsReported) {
  // A long corridor of states with the goal at the far end: one expansion is not enough.
  Task t;
  t.variables = {{"x", {}, false}};
  for (int i = 0; i < 20; ++i) t.variables[0].values.push_back(std::to_string(i));
  t.initial_state = {0};
  t.goal = {{0, 19}};
  for (int i = 0; i < 19; ++i) {
    t.operators.push_back({"step" + std::to_string(i), OperatorKind::kAction, {{0, i}}, {{0, i + 1}}, 1.0, 1.0});
  }
  PlannerOptions options;
  options.allow_give_up = false;
  options.max_expansions = 1;
  EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kResourceExhausted);
  options.max_expansions = 100;
  absl::StatusOr<Plan> plan = SolveTask(t, options);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->actions.size(), 19u);
  EXPECT_DOUBLE_EQ(plan->objective, 19.0);
}

TEST(TaskPlannerTest, ValidationRejectsBrokenTasks) {
  Commute c = MakeCommute();
  PlannerOptions options;
  {
    Task t = c.task;
    t.operators[c.assume_running].cost = 1.0;
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;  // an action writing an assumable variable
    t.operators[c.walk].effects.push_back({1, 1});
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;  // an assumption touching a physical variable
    t.operators[c.assume_running].preconditions.push_back({0, 0});
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;  // an action relying on "unknown", which an assumption can undo
    t.operators[c.taxi].preconditions.push_back({1, 0});
    const absl::Status s = ValidateTask(t);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find("taxi"), std::string::npos) << s;
  }
  {
    Task t = c.task;
    t.operators[c.train].probability = 0.0;
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
    t.operators[c.train].probability = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;
    t.operators[c.train].preconditions.push_back({0, 7});
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;
    t.initial_state = {0};
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  {
    Task t = c.task;
    t.operators.push_back(t.operators[c.drive]);  // duplicate name
    EXPECT_EQ(SolveTask(t, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  options.reward = -1.0;
  EXPECT_EQ(SolveTask(c.task, options).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(TaskPlannerTest, EvaluatePlanEnforcesAssumptionsFirst) {
  const Commute c = MakeCommute();
  const std::vector<int> late = {c.walk, c.assume_running, c.train};
  EXPECT_EQ(EvaluatePlan(c.task, late, 100.0).status().code(), absl::StatusCode::kFailedPrecondition);
  const std::vector<int> missing = {c.walk, c.train};
  EXPECT_EQ(EvaluatePlan(c.task, missing, 100.0).status().code(), absl::StatusCode::kFailedPrecondition);
  const std::vector<int> ok = {c.assume_running, c.walk, c.train};
  absl::StatusOr<PlanEvaluation> eval = EvaluatePlan(c.task, ok, 100.0);
  ASSERT_TRUE(eval.ok());
  EXPECT_TRUE(eval->reaches_goal);
  EXPECT_NEAR(eval->objective, 1500.0 + 30.0, 1e-9);
}

// ---- optimality against exhaustive enumeration -------------------------------------------

// A random task: 3 binary physical variables, 2 assumable variables with values
// {unknown, a, b}; assumptions set unknown -> a / b (some only once the other variable is
// assumed); actions read physical and (established) assumable facts.
Task RandomTask(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 1);
  Task t;
  for (int v = 0; v < 3; ++v) t.variables.push_back({"p" + std::to_string(v), {"0", "1"}, false});
  for (int v = 0; v < 2; ++v) t.variables.push_back({"u" + std::to_string(v), {"unknown", "a", "b"}, true});
  t.initial_state = {coin(rng), coin(rng), coin(rng), 0, 0};
  for (int v = 3; v < 5; ++v) {
    for (int x = 1; x <= 2; ++x) {
      Operator a{"assume-u" + std::to_string(v - 3) + "-" + std::to_string(x),
                 OperatorKind::kAssumption,
                 {{v, 0}},
                 {{v, x}},
                 0.0,
                 0.05 + 0.9 * unit(rng)};
      if (v == 4 && coin(rng)) a.preconditions.push_back({3, 1 + coin(rng)});
      t.operators.push_back(std::move(a));
    }
  }
  for (int i = 0; i < 6; ++i) {
    Operator op{"act" + std::to_string(i),
                OperatorKind::kAction,
                {},
                {},
                std::floor(1.0 + 20.0 * unit(rng)),
                coin(rng) ? 1.0 : 0.3 + 0.7 * unit(rng)};
    for (int v = 0; v < 3; ++v) {
      if (unit(rng) < 0.4) op.preconditions.push_back({v, coin(rng)});
    }
    if (unit(rng) < 0.5) op.preconditions.push_back({3 + coin(rng), 1 + coin(rng)});
    const int e = std::uniform_int_distribution<int>(0, 2)(rng);
    op.effects.push_back({e, coin(rng)});
    if (coin(rng)) op.effects.push_back({(e + 1) % 3, coin(rng)});
    t.operators.push_back(std::move(op));
  }
  t.goal = {{0, 1}};
  if (coin(rng)) t.goal.push_back({1, coin(rng)});
  return t;
}

// Best objective over every plan "assumption sequence, then a simple path of actions".
struct BruteForce {
  const Task& t;
  double reward;
  double best = std::numeric_limits<double>::infinity();

  static int PhysicalKey(const std::vector<int>& s) { return s[0] | s[1] << 1 | s[2] << 2; }
  bool Applies(const Operator& op, const std::vector<int>& s) const {
    return std::all_of(op.preconditions.begin(), op.preconditions.end(),
                       [&](const Fact& f) { return s[f.var] == f.value; });
  }
  bool IsGoal(const std::vector<int>& s) const {
    return std::all_of(t.goal.begin(), t.goal.end(), [&](const Fact& f) { return s[f.var] == f.value; });
  }
  void Actions(std::vector<int>& s, double cost, double p, unsigned visited) {
    if (IsGoal(s)) {
      best = std::min(best, PlanObjective(cost, p, reward));
      return;
    }
    for (const Operator& op : t.operators) {
      if (op.kind != OperatorKind::kAction || !Applies(op, s)) continue;
      std::vector<int> next = s;
      for (const Fact& e : op.effects) next[e.var] = e.value;
      const unsigned bit = 1u << PhysicalKey(next);
      if (visited & bit) continue;
      Actions(next, cost + op.cost, p * op.probability, visited | bit);
    }
  }
  void Assumptions(std::vector<int>& s, double p) {
    Actions(s, 0.0, p, 1u << PhysicalKey(s));
    for (const Operator& op : t.operators) {
      if (op.kind != OperatorKind::kAssumption || !Applies(op, s)) continue;
      std::vector<int> next = s;
      for (const Fact& e : op.effects) next[e.var] = e.value;
      Assumptions(next, p * op.probability);
    }
  }
};

TEST(TaskPlannerTest, MatchesExhaustiveEnumerationOnRandomTasks) {
  std::mt19937 rng(20130611);
  int solved = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Task t = RandomTask(rng);
    ASSERT_TRUE(ValidateTask(t).ok()) << ValidateTask(t);
    for (const double reward : {5.0, 60.0, 1000.0}) {
      BruteForce brute{t, reward};
      std::vector<int> s = t.initial_state;
      brute.Assumptions(s, 1.0);
      PlannerOptions options;
      options.reward = reward;
      options.allow_give_up = false;
      absl::StatusOr<Plan> plan = SolveTask(t, options);
      ASSERT_TRUE(plan.ok()) << plan.status();
      if (std::isinf(brute.best)) {
        EXPECT_EQ(plan->outcome, PlanOutcome::kNoPlan) << "trial " << trial;
        continue;
      }
      ++solved;
      ASSERT_EQ(plan->outcome, PlanOutcome::kPlan) << "trial " << trial;
      EXPECT_NEAR(plan->objective, brute.best, 1e-9 * std::max(1.0, brute.best))
          << "trial " << trial << " R " << reward;
      absl::StatusOr<PlanEvaluation> eval = EvaluatePlan(t, plan->Operators(), reward);
      ASSERT_TRUE(eval.ok()) << eval.status();
      EXPECT_TRUE(eval->reaches_goal);
      // With giving up allowed the answer is the better of the two.
      options.allow_give_up = true;
      absl::StatusOr<Plan> with_give_up = SolveTask(t, options);
      ASSERT_TRUE(with_give_up.ok());
      EXPECT_NEAR(with_give_up->objective, std::min(brute.best, reward), 1e-9 * std::max(1.0, brute.best));
    }
  }
  EXPECT_GT(solved, 300);  // the generator must produce solvable tasks, or the test proves little
}

}  // namespace
}  // namespace avs::offboard::planner
