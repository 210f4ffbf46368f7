// Turning SVM decision values into probabilities (paper §VI-B: "confidence measures are
// derived from the distances between the classified samples and SVM hyperplanes ... and then
// normalized to form probabilities").
//
// Platt scaling: each one-versus-rest SVM's oriented decision value f (positive on the class's
// side) becomes p = 1 / (1 + exp(A·f + B)), with A and B fitted by weighted maximum likelihood
// on held-out samples, using Platt's regularised targets t₊ = (N₊ + 1)/(N₊ + 2),
// t₋ = 1/(N₋ + 2) and the Newton method with backtracking of Lin, Lin and Weng ("A note on
// Platt's probabilistic outputs for support vector machines", 2007). The class probabilities
// are the per-class Platt outputs normalised to sum to 1, then floored (FloorAndNormalise), so
// that no class ever gets exactly 0 (the chain graph would take a zero as impossible).
//
// Pure functions, thread-safe.
#pragma once

#include <span>
#include <vector>

#include "absl/status/statusor.h"

namespace avs::offboard::place_properties {

struct PlattSigmoid {
  double a = -1.0;
  double b = 0.0;
  double operator()(double f) const;  // 1 / (1 + exp(a f + b)), computed without overflow
};

// Fits A, B to decision values `f` with binary labels `positive` and per-sample weights
// (all 1 if empty). InvalidArgument for mismatched sizes, non-finite values, negative
// weights, or no positive / no negative sample (with positive weight).
absl::StatusOr<PlattSigmoid> FitPlatt(std::span<const double> f, const std::vector<bool>& positive,
                                      std::span<const double> weights = {});

// p ← floor + (1 − K·floor)·p / Σp: sums to 1 and every entry is at least `floor`
// (0 ≤ floor < 1/K). An all-zero (or non-finite) input becomes uniform.
void FloorAndNormalise(double floor, std::vector<double>* p);

// Mean −ln p[label] over samples, with p clamped below at 1e-15. `probabilities[i]` is the
// distribution of sample i; weights as in FitPlatt (mean is weighted).
double LogLoss(const std::vector<std::vector<double>>& probabilities, std::span<const int> labels,
               std::span<const double> weights = {});

}  // namespace avs::offboard::place_properties
