// The sequential session's planner (paper §VII-B): finds the plan of a grounded Task (task.h)
// that minimises c = Σ cost(a) + R (1 − Π p(a)), with assumptions made where the plan needs
// them. Generic over states and operators; the object-search domain
// (object_search_domain.h) is one client.
//
// Algorithm: A* / branch and bound over (state, cost, probability) labels.
//   - Along a plan cost only grows and Π p only shrinks, so the objective of a plan prefix is
//     non-decreasing; the search keeps, per state, the Pareto set of (cost, −log Π p) labels
//     (a label dominated in both can never complete to a better plan).
//   - Assumptions are made on demand: when an action (or the goal) needs an assumable fact that
//     does not hold, the planner branches over every chain of assumptions that establishes it
//     (all-outcome determinisation). By the invariants of task.h such a plan equals one with
//     all assumptions first (the paper's rule), and no plan carries a useless assumption, which
//     would only lower Π p.
//   - Heuristic (admissible): h^max of the delete relaxation computed twice per state, once on
//     costs and once on −log p, combined per achiever of each open goal fact:
//       f = max_g min_{o achieves g} [g_c + h_c(o) + R (1 − e^{−(g_l + h_l(o))})],
//     a lower bound on the objective of every completion (each completion achieves g through
//     some o, and h^max bounds both its remaining cost and its remaining −log p from below).
//     With it the first goal label reached under the bound is optimal.
//   - Giving up (objective R: no cost, no success) competes when allow_give_up is set; it is
//     the initial upper bound, so any prefix whose bound reaches R is pruned.
// If the expansion budget runs out the best plan found so far is returned with
// optimal = false (giving up, optimal = false, if there is none and giving up is allowed;
// ResourceExhausted otherwise).
//
// Pure: no threads, no clock, no I/O; SolveTask is reentrant.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/planner/task.h"

namespace avs::offboard::planner {

struct PlannerOptions {
  // R of §VII-B, in the unit of the costs (seconds): the reward for reaching the goal. Small R
  // prefers cheap, unlikely plans (and giving up); large R pays for likely ones.
  double reward = 2000.0;
  // Let "give up" (objective R) compete: no plan is returned unless it beats R.
  bool allow_give_up = true;
  // Search budget: node expansions.
  int64_t max_expansions = 200000;
};

enum class PlanOutcome {
  kPlan,    // `assumptions` + `actions` reach the goal
  kGiveUp,  // no plan beats giving up (objective R); allow_give_up only
  kNoPlan,  // the goal is unreachable; !allow_give_up only
};

struct SearchStats {
  int64_t expanded = 0;
  int64_t generated = 0;
  int64_t pruned = 0;  // successors dropped by the bound or by dominance
  bool budget_exhausted = false;
};

struct Plan {
  PlanOutcome outcome = PlanOutcome::kNoPlan;
  std::vector<int> assumptions;  // operator indices, in the order they are made
  std::vector<int> actions;      // operator indices, in execution order
  double cost = 0.0;             // Σ cost(a)
  double probability = 0.0;      // Π p(a); 0 for kGiveUp / kNoPlan
  double objective = 0.0;        // c of §VII-B (R for kGiveUp, +inf for kNoPlan)
  bool optimal = true;           // false when the budget ran out before optimality was proven
  SearchStats stats;

  // assumptions followed by actions: the plan as EvaluatePlan takes it.
  std::vector<int> Operators() const;
};

// InvalidArgument if the task or options are invalid; ResourceExhausted when the budget runs
// out without any plan and giving up is not allowed.
absl::StatusOr<Plan> SolveTask(const Task& task, const PlannerOptions& options);

}  // namespace avs::offboard::planner
