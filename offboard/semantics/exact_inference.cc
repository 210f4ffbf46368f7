#include "offboard/semantics/exact_inference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "absl/strings/str_cat.h"

namespace avs::offboard::semantics {
namespace {

// A dense table over `vars` (last variable fastest).
struct Table {
  std::vector<VariableId> vars;
  std::vector<int> card;
  std::vector<double> v;
};

Table Ones(std::vector<VariableId> vars, std::vector<int> card) {
  size_t size = 1;
  for (int c : card) size *= static_cast<size_t>(c);
  return {std::move(vars), std::move(card), std::vector<double>(size, 1.0)};
}

// Calls fn(i, j) for every entry i of `big` with j the index of the matching entry of a
// table over `small_vars` (a subset of big.vars) with cardinalities `small_card`.
template <typename Fn>
void ForEachAligned(const Table& big, std::span<const VariableId> small_vars, std::span<const int> small_card, Fn&& fn) {
  const int n = static_cast<int>(big.vars.size());
  std::vector<int64_t> stride(n, 0);
  int64_t s = 1;
  for (int q = static_cast<int>(small_vars.size()) - 1; q >= 0; --q) {
    const int p = static_cast<int>(std::find(big.vars.begin(), big.vars.end(), small_vars[q]) - big.vars.begin());
    stride[p] = s;
    s *= small_card[q];
  }
  std::vector<int> x(n, 0);
  int64_t j = 0;
  const int64_t size = static_cast<int64_t>(big.v.size());
  for (int64_t i = 0; i < size; ++i) {
    fn(i, j);
    for (int p = n - 1; p >= 0; --p) {
      j += stride[p];
      if (++x[p] < big.card[p]) break;
      j -= stride[p] * big.card[p];
      x[p] = 0;
    }
  }
}

void MultiplyIn(Table& big, std::span<const VariableId> vars, std::span<const int> card, std::span<const double> values) {
  ForEachAligned(big, vars, card, [&](int64_t i, int64_t j) { big.v[i] *= values[j]; });
}
void MultiplyIn(Table& big, const Table& small) { MultiplyIn(big, small.vars, small.card, small.v); }

// big /= small with 0 / 0 = 0 (the Hugin convention: where the separator message is 0, so
// is the belief).
void DivideIn(Table& big, const Table& small) {
  ForEachAligned(big, small.vars, small.card, [&](int64_t i, int64_t j) {
    big.v[i] = small.v[j] == 0.0 ? 0.0 : big.v[i] / small.v[j];
  });
}

// Sums `big` onto `keep` (a subset of big.vars, kept in big's order).
Table SumOnto(const Table& big, const std::vector<VariableId>& keep) {
  std::vector<VariableId> vars;
  std::vector<int> card;
  for (size_t p = 0; p < big.vars.size(); ++p) {
    if (std::find(keep.begin(), keep.end(), big.vars[p]) != keep.end()) {
      vars.push_back(big.vars[p]);
      card.push_back(big.card[p]);
    }
  }
  Table out = Ones(std::move(vars), std::move(card));
  std::fill(out.v.begin(), out.v.end(), 0.0);
  ForEachAligned(big, out.vars, out.card, [&](int64_t i, int64_t j) { out.v[j] += big.v[i]; });
  return out;
}

// Normalises to sum 1 and returns the sum (0 if it is 0 or not finite: left unchanged).
double Normalise(Table& t) {
  double s = 0.0;
  for (double x : t.v) s += x;
  if (!(s > 0.0) || !std::isfinite(s)) return 0.0;
  for (double& x : t.v) x /= s;
  return s;
}

// Neighbours of every variable id: the variables it shares a factor with.
std::vector<std::set<VariableId>> InteractionGraph(const FactorGraph& graph) {
  std::vector<std::set<VariableId>> adj(graph.variable_id_bound());
  for (FactorId f : graph.Factors()) {
    const auto scope = graph.Scope(f);
    for (VariableId a : scope) {
      for (VariableId b : scope) {
        if (a != b) adj[a].insert(b);
      }
    }
  }
  return adj;
}

// Eliminates v from the interaction graph: its neighbours become pairwise adjacent.
void Eliminate(std::vector<std::set<VariableId>>& adj, VariableId v) {
  for (VariableId a : adj[v]) {
    adj[a].erase(v);
    for (VariableId b : adj[v]) {
      if (a != b) adj[a].insert(b);
    }
  }
}

}  // namespace

EliminationPlan PlanElimination(const FactorGraph& graph, EliminationHeuristic heuristic) {
  const int bound = graph.variable_id_bound();
  std::vector<std::set<VariableId>> adj = InteractionGraph(graph);
  std::vector<char> remaining(bound, 0);
  int left = 0;
  for (VariableId v : graph.Variables()) remaining[v] = 1, ++left;

  auto table_size = [&](VariableId v) {
    double size = graph.Cardinality(v);
    for (VariableId u : adj[v]) size *= graph.Cardinality(u);
    return size;
  };
  auto score = [&](VariableId v) -> double {
    if (heuristic == EliminationHeuristic::kMinDegree) return static_cast<double>(adj[v].size());
    int64_t fill = 0;
    for (auto a = adj[v].begin(); a != adj[v].end(); ++a) {
      for (auto b = std::next(a); b != adj[v].end(); ++b) fill += !adj[*a].contains(*b);
    }
    return static_cast<double>(fill);
  };
  std::vector<double> scores(bound, 0.0), sizes(bound, 0.0);
  for (VariableId v : graph.Variables()) scores[v] = score(v), sizes[v] = table_size(v);

  EliminationPlan plan;
  while (left > 0) {
    VariableId best = -1;
    for (VariableId v = 0; v < bound; ++v) {
      if (!remaining[v]) continue;
      if (best < 0 || scores[v] < scores[best] || (scores[v] == scores[best] && sizes[v] < sizes[best])) best = v;
    }
    plan.order.push_back(best);
    const double entries = sizes[best];
    plan.largest_table_entries = std::max<int64_t>(
        plan.largest_table_entries,
        entries > 9e18 ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(entries));
    plan.induced_width = std::max(plan.induced_width, static_cast<int>(adj[best].size()));
    Eliminate(adj, best);
    std::set<VariableId> touched;
    for (VariableId a : adj[best]) {
      touched.insert(a);
      touched.insert(adj[a].begin(), adj[a].end());
    }
    adj[best].clear();
    remaining[best] = 0;
    --left;
    for (VariableId t : touched) {
      if (remaining[t]) scores[t] = score(t), sizes[t] = table_size(t);
    }
  }
  return plan;
}

absl::StatusOr<ExactResult> ExactMarginals(const FactorGraph& graph, const ExactOptions& options) {
  ExactResult result;
  result.plan = PlanElimination(graph, options.heuristic);
  if (result.plan.largest_table_entries > options.max_table_entries) {
    return absl::ResourceExhaustedError(absl::StrCat("exact inference needs a clique table of ",
                                                     result.plan.largest_table_entries, " entries (induced width ",
                                                     result.plan.induced_width, "), more than the limit of ",
                                                     options.max_table_entries));
  }
  const std::vector<VariableId>& order = result.plan.order;
  const int n = static_cast<int>(order.size());
  const int bound = graph.variable_id_bound();
  std::vector<int> position(bound, -1);
  for (int i = 0; i < n; ++i) position[order[i]] = i;

  // Cliques: the eliminated variable and its neighbours at that time (replayed).
  std::vector<std::set<VariableId>> adj = InteractionGraph(graph);
  std::vector<Table> acc(n);  // clique potential times the messages from its children
  std::vector<std::vector<VariableId>> separator(n);
  std::vector<int> parent(n, -1);
  std::vector<std::vector<int>> children(n);
  for (int i = 0; i < n; ++i) {
    const VariableId v = order[i];
    std::vector<VariableId> vars{v};
    std::vector<int> card{graph.Cardinality(v)};
    int first = n;
    for (VariableId u : adj[v]) {
      vars.push_back(u);
      card.push_back(graph.Cardinality(u));
      separator[i].push_back(u);
      first = std::min(first, position[u]);
    }
    if (first < n) {
      parent[i] = first;
      children[first].push_back(i);
    }
    Eliminate(adj, v);
    adj[v].clear();
    acc[i] = Ones(std::move(vars), std::move(card));
  }
  // Each factor goes to the clique of its first-eliminated variable, which holds its scope.
  for (FactorId f : graph.Factors()) {
    const auto scope = graph.Scope(f);
    int home = n;
    for (VariableId u : scope) home = std::min(home, position[u]);
    std::vector<int> card;
    for (VariableId u : scope) card.push_back(graph.Cardinality(u));
    MultiplyIn(acc[home], scope, card, graph.Table(f));
  }

  // Upward pass, in elimination order (children come before their parent).
  std::vector<Table> up(n);
  double log_z = 0.0;
  for (int i = 0; i < n; ++i) {
    if (parent[i] < 0) {
      double s = 0.0;
      for (double x : acc[i].v) s += x;
      if (!(s > 0.0) || !std::isfinite(s)) {
        return absl::FailedPreconditionError("contradictory evidence: every assignment has probability 0");
      }
      log_z += std::log(s);
      continue;
    }
    up[i] = SumOnto(acc[i], separator[i]);
    const double s = Normalise(up[i]);
    if (s == 0.0) return absl::FailedPreconditionError("contradictory evidence: every assignment has probability 0");
    log_z += std::log(s);
    MultiplyIn(acc[parent[i]], up[i]);
  }
  result.log_partition = log_z;

  // Downward pass: full clique beliefs, messages to children, marginals.
  result.marginals.assign(bound, {});
  std::vector<Table> down(n);
  for (int i = n - 1; i >= 0; --i) {
    Table belief = acc[i];
    if (parent[i] >= 0) MultiplyIn(belief, down[i]);
    if (Normalise(belief) == 0.0) {
      return absl::FailedPreconditionError("contradictory evidence: every assignment has probability 0");
    }
    Table m = SumOnto(belief, {order[i]});
    Normalise(m);
    result.marginals[order[i]] = std::move(m.v);
    for (int c : children[i]) {
      Table b = belief;
      DivideIn(b, up[c]);
      down[c] = SumOnto(b, separator[c]);
      Normalise(down[c]);
    }
  }
  return result;
}

}  // namespace avs::offboard::semantics
