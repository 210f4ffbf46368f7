// A grounded planning task with success probabilities and assumptions: the input of the
// sequential session of the switching planner (paper §VII-B; DESIGN.md §3 step 6).
//
// A state assigns one value to every variable (SAS+ style: a compact vector of small
// integers). Operators have conjunctive preconditions and effects over (variable = value)
// facts, a cost (seconds, >= 0) and a success probability p(a) in (0, 1]. A plan is scored by
// the paper's objective
//     c(π) = Σ_{a∈π} cost(a) + R (1 − Π_{a∈π} p(a))                               (§VII-B)
// with R the reward for reaching the goal.
//
// Two kinds of operators:
//   - actions (physical): what the robot executes;
//   - assumptions (all-outcome determinisation, §VII-B): the planner assumes an uncertain
//     fact holds ("room 3 is a kitchen", "the target is in room 3") with probability p; zero
//     cost; the probability enters the objective.
// Variables are either physical or *assumable*. The paper's rules — an assumption is only
// scheduled before every physical action, and two assumptions never establish mutex facts —
// are guaranteed structurally by these invariants, checked by ValidateTask():
//   (1) assumptions have zero cost and read and write only assumable variables;
//   (2) actions never write assumable variables;
//   (3) an action (or the goal) may require an assumable variable to have a value x only if
//       no assumption can change that variable away from x;
//   (4) every variable has a single value, so one assumption per variable: mutex facts such
//       as "room 3 is a kitchen" and "room 3 is an office" cannot both be assumed.
// Under (1)-(3) any interleaving of assumptions and actions can be reordered with all
// assumptions first, so plans are reported that way (assumptions, then actions).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace avs::offboard::planner {

struct Variable {
  std::string name;
  std::vector<std::string> values;  // value names; the domain is 0 .. values.size() - 1 (>= 1)
  bool assumable = false;           // written only by assumption operators
};

// The fact "variable `var` has value `value`".
struct Fact {
  int var = 0;
  int value = 0;
  friend bool operator==(const Fact&, const Fact&) = default;
};

enum class OperatorKind { kAction, kAssumption };

struct Operator {
  std::string name;  // unique within the task (plans are mapped between tasks by name)
  OperatorKind kind = OperatorKind::kAction;
  std::vector<Fact> preconditions;  // at most one per variable
  std::vector<Fact> effects;        // at least one, at most one per variable
  double cost = 0.0;                // seconds, finite, >= 0; 0 for assumptions
  double probability = 1.0;         // p(a) in (0, 1]
};

struct Task {
  std::vector<Variable> variables;
  std::vector<int> initial_state;  // one value per variable
  std::vector<Fact> goal;          // conjunction, at most one per variable
  std::vector<Operator> operators;
};

// Checks the invariants above and that every index and number is in range. Errors name the
// operator / variable concerned.
absl::Status ValidateTask(const Task& task);

// c = cost + R (1 − probability), the objective of §VII-B.
double PlanObjective(double cost, double probability, double reward);

struct PlanEvaluation {
  double cost = 0.0;
  double probability = 1.0;
  double objective = 0.0;
  bool reaches_goal = false;
  std::vector<int> final_state;
};

// Applies `operator_indices` in order from the initial state, checking each precondition and
// the paper's rule that no assumption follows an action. FailedPrecondition names the first
// operator that does not apply; InvalidArgument on a bad index. The task must be valid.
absl::StatusOr<PlanEvaluation> EvaluatePlan(const Task& task, std::span<const int> operator_indices, double reward);

// Human-readable "var=value" for messages.
std::string FactName(const Task& task, const Fact& fact);

}  // namespace avs::offboard::planner
