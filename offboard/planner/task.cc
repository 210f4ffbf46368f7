#include "offboard/planner/task.h"

#include <cmath>
#include <string>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::planner {
namespace {

absl::Status CheckFacts(const Task& task, const std::vector<Fact>& facts, const std::string& where) {
  std::vector<bool> seen(task.variables.size(), false);
  for (const Fact& f : facts) {
    if (f.var < 0 || f.var >= static_cast<int>(task.variables.size())) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": variable index ", f.var, " out of range"));
    }
    const int domain = static_cast<int>(task.variables[f.var].values.size());
    if (f.value < 0 || f.value >= domain) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": value ", f.value, " out of range for variable '",
                                                     task.variables[f.var].name, "' (", domain, " values)"));
    }
    if (seen[f.var]) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": variable '", task.variables[f.var].name, "' appears twice"));
    }
    seen[f.var] = true;
  }
  return absl::OkStatus();
}

// Invariant (3) of task.h: requiring assumable `f` must not be undone by an assumption.
absl::Status CheckStableRequirement(const Task& task, const Fact& f, const std::string& where) {
  for (const Operator& a : task.operators) {
    if (a.kind != OperatorKind::kAssumption) continue;
    for (const Fact& e : a.effects) {
      if (e.var != f.var || e.value == f.value) continue;
      bool blocked = false;  // `a` cannot fire while var == f.value
      for (const Fact& p : a.preconditions) {
        if (p.var == f.var && p.value != f.value) blocked = true;
      }
      if (!blocked) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, " requires assumable ", FactName(task, f), " but assumption '", a.name,
                         "' can change it; require a value assumptions establish, not one they can undo"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

std::string FactName(const Task& task, const Fact& fact) {
  if (fact.var < 0 || fact.var >= static_cast<int>(task.variables.size())) return absl::StrCat("?", fact.var);
  const Variable& v = task.variables[fact.var];
  if (fact.value < 0 || fact.value >= static_cast<int>(v.values.size())) return absl::StrCat(v.name, "=?");
  return absl::StrCat(v.name, "=", v.values[fact.value]);
}

double PlanObjective(double cost, double probability, double reward) { return cost + reward * (1.0 - probability); }

absl::Status ValidateTask(const Task& task) {
  if (task.variables.empty()) return absl::InvalidArgumentError("task has no variables");
  absl::flat_hash_set<std::string> names;
  for (const Variable& v : task.variables) {
    if (v.values.empty()) return absl::InvalidArgumentError(absl::StrCat("variable '", v.name, "' has no values"));
    if (v.values.size() > 65535) {
      return absl::InvalidArgumentError(absl::StrCat("variable '", v.name, "' has more than 65535 values"));
    }
  }
  if (task.initial_state.size() != task.variables.size()) {
    return absl::InvalidArgumentError(absl::StrCat("initial state has ", task.initial_state.size(), " values for ",
                                                   task.variables.size(), " variables"));
  }
  for (size_t i = 0; i < task.variables.size(); ++i) {
    const int value = task.initial_state[i];
    if (value < 0 || value >= static_cast<int>(task.variables[i].values.size())) {
      return absl::InvalidArgumentError(
          absl::StrCat("initial value ", value, " out of range for variable '", task.variables[i].name, "'"));
    }
  }
  AVS_RETURN_IF_ERROR(CheckFacts(task, task.goal, "goal"));
  for (const Operator& op : task.operators) {
    const std::string where = absl::StrCat("operator '", op.name, "'");
    if (!names.insert(op.name).second) return absl::InvalidArgumentError(absl::StrCat(where, ": duplicate name"));
    AVS_RETURN_IF_ERROR(CheckFacts(task, op.preconditions, where + " preconditions"));
    AVS_RETURN_IF_ERROR(CheckFacts(task, op.effects, where + " effects"));
    if (op.effects.empty()) return absl::InvalidArgumentError(where + ": no effects");
    if (!std::isfinite(op.cost) || op.cost < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": cost ", op.cost, " is not finite and >= 0"));
    }
    if (!std::isfinite(op.probability) || op.probability <= 0.0 || op.probability > 1.0) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": probability ", op.probability, " is not in (0, 1]"));
    }
    if (op.kind == OperatorKind::kAssumption) {
      if (op.cost != 0.0) return absl::InvalidArgumentError(where + ": an assumption must have zero cost");
      for (const auto* facts : {&op.preconditions, &op.effects}) {
        for (const Fact& f : *facts) {
          if (!task.variables[f.var].assumable) {
            return absl::InvalidArgumentError(absl::StrCat(
                where, ": an assumption may only touch assumable variables, not '", task.variables[f.var].name, "'"));
          }
        }
      }
    } else {
      for (const Fact& f : op.effects) {
        if (task.variables[f.var].assumable) {
          return absl::InvalidArgumentError(
              absl::StrCat(where, ": an action may not write assumable variable '", task.variables[f.var].name, "'"));
        }
      }
    }
  }
  // Invariant (3), after all operators are known.
  for (const Operator& op : task.operators) {
    if (op.kind != OperatorKind::kAction) continue;
    for (const Fact& f : op.preconditions) {
      if (task.variables[f.var].assumable) {
        AVS_RETURN_IF_ERROR(CheckStableRequirement(task, f, absl::StrCat("operator '", op.name, "'")));
      }
    }
  }
  for (const Fact& f : task.goal) {
    if (task.variables[f.var].assumable) AVS_RETURN_IF_ERROR(CheckStableRequirement(task, f, "the goal"));
  }
  return absl::OkStatus();
}

absl::StatusOr<PlanEvaluation> EvaluatePlan(const Task& task, std::span<const int> operator_indices, double reward) {
  PlanEvaluation out;
  out.final_state = task.initial_state;
  bool acted = false;
  for (const int index : operator_indices) {
    if (index < 0 || index >= static_cast<int>(task.operators.size())) {
      return absl::InvalidArgumentError(absl::StrCat("operator index ", index, " out of range"));
    }
    const Operator& op = task.operators[index];
    if (op.kind == OperatorKind::kAssumption && acted) {
      return absl::FailedPreconditionError(
          absl::StrCat("assumption '", op.name, "' is scheduled after an action (§VII-B forbids it)"));
    }
    for (const Fact& f : op.preconditions) {
      if (out.final_state[f.var] != f.value) {
        return absl::FailedPreconditionError(absl::StrCat("operator '", op.name, "' needs ", FactName(task, f),
                                                          " but the state has ",
                                                          FactName(task, {f.var, out.final_state[f.var]})));
      }
    }
    for (const Fact& f : op.effects) out.final_state[f.var] = f.value;
    out.cost += op.cost;
    out.probability *= op.probability;
    acted = acted || op.kind == OperatorKind::kAction;
  }
  out.reaches_goal = true;
  for (const Fact& f : task.goal) out.reaches_goal = out.reaches_goal && out.final_state[f.var] == f.value;
  out.objective = PlanObjective(out.cost, out.probability, reward);
  return out;
}

}  // namespace avs::offboard::planner
