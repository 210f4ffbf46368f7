// Exact marginals of a FactorGraph by variable elimination (DESIGN.md §3 step 4: "exact
// inference where the graph allows and for testing").
//
// A greedy elimination order (min-fill or min-degree) is planned on the interaction graph;
// the cliques that elimination creates form a clique tree (each clique's parent is the clique
// of the first-eliminated variable of its separator), and one upward and one downward pass of
// sum-product over that tree gives every single-variable marginal at about twice the cost of
// a single elimination. Cost is exponential in the induced width: the plan reports the largest
// clique table and inference refuses (ResourceExhausted) beyond a limit.
//
// Pure functions of the graph; the graph's BP messages are neither used nor changed.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "offboard/semantics/factor_graph.h"

namespace avs::offboard::semantics {

enum class EliminationHeuristic {
  kMinFill,    // eliminate the variable adding the fewest fill-in edges
  kMinDegree,  // eliminate the variable with the fewest neighbours
};

struct EliminationPlan {
  std::vector<VariableId> order;      // every live variable once
  int64_t largest_table_entries = 0;  // entries of the largest clique table
  int induced_width = 0;              // largest clique size - 1
};

struct ExactOptions {
  EliminationHeuristic heuristic = EliminationHeuristic::kMinFill;
  // ResourceExhausted if a clique table would have more entries than this.
  int64_t max_table_entries = int64_t{1} << 22;
};

struct ExactResult {
  // marginals[v] for every live variable id v (empty for ids not in use).
  std::vector<std::vector<double>> marginals;
  // ln of the partition function: sum over all assignments of the product of all factors.
  double log_partition = 0.0;
  EliminationPlan plan;
};

// Greedy elimination order with ties broken by smaller clique table, then lower id.
EliminationPlan PlanElimination(const FactorGraph& graph, EliminationHeuristic heuristic);

// ResourceExhausted beyond options.max_table_entries; FailedPrecondition if the factors
// give every assignment probability 0 (contradictory evidence).
absl::StatusOr<ExactResult> ExactMarginals(const FactorGraph& graph, const ExactOptions& options = {});

}  // namespace avs::offboard::semantics
