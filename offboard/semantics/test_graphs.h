// Test helpers (header-only, for *_test.cc and the benchmark): random factor graphs and
// brute-force marginals by enumerating every assignment — an oracle independent of both BP
// and variable elimination.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "offboard/semantics/factor_graph.h"

namespace avs::offboard::semantics::testing {

// Marginals (indexed by variable id) and the partition function by enumeration.
struct BruteForce {
  std::vector<std::vector<double>> marginals;
  double partition = 0.0;
};

inline BruteForce EnumerateMarginals(const FactorGraph& g) {
  const std::vector<VariableId> vars = g.Variables();
  BruteForce out;
  out.marginals.assign(g.variable_id_bound(), {});
  for (VariableId v : vars) out.marginals[v].assign(g.Cardinality(v), 0.0);
  std::vector<int> x(g.variable_id_bound(), 0);
  const std::vector<FactorId> factors = g.Factors();
  while (true) {
    double w = 1.0;
    for (FactorId f : factors) {
      const auto scope = g.Scope(f);
      size_t index = 0;
      for (VariableId v : scope) index = index * g.Cardinality(v) + x[v];
      w *= g.Table(f)[index];
    }
    out.partition += w;
    for (VariableId v : vars) out.marginals[v][x[v]] += w;
    size_t p = 0;
    for (; p < vars.size(); ++p) {
      if (++x[vars[p]] < g.Cardinality(vars[p])) break;
      x[vars[p]] = 0;
    }
    if (p == vars.size()) break;
  }
  for (VariableId v : vars) {
    for (double& m : out.marginals[v]) m /= out.partition;
  }
  return out;
}

// A table of `size` entries drawn from exp(strength * N(0, 1)): positive, with a spread set
// by `strength` (0 = uniform; 1 = moderately informative; 3 = nearly hard).
inline std::vector<double> RandomTable(size_t size, double strength, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> t(size);
  for (double& x : t) x = std::exp(strength * normal(rng));
  return t;
}

inline double MaxDifference(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  double worst = 0.0;
  for (size_t v = 0; v < a.size() && v < b.size(); ++v) {
    for (size_t i = 0; i < a[v].size() && i < b[v].size(); ++i) worst = std::max(worst, std::fabs(a[v][i] - b[v][i]));
  }
  return worst;
}

// Every variable's BP belief, indexed by id.
inline std::vector<std::vector<double>> Beliefs(const FactorGraph& g) {
  std::vector<std::vector<double>> out(g.variable_id_bound());
  for (VariableId v : g.Variables()) out[v] = g.Belief(v).value();
  return out;
}

// A random tree: `n` variables of cardinality in [2, max_card], each attached to an earlier
// one by a pairwise factor, plus a unary factor on every variable.
inline FactorGraph RandomTree(int n, int max_card, double strength, std::mt19937_64& rng) {
  FactorGraph g;
  std::uniform_int_distribution<int> card(2, max_card);
  std::vector<VariableId> v;
  for (int i = 0; i < n; ++i) {
    v.push_back(g.AddVariable(card(rng)).value());
    const VariableId unary[1] = {v.back()};
    (void)g.AddFactor(unary, RandomTable(g.Cardinality(v.back()), strength, rng)).value();
    if (i > 0) {
      const VariableId parent = v[std::uniform_int_distribution<int>(0, i - 1)(rng)];
      const VariableId pair[2] = {parent, v.back()};
      (void)g.AddFactor(pair, RandomTable(g.Cardinality(parent) * g.Cardinality(v.back()), strength, rng)).value();
    }
  }
  return g;
}

// A random tree plus `extra_edges` pairwise factors between random pairs (loops).
inline FactorGraph RandomLoopy(int n, int max_card, int extra_edges, double strength, std::mt19937_64& rng) {
  FactorGraph g = RandomTree(n, max_card, strength, rng);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int e = 0; e < extra_edges; ++e) {
    const VariableId a = pick(rng), b = pick(rng);
    if (a == b) continue;
    const VariableId pair[2] = {a, b};
    (void)g.AddFactor(pair, RandomTable(g.Cardinality(a) * g.Cardinality(b), strength, rng)).value();
  }
  return g;
}

}  // namespace avs::offboard::semantics::testing
