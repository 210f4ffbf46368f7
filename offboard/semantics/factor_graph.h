// A factor graph over discrete variables with sum-product (loopy) belief propagation — the
// inference engine of the chain-graph model (paper §VI-B; DESIGN.md §3 step 4). Exact
// inference on the same graph lives in exact_inference.h.
//
// Variables have a finite cardinality; a factor is a non-negative table over an ordered
// scope of distinct variables, stored row-major with the LAST scope variable varying
// fastest (a pairwise factor over (a, b) has table[a * |b| + b]). Directed CPDs p(b | a) are
// just factors whose rows sum to 1.
//
// Ids are stable: removing a variable or factor frees its id for reuse by a later Add, and
// leaves every other id valid. The graph keeps its BP messages between runs, so after a
// change (a new factor table, an added room) a new run starts from the previous fixed point
// (warm start); messages of added factors start uniform.
//
// BP runs a serial schedule: factors in reverse breadth-first order, then forward, and so
// on, so that on a tree (forest) one backward and one forward sweep make every message exact
// and the third sweep confirms convergence. Messages are kept normalised (sum 1) in linear
// space; damping mixes the previous message into the new one. Beliefs are exact marginals
// on forests and the Bethe approximation elsewhere.
//
// Not thread-safe; one graph per model. No allocation-free guarantee (this is not RT code).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace avs::offboard::semantics {

using VariableId = int32_t;
using FactorId = int32_t;

struct BpOptions {
  // Fraction of the previous message kept in each update, [0, 1).
  double damping = 0.0;
  // Converged when no message entry changed by more than this in a full sweep, > 0.
  double tolerance = 1e-9;
  // Sweeps over all factors, >= 1.
  int max_iterations = 200;
  // Start from the stored messages (false: from uniform messages).
  bool warm_start = true;
};

struct BpResult {
  bool converged = false;
  int iterations = 0;       // sweeps run
  double max_change = 0.0;  // largest message change in the last sweep
};

absl::Status ValidateBpOptions(const BpOptions& options);

class FactorGraph {
 public:
  // InvalidArgument if cardinality < 1.
  absl::StatusOr<VariableId> AddVariable(int cardinality);
  // InvalidArgument for unknown or repeated variables, an empty scope, a table of the wrong
  // size, or entries that are negative or not finite.
  absl::StatusOr<FactorId> AddFactor(std::span<const VariableId> scope, std::span<const double> table);
  // Replaces a factor's table (same scope); its messages are kept for a warm start.
  absl::Status SetFactorTable(FactorId factor, std::span<const double> table);
  absl::Status RemoveFactor(FactorId factor);
  // FailedPrecondition while factors still use the variable.
  absl::Status RemoveVariable(VariableId variable);

  bool IsVariable(VariableId v) const;
  bool IsFactor(FactorId f) const;
  int Cardinality(VariableId v) const;                   // requires IsVariable(v)
  std::span<const VariableId> Scope(FactorId f) const;   // requires IsFactor(f)
  std::span<const double> Table(FactorId f) const;       // requires IsFactor(f)
  // Live ids in increasing order.
  std::vector<VariableId> Variables() const;
  std::vector<FactorId> Factors() const;
  int num_variables() const { return num_live_variables_; }
  int num_factors() const { return num_live_factors_; }
  // Upper bound (exclusive) of every id handed out so far.
  int variable_id_bound() const { return static_cast<int>(variables_.size()); }
  int factor_id_bound() const { return static_cast<int>(factors_.size()); }
  // Factors using a variable.
  std::vector<FactorId> FactorsOf(VariableId v) const;

  // True if the factor graph (variables and factors as nodes, scope membership as edges)
  // has no cycle, i.e. BP is exact.
  bool IsForest() const;

  // Sum-product BP. InvalidArgument for bad options; FailedPrecondition if the evidence is
  // contradictory (a message or a final belief with all entries 0). Non-convergence is not an
  // error: see BpResult::converged.
  absl::StatusOr<BpResult> RunBeliefPropagation(const BpOptions& options = {});
  void ResetMessages();

  // The belief of a variable (normalised product of its incoming messages; uniform for a
  // variable without factors), after RunBeliefPropagation. FailedPrecondition if all zero.
  absl::StatusOr<std::vector<double>> Belief(VariableId v) const;
  // The normalised factor belief (table times incoming variable messages), in table layout.
  absl::StatusOr<std::vector<double>> FactorBelief(FactorId f) const;

 private:
  struct Variable {
    bool live = false;
    int cardinality = 0;
    // Factors using the variable and the variable's position in their scope.
    std::vector<std::pair<FactorId, int>> factors;
  };
  struct Factor {
    bool live = false;
    std::vector<VariableId> scope;
    std::vector<int> cardinality;
    std::vector<double> table;
    // Message factor -> scope[i] at offset[i], cardinality[i] entries, normalised.
    std::vector<int> offset;
    std::vector<double> message;
  };

  absl::Status CheckTable(std::span<const int> cardinality, std::span<const double> table) const;
  // Normalised product of the messages into `v` from every factor but `except` (-1: none).
  // Returns false if all entries are 0.
  bool VariableToFactor(VariableId v, FactorId except, double* out) const;
  // Recomputes every outgoing message of `f`; updates *max_change. False on an all-zero message.
  bool UpdateFactor(FactorId f, double damping, double* max_change);
  void BuildSchedule();
  void DetachFactor(FactorId f);

  std::vector<Variable> variables_;
  std::vector<Factor> factors_;
  std::vector<VariableId> free_variables_;
  std::vector<FactorId> free_factors_;
  int num_live_variables_ = 0;
  int num_live_factors_ = 0;
  std::vector<FactorId> schedule_;  // breadth-first factor order
  bool schedule_dirty_ = true;
  // Scratch space for the messages into the factor being updated.
  std::vector<double> scratch_in_;
  std::vector<double> scratch_out_;
};

}  // namespace avs::offboard::semantics
