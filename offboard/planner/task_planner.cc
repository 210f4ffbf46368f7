#include "offboard/planner/task_planner.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "onboard/common/status_macros.h"

namespace avs::offboard::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRootOp = -1;  // the root node has no operator
constexpr int kGoalOp = -2;  // a node that only made the assumptions the goal needs

using State = std::vector<uint16_t>;

struct CompiledOp {
  std::vector<Fact> pre;
  std::vector<Fact> assumable_pre;  // subset of `pre` on assumable variables
  std::vector<Fact> physical_pre;   // the rest
  std::vector<Fact> eff;
  std::vector<int> eff_fact;
  int num_pre = 0;
  double cost = 0.0;
  double log_p = 0.0;  // −log p(a) >= 0
  bool assumption = false;
};

// One search label: a state reached with cost g_c and −log Π p = g_l.
struct Node {
  State state;
  int parent = -1;
  int op = kRootOp;
  std::vector<int> assumptions;  // made (in this order) just before `op`
  double g_cost = 0.0;
  double g_log_p = 0.0;
  bool stale = false;  // dominated by a label found later
};

struct OpenEntry {
  double f;
  double g_cost;
  int node;
  bool operator>(const OpenEntry& o) const {
    if (f != o.f) return f > o.f;
    return g_cost < o.g_cost;  // on ties, deeper first
  }
};

std::string Key(const State& s) {
  return std::string(reinterpret_cast<const char*>(s.data()), s.size() * sizeof(uint16_t));
}

class Solver {
 public:
  Solver(const Task& task, const PlannerOptions& options) : task_(task), options_(options) { Compile(); }

  absl::StatusOr<Plan> Run();

 private:
  void Compile();
  int FactIndex(const Fact& f) const { return fact_offset_[f.var] + f.value; }
  bool Holds(const State& s, const std::vector<Fact>& facts) const {
    for (const Fact& f : facts) {
      if (s[f.var] != f.value) return false;
    }
    return true;
  }
  bool IsGoal(const State& s) const { return Holds(s, goal_); }
  double Objective(double g_cost, double g_log_p) const {
    return g_cost + options_.reward * (1.0 - std::exp(-g_log_p));
  }
  double UpperBound() const {
    double ub = incumbent_ >= 0 ? incumbent_objective_ : kInf;
    if (options_.allow_give_up) ub = std::min(ub, options_.reward);
    return ub;
  }
  bool Pruned(double f) const {
    const double ub = UpperBound();
    return f >= ub - 1e-9 * std::max(1.0, std::abs(ub));
  }

  // h^max of the delete relaxation from `s`, on costs (use_log_p false) or on −log p.
  void HMax(const State& s, bool use_log_p, std::vector<double>* op_value);
  double Bound(const State& s, double g_cost, double g_log_p);

  void Expand(int node_id);
  // Branches over the assumption chains that make `agenda` hold; calls `emit` for each.
  void Establish(State& s, std::vector<std::pair<int, Fact>>& agenda, std::vector<int>& chosen, double log_p,
                 const std::function<void(State&, const std::vector<int>&, double)>& emit);
  void AddChild(State child, int parent, int op, const std::vector<int>& assumptions, double g_cost, double g_log_p);

  const Task& task_;
  const PlannerOptions& options_;
  int num_vars_ = 0;
  int num_facts_ = 0;
  std::vector<int> fact_offset_;
  std::vector<CompiledOp> ops_;
  std::vector<int> action_ops_;
  std::vector<std::vector<int>> ops_by_pre_fact_;
  std::vector<int> ops_without_pre_;
  std::vector<std::vector<int>> assumption_achievers_;  // per fact
  std::vector<std::vector<int>> achievers_;             // per fact, every kind
  std::vector<Fact> goal_;
  std::vector<Fact> goal_physical_;
  std::vector<Fact> goal_assumable_;
  int max_chain_ = 0;

  std::vector<Node> nodes_;
  absl::flat_hash_map<std::string, std::vector<int>> labels_;
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, std::greater<>> open_;
  int incumbent_ = -1;
  double incumbent_objective_ = kInf;
  SearchStats stats_;

  // Scratch for HMax.
  std::vector<double> fact_value_;
  std::vector<char> fact_done_;
  std::vector<int> remaining_;
  std::vector<double> op_base_;
  std::vector<double> op_cost_value_;
  std::vector<double> op_log_p_value_;
  std::vector<std::pair<double, int>> heap_;
};

void Solver::Compile() {
  num_vars_ = static_cast<int>(task_.variables.size());
  fact_offset_.resize(num_vars_);
  for (int v = 0; v < num_vars_; ++v) {
    fact_offset_[v] = num_facts_;
    num_facts_ += static_cast<int>(task_.variables[v].values.size());
  }
  ops_by_pre_fact_.assign(num_facts_, {});
  assumption_achievers_.assign(num_facts_, {});
  achievers_.assign(num_facts_, {});
  int num_assumptions = 0;
  for (size_t i = 0; i < task_.operators.size(); ++i) {
    const Operator& op = task_.operators[i];
    CompiledOp c;
    c.pre = op.preconditions;
    for (const Fact& f : op.preconditions) {
      (task_.variables[f.var].assumable ? c.assumable_pre : c.physical_pre).push_back(f);
      ops_by_pre_fact_[FactIndex(f)].push_back(static_cast<int>(i));
    }
    c.num_pre = static_cast<int>(op.preconditions.size());
    if (c.num_pre == 0) ops_without_pre_.push_back(static_cast<int>(i));
    c.eff = op.effects;
    for (const Fact& f : op.effects) {
      c.eff_fact.push_back(FactIndex(f));
      achievers_[FactIndex(f)].push_back(static_cast<int>(i));
    }
    c.cost = op.cost;
    c.log_p = -std::log(op.probability);
    c.assumption = op.kind == OperatorKind::kAssumption;
    if (c.assumption) {
      ++num_assumptions;
      for (const Fact& f : op.effects) assumption_achievers_[FactIndex(f)].push_back(static_cast<int>(i));
    } else {
      action_ops_.push_back(static_cast<int>(i));
    }
    ops_.push_back(std::move(c));
  }
  goal_ = task_.goal;
  for (const Fact& f : goal_) (task_.variables[f.var].assumable ? goal_assumable_ : goal_physical_).push_back(f);
  max_chain_ = num_assumptions;
  fact_value_.resize(num_facts_);
  fact_done_.resize(num_facts_);
  remaining_.resize(ops_.size());
  op_base_.resize(ops_.size());
}

void Solver::HMax(const State& s, bool use_log_p, std::vector<double>* op_value) {
  std::fill(fact_value_.begin(), fact_value_.end(), kInf);
  std::fill(fact_done_.begin(), fact_done_.end(), 0);
  op_value->assign(ops_.size(), kInf);
  for (size_t o = 0; o < ops_.size(); ++o) {
    remaining_[o] = ops_[o].num_pre;
    op_base_[o] = 0.0;
  }
  heap_.clear();
  const auto push = [&](double value, int fact) {
    heap_.emplace_back(value, fact);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  };
  const auto fire = [&](int o, double base) {
    const double value = base + (use_log_p ? ops_[o].log_p : ops_[o].cost);
    (*op_value)[o] = value;
    for (const int f : ops_[o].eff_fact) {
      if (value < fact_value_[f]) {
        fact_value_[f] = value;
        push(value, f);
      }
    }
  };
  for (int v = 0; v < num_vars_; ++v) {
    const int f = fact_offset_[v] + s[v];
    fact_value_[f] = 0.0;
    push(0.0, f);
  }
  for (const int o : ops_without_pre_) fire(o, 0.0);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const auto [value, fact] = heap_.back();
    heap_.pop_back();
    if (fact_done_[fact] || value > fact_value_[fact]) continue;
    fact_done_[fact] = 1;
    for (const int o : ops_by_pre_fact_[fact]) {
      op_base_[o] = std::max(op_base_[o], value);
      if (--remaining_[o] == 0) fire(o, op_base_[o]);
    }
  }
}

double Solver::Bound(const State& s, double g_cost, double g_log_p) {
  if (IsGoal(s)) return Objective(g_cost, g_log_p);
  HMax(s, /*use_log_p=*/false, &op_cost_value_);
  HMax(s, /*use_log_p=*/true, &op_log_p_value_);
  double f = -kInf;
  for (const Fact& g : goal_) {
    if (s[g.var] == g.value) continue;
    double best = kInf;
    for (const int o : achievers_[FactIndex(g)]) {
      if (op_cost_value_[o] == kInf || op_log_p_value_[o] == kInf) continue;
      best = std::min(best, Objective(g_cost + op_cost_value_[o], g_log_p + op_log_p_value_[o]));
    }
    if (best == kInf) return kInf;  // dead end: the goal is unreachable even relaxed
    f = std::max(f, best);
  }
  return f;
}

void Solver::Establish(State& s, std::vector<std::pair<int, Fact>>& agenda, std::vector<int>& chosen, double log_p,
                       const std::function<void(State&, const std::vector<int>&, double)>& emit) {
  if (agenda.empty()) {
    emit(s, chosen, log_p);
    return;
  }
  const auto item = agenda.back();
  agenda.pop_back();
  if (item.first >= 0) {  // apply assumption item.first, its preconditions established
    const CompiledOp& a = ops_[item.first];
    if (Holds(s, a.pre)) {
      std::vector<uint16_t> saved;
      for (const Fact& e : a.eff) saved.push_back(s[e.var]);
      for (const Fact& e : a.eff) s[e.var] = static_cast<uint16_t>(e.value);
      chosen.push_back(item.first);
      Establish(s, agenda, chosen, log_p + a.log_p, emit);
      chosen.pop_back();
      for (size_t i = 0; i < a.eff.size(); ++i) s[a.eff[i].var] = saved[i];
    }
  } else if (s[item.second.var] == item.second.value) {
    Establish(s, agenda, chosen, log_p, emit);
  } else if (static_cast<int>(chosen.size()) < max_chain_) {
    for (const int a : assumption_achievers_[FactIndex(item.second)]) {
      if (std::find(chosen.begin(), chosen.end(), a) != chosen.end()) continue;
      const size_t mark = agenda.size();
      agenda.emplace_back(a, Fact{});
      for (auto it = ops_[a].pre.rbegin(); it != ops_[a].pre.rend(); ++it) agenda.emplace_back(-1, *it);
      Establish(s, agenda, chosen, log_p, emit);
      agenda.resize(mark);
    }
  }
  agenda.push_back(item);
}

void Solver::AddChild(State child, int parent, int op, const std::vector<int>& assumptions, double g_cost,
                      double g_log_p) {
  ++stats_.generated;
  if (IsGoal(child)) {
    const double objective = Objective(g_cost, g_log_p);
    if (!Pruned(objective)) {
      nodes_.push_back({std::move(child), parent, op, assumptions, g_cost, g_log_p, false});
      incumbent_ = static_cast<int>(nodes_.size()) - 1;
      incumbent_objective_ = objective;
    } else {
      ++stats_.pruned;
    }
    return;
  }
  std::vector<int>& labels = labels_[Key(child)];
  constexpr double kEps = 1e-12;
  for (const int id : labels) {
    const Node& other = nodes_[id];
    if (other.g_cost <= g_cost + kEps && other.g_log_p <= g_log_p + kEps) {
      ++stats_.pruned;
      return;
    }
  }
  std::erase_if(labels, [&](int id) {
    Node& other = nodes_[id];
    if (g_cost <= other.g_cost + kEps && g_log_p <= other.g_log_p + kEps) {
      other.stale = true;
      return true;
    }
    return false;
  });
  const double f = Bound(child, g_cost, g_log_p);
  if (Pruned(f)) {
    ++stats_.pruned;
    return;
  }
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({std::move(child), parent, op, assumptions, g_cost, g_log_p, false});
  labels.push_back(id);
  open_.push({f, g_cost, id});
}

void Solver::Expand(int node_id) {
  ++stats_.expanded;
  State s = nodes_[node_id].state;
  const double base_cost = nodes_[node_id].g_cost;
  const double base_log_p = nodes_[node_id].g_log_p;
  std::vector<std::pair<int, Fact>> agenda;
  std::vector<int> chosen;
  int current = -1;
  const std::function<void(State&, const std::vector<int>&, double)> emit_action =
      [&](State& after, const std::vector<int>& made, double log_p) {
        const CompiledOp& op = ops_[current];
        if (!Holds(after, op.pre)) return;  // a later assumption undid an earlier one
        State child = after;
        for (const Fact& e : op.eff) child[e.var] = static_cast<uint16_t>(e.value);
        AddChild(std::move(child), node_id, current, made, base_cost + op.cost, base_log_p + log_p + op.log_p);
      };
  for (const int o : action_ops_) {
    const CompiledOp& op = ops_[o];
    if (!Holds(s, op.physical_pre)) continue;
    current = o;
    if (Holds(s, op.assumable_pre)) {
      emit_action(s, chosen, 0.0);
      continue;
    }
    agenda.clear();
    for (auto it = op.assumable_pre.rbegin(); it != op.assumable_pre.rend(); ++it) agenda.emplace_back(-1, *it);
    Establish(s, agenda, chosen, 0.0, emit_action);
  }
  // The goal itself may need assumptions.
  if (!goal_assumable_.empty() && Holds(s, goal_physical_) && !Holds(s, goal_assumable_)) {
    const auto emit = [&](State& after, const std::vector<int>& made, double log_p) {
      if (!IsGoal(after)) return;
      AddChild(after, node_id, kGoalOp, made, base_cost, base_log_p + log_p);
    };
    agenda.clear();
    for (auto it = goal_assumable_.rbegin(); it != goal_assumable_.rend(); ++it) agenda.emplace_back(-1, *it);
    Establish(s, agenda, chosen, 0.0, emit);
  }
}

absl::StatusOr<Plan> Solver::Run() {
  State root(task_.initial_state.begin(), task_.initial_state.end());
  Plan plan;
  if (IsGoal(root)) {
    plan.outcome = PlanOutcome::kPlan;
    plan.probability = 1.0;
    return plan;
  }
  nodes_.push_back({root, -1, kRootOp, {}, 0.0, 0.0, false});
  labels_[Key(root)].push_back(0);
  const double f0 = Bound(root, 0.0, 0.0);
  if (!Pruned(f0)) open_.push({f0, 0.0, 0});
  while (!open_.empty()) {
    const OpenEntry top = open_.top();
    if (Pruned(top.f)) break;  // nothing left can beat the incumbent (or giving up)
    open_.pop();
    if (nodes_[top.node].stale) continue;
    if (stats_.expanded >= options_.max_expansions) {
      stats_.budget_exhausted = true;
      break;
    }
    Expand(top.node);
  }
  plan.stats = stats_;
  plan.optimal = !stats_.budget_exhausted;
  if (incumbent_ < 0) {
    if (options_.allow_give_up) {
      plan.outcome = PlanOutcome::kGiveUp;
      plan.objective = options_.reward;
      return plan;
    }
    if (stats_.budget_exhausted) {
      return absl::ResourceExhaustedError(
          absl::StrCat("no plan found within ", options_.max_expansions, " expansions"));
    }
    plan.outcome = PlanOutcome::kNoPlan;
    plan.objective = kInf;
    return plan;
  }
  std::vector<int> steps;
  for (int id = incumbent_; id > 0; id = nodes_[id].parent) steps.push_back(id);
  std::reverse(steps.begin(), steps.end());
  for (const int id : steps) {
    const Node& n = nodes_[id];
    plan.assumptions.insert(plan.assumptions.end(), n.assumptions.begin(), n.assumptions.end());
    if (n.op >= 0) plan.actions.push_back(n.op);
  }
  // Exact totals (products, not exp of sums) and a check of the plan against the task.
  absl::StatusOr<PlanEvaluation> eval = EvaluatePlan(task_, plan.Operators(), options_.reward);
  if (!eval.ok() || !eval->reaches_goal) {
    return absl::InternalError(
        absl::StrCat("planner produced an invalid plan: ", eval.ok() ? "goal not reached" : eval.status().ToString()));
  }
  plan.outcome = PlanOutcome::kPlan;
  plan.cost = eval->cost;
  plan.probability = eval->probability;
  plan.objective = eval->objective;
  return plan;
}

}  // namespace

std::vector<int> Plan::Operators() const {
  std::vector<int> all = assumptions;
  all.insert(all.end(), actions.begin(), actions.end());
  return all;
}

absl::StatusOr<Plan> SolveTask(const Task& task, const PlannerOptions& options) {
  if (!std::isfinite(options.reward) || options.reward < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("reward R = ", options.reward, " is not finite and >= 0"));
  }
  if (options.max_expansions <= 0) return absl::InvalidArgumentError("max_expansions must be positive");
  AVS_RETURN_IF_ERROR(ValidateTask(task));
  Solver solver(task, options);
  return solver.Run();
}

}  // namespace avs::offboard::planner
