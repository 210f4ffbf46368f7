#include "offboard/semantics/factor_graph.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

#include "absl/strings/str_cat.h"

namespace avs::offboard::semantics {
namespace {

// Normalises in place; returns false (leaving the values) if they sum to 0 or not finite.
bool NormaliseInPlace(double* v, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += v[i];
  if (!(s > 0.0) || !std::isfinite(s)) return false;
  const double inv = 1.0 / s;
  for (int i = 0; i < n; ++i) v[i] *= inv;
  return true;
}

// The most recently freed id, or a new slot at the end.
template <typename Slot>
int32_t TakeId(std::vector<int32_t>& free_ids, std::vector<Slot>& slots) {
  if (!free_ids.empty()) {
    const int32_t id = free_ids.back();
    free_ids.pop_back();
    return id;
  }
  slots.emplace_back();
  return static_cast<int32_t>(slots.size()) - 1;
}

}  // namespace

absl::Status ValidateBpOptions(const BpOptions& o) {
  if (!(o.damping >= 0.0 && o.damping < 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat("BP damping must be in [0, 1), got ", o.damping));
  }
  if (!(o.tolerance > 0.0) || !std::isfinite(o.tolerance)) {
    return absl::InvalidArgumentError(absl::StrCat("BP tolerance must be a positive number, got ", o.tolerance));
  }
  if (o.max_iterations < 1) {
    return absl::InvalidArgumentError(absl::StrCat("BP max_iterations must be >= 1, got ", o.max_iterations));
  }
  return absl::OkStatus();
}

absl::StatusOr<VariableId> FactorGraph::AddVariable(int cardinality) {
  if (cardinality < 1) return absl::InvalidArgumentError(absl::StrCat("variable cardinality must be >= 1, got ", cardinality));
  const VariableId id = TakeId(free_variables_, variables_);
  Variable& v = variables_[id];
  v.live = true;
  v.cardinality = cardinality;
  v.factors.clear();
  ++num_live_variables_;
  schedule_dirty_ = true;
  return id;
}

absl::Status FactorGraph::CheckTable(std::span<const int> cardinality, std::span<const double> table) const {
  size_t size = 1;
  for (int c : cardinality) size *= static_cast<size_t>(c);
  if (table.size() != size) {
    return absl::InvalidArgumentError(absl::StrCat("factor table has ", table.size(), " entries, the scope needs ", size));
  }
  for (size_t i = 0; i < table.size(); ++i) {
    if (!std::isfinite(table[i]) || table[i] < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("factor table entry ", i, " is ", table[i], ", expected a finite number >= 0"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<FactorId> FactorGraph::AddFactor(std::span<const VariableId> scope, std::span<const double> table) {
  if (scope.empty()) return absl::InvalidArgumentError("factor scope is empty");
  std::vector<int> cardinality;
  for (size_t i = 0; i < scope.size(); ++i) {
    if (!IsVariable(scope[i])) return absl::InvalidArgumentError(absl::StrCat("factor scope names unknown variable ", scope[i]));
    for (size_t j = 0; j < i; ++j) {
      if (scope[j] == scope[i]) return absl::InvalidArgumentError(absl::StrCat("factor scope repeats variable ", scope[i]));
    }
    cardinality.push_back(variables_[scope[i]].cardinality);
  }
  if (absl::Status s = CheckTable(cardinality, table); !s.ok()) return s;
  const FactorId id = TakeId(free_factors_, factors_);
  Factor& f = factors_[id];
  f.live = true;
  f.scope.assign(scope.begin(), scope.end());
  f.cardinality = std::move(cardinality);
  f.table.assign(table.begin(), table.end());
  f.offset.resize(scope.size());
  int total = 0;
  for (size_t i = 0; i < scope.size(); ++i) {
    f.offset[i] = total;
    total += f.cardinality[i];
  }
  f.message.resize(total);
  for (size_t i = 0; i < scope.size(); ++i) {
    std::fill_n(f.message.begin() + f.offset[i], f.cardinality[i], 1.0 / f.cardinality[i]);
    variables_[scope[i]].factors.emplace_back(id, static_cast<int>(i));
  }
  ++num_live_factors_;
  schedule_dirty_ = true;
  return id;
}

absl::Status FactorGraph::SetFactorTable(FactorId factor, std::span<const double> table) {
  if (!IsFactor(factor)) return absl::InvalidArgumentError(absl::StrCat("unknown factor ", factor));
  Factor& f = factors_[factor];
  if (absl::Status s = CheckTable(f.cardinality, table); !s.ok()) return s;
  f.table.assign(table.begin(), table.end());
  return absl::OkStatus();
}

void FactorGraph::DetachFactor(FactorId id) {
  for (VariableId v : factors_[id].scope) {
    auto& list = variables_[v].factors;
    list.erase(std::remove_if(list.begin(), list.end(), [id](const auto& e) { return e.first == id; }), list.end());
  }
}

absl::Status FactorGraph::RemoveFactor(FactorId factor) {
  if (!IsFactor(factor)) return absl::InvalidArgumentError(absl::StrCat("unknown factor ", factor));
  DetachFactor(factor);
  Factor& f = factors_[factor];
  f.live = false;
  f.scope.clear();
  f.cardinality.clear();
  f.table.clear();
  f.offset.clear();
  f.message.clear();
  free_factors_.push_back(factor);
  --num_live_factors_;
  schedule_dirty_ = true;
  return absl::OkStatus();
}

absl::Status FactorGraph::RemoveVariable(VariableId variable) {
  if (!IsVariable(variable)) return absl::InvalidArgumentError(absl::StrCat("unknown variable ", variable));
  if (!variables_[variable].factors.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("variable ", variable, " is still used by ",
                                                      variables_[variable].factors.size(), " factors"));
  }
  variables_[variable].live = false;
  free_variables_.push_back(variable);
  --num_live_variables_;
  schedule_dirty_ = true;
  return absl::OkStatus();
}

bool FactorGraph::IsVariable(VariableId v) const {
  return v >= 0 && v < static_cast<VariableId>(variables_.size()) && variables_[v].live;
}
bool FactorGraph::IsFactor(FactorId f) const {
  return f >= 0 && f < static_cast<FactorId>(factors_.size()) && factors_[f].live;
}
int FactorGraph::Cardinality(VariableId v) const { return variables_[v].cardinality; }
std::span<const VariableId> FactorGraph::Scope(FactorId f) const { return factors_[f].scope; }
std::span<const double> FactorGraph::Table(FactorId f) const { return factors_[f].table; }

std::vector<VariableId> FactorGraph::Variables() const {
  std::vector<VariableId> out;
  for (size_t i = 0; i < variables_.size(); ++i) {
    if (variables_[i].live) out.push_back(static_cast<VariableId>(i));
  }
  return out;
}

std::vector<FactorId> FactorGraph::Factors() const {
  std::vector<FactorId> out;
  for (size_t i = 0; i < factors_.size(); ++i) {
    if (factors_[i].live) out.push_back(static_cast<FactorId>(i));
  }
  return out;
}

std::vector<FactorId> FactorGraph::FactorsOf(VariableId v) const {
  std::vector<FactorId> out;
  if (!IsVariable(v)) return out;
  for (const auto& [f, pos] : variables_[v].factors) out.push_back(f);
  return out;
}

bool FactorGraph::IsForest() const {
  const int nv = static_cast<int>(variables_.size());
  std::vector<int> parent(nv + factors_.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t f = 0; f < factors_.size(); ++f) {
    if (!factors_[f].live) continue;
    for (VariableId v : factors_[f].scope) {
      const int a = find(nv + static_cast<int>(f)), b = find(v);
      if (a == b) return false;
      parent[a] = b;
    }
  }
  return true;
}

void FactorGraph::ResetMessages() {
  for (Factor& f : factors_) {
    if (!f.live) continue;
    for (size_t i = 0; i < f.scope.size(); ++i) {
      std::fill_n(f.message.begin() + f.offset[i], f.cardinality[i], 1.0 / f.cardinality[i]);
    }
  }
}

bool FactorGraph::VariableToFactor(VariableId v, FactorId except, double* out) const {
  const Variable& var = variables_[v];
  const int k = var.cardinality;
  std::fill_n(out, k, 1.0);
  int since_rescale = 0;
  for (const auto& [g, pos] : var.factors) {
    if (g == except) continue;
    const Factor& f = factors_[g];
    const double* m = f.message.data() + f.offset[pos];
    for (int x = 0; x < k; ++x) out[x] *= m[x];
    // Hundreds of normalised messages could underflow; rescale now and then.
    if (++since_rescale == 32) {
      since_rescale = 0;
      const double top = *std::max_element(out, out + k);
      if (!(top > 0.0)) return false;
      for (int x = 0; x < k; ++x) out[x] /= top;
    }
  }
  return NormaliseInPlace(out, k);
}

bool FactorGraph::UpdateFactor(FactorId id, double damping, double* max_change) {
  Factor& f = factors_[id];
  const int arity = static_cast<int>(f.scope.size());
  const int total = static_cast<int>(f.message.size());
  scratch_in_.resize(total);
  scratch_out_.assign(total, 0.0);
  double* in = scratch_in_.data();
  double* out = scratch_out_.data();
  if (arity == 1) {
    std::copy(f.table.begin(), f.table.end(), out);
  } else {
    for (int i = 0; i < arity; ++i) {
      if (!VariableToFactor(f.scope[i], id, in + f.offset[i])) return false;
    }
    if (arity == 2) {
      const int ka = f.cardinality[0], kb = f.cardinality[1];
      const double* ma = in;
      const double* mb = in + ka;
      double* oa = out;
      double* ob = out + ka;
      for (int a = 0; a < ka; ++a) {
        const double* row = f.table.data() + static_cast<size_t>(a) * kb;
        double sa = 0.0;
        for (int b = 0; b < kb; ++b) {
          sa += row[b] * mb[b];
          ob[b] += row[b] * ma[a];
        }
        oa[a] = sa;
      }
    } else {
      // Odometer over the table, last scope variable fastest.
      std::vector<int> x(arity, 0);
      for (size_t e = 0; e < f.table.size(); ++e) {
        const double t = f.table[e];
        if (t != 0.0) {
          for (int i = 0; i < arity; ++i) {
            double w = t;
            for (int j = 0; j < arity; ++j) {
              if (j != i) w *= in[f.offset[j] + x[j]];
            }
            out[f.offset[i] + x[i]] += w;
          }
        }
        for (int j = arity - 1; j >= 0; --j) {
          if (++x[j] < f.cardinality[j]) break;
          x[j] = 0;
        }
      }
    }
  }
  for (int i = 0; i < arity; ++i) {
    double* o = out + f.offset[i];
    if (!NormaliseInPlace(o, f.cardinality[i])) return false;
    double* m = f.message.data() + f.offset[i];
    for (int k = 0; k < f.cardinality[i]; ++k) {
      const double next = (1.0 - damping) * o[k] + damping * m[k];
      *max_change = std::max(*max_change, std::fabs(next - m[k]));
      m[k] = next;
    }
  }
  return true;
}

void FactorGraph::BuildSchedule() {
  schedule_.clear();
  std::vector<char> var_seen(variables_.size(), 0), factor_seen(factors_.size(), 0);
  std::vector<VariableId> roots = Variables();
  // Highest-degree variables first: they make the shallowest breadth-first trees.
  std::stable_sort(roots.begin(), roots.end(), [&](VariableId a, VariableId b) {
    return variables_[a].factors.size() > variables_[b].factors.size();
  });
  std::deque<VariableId> queue;
  for (VariableId root : roots) {
    if (var_seen[root]) continue;
    var_seen[root] = 1;
    queue.push_back(root);
    while (!queue.empty()) {
      const VariableId v = queue.front();
      queue.pop_front();
      for (const auto& [g, pos] : variables_[v].factors) {
        if (factor_seen[g]) continue;
        factor_seen[g] = 1;
        schedule_.push_back(g);
        for (VariableId u : factors_[g].scope) {
          if (!var_seen[u]) {
            var_seen[u] = 1;
            queue.push_back(u);
          }
        }
      }
    }
  }
  schedule_dirty_ = false;
}

absl::StatusOr<BpResult> FactorGraph::RunBeliefPropagation(const BpOptions& options) {
  if (absl::Status s = ValidateBpOptions(options); !s.ok()) return s;
  if (!options.warm_start) ResetMessages();
  if (schedule_dirty_) BuildSchedule();
  BpResult result;
  for (int it = 0; it < options.max_iterations; ++it) {
    double change = 0.0;
    const bool backward = it % 2 == 0;
    const int n = static_cast<int>(schedule_.size());
    for (int k = 0; k < n; ++k) {
      const FactorId f = schedule_[backward ? n - 1 - k : k];
      if (!UpdateFactor(f, options.damping, &change)) {
        return absl::FailedPreconditionError(absl::StrCat(
            "contradictory evidence: every state of a variable of factor ", f, " has probability 0"));
      }
    }
    result.iterations = it + 1;
    result.max_change = change;
    if (change < options.tolerance) {
      result.converged = true;
      break;
    }
  }
  // Messages can all be fine while a variable's incoming messages exclude each other.
  std::vector<double> belief;
  for (VariableId v = 0; v < static_cast<VariableId>(variables_.size()); ++v) {
    if (!variables_[v].live) continue;
    belief.resize(variables_[v].cardinality);
    if (!VariableToFactor(v, -1, belief.data())) {
      return absl::FailedPreconditionError(
          absl::StrCat("contradictory evidence: variable ", v, " has no possible state"));
    }
  }
  return result;
}

absl::StatusOr<std::vector<double>> FactorGraph::Belief(VariableId v) const {
  if (!IsVariable(v)) return absl::InvalidArgumentError(absl::StrCat("unknown variable ", v));
  std::vector<double> b(variables_[v].cardinality);
  if (!VariableToFactor(v, -1, b.data())) {
    return absl::FailedPreconditionError(absl::StrCat("contradictory evidence: variable ", v, " has no possible state"));
  }
  return b;
}

absl::StatusOr<std::vector<double>> FactorGraph::FactorBelief(FactorId id) const {
  if (!IsFactor(id)) return absl::InvalidArgumentError(absl::StrCat("unknown factor ", id));
  const Factor& f = factors_[id];
  const int arity = static_cast<int>(f.scope.size());
  std::vector<double> in(f.message.size());
  for (int i = 0; i < arity; ++i) {
    if (!VariableToFactor(f.scope[i], id, in.data() + f.offset[i])) {
      return absl::FailedPreconditionError("contradictory evidence");
    }
  }
  std::vector<double> b(f.table);
  std::vector<int> x(arity, 0);
  for (size_t e = 0; e < b.size(); ++e) {
    for (int j = 0; j < arity; ++j) b[e] *= in[f.offset[j] + x[j]];
    for (int j = arity - 1; j >= 0; --j) {
      if (++x[j] < f.cardinality[j]) break;
      x[j] = 0;
    }
  }
  if (!NormaliseInPlace(b.data(), static_cast<int>(b.size()))) {
    return absl::FailedPreconditionError("contradictory evidence");
  }
  return b;
}

}  // namespace avs::offboard::semantics
