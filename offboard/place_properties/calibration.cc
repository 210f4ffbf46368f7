#include "offboard/place_properties/calibration.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace avs::offboard::place_properties {

double PlattSigmoid::operator()(double f) const {
  const double z = a * f + b;
  // 1 / (1 + e^z), written so that neither branch overflows.
  return z >= 0.0 ? std::exp(-z) / (1.0 + std::exp(-z)) : 1.0 / (1.0 + std::exp(z));
}

absl::StatusOr<PlattSigmoid> FitPlatt(std::span<const double> f, const std::vector<bool>& positive,
                                      std::span<const double> weights) {
  const size_t n = f.size();
  if (positive.size() != n || (!weights.empty() && weights.size() != n)) {
    return absl::InvalidArgumentError(absl::StrCat("Platt fit: ", n, " decision values, ", positive.size(), " labels, ",
                                                   weights.size(), " weights"));
  }
  double n_pos = 0.0, n_neg = 0.0;  // sample counts (for the targets)
  double w_pos = 0.0, w_neg = 0.0;  // weight sums (for the starting point)
  for (size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!std::isfinite(f[i]) || !std::isfinite(w) || w < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("Platt fit: sample ", i, " has a non-finite value or bad weight"));
    }
    if (w == 0.0) continue;
    (positive[i] ? n_pos : n_neg) += 1.0;
    (positive[i] ? w_pos : w_neg) += w;
  }
  if (n_pos == 0.0 || n_neg == 0.0) {
    return absl::InvalidArgumentError("Platt fit needs positive and negative samples");
  }
  const double t_pos = (n_pos + 1.0) / (n_pos + 2.0);
  const double t_neg = 1.0 / (n_neg + 2.0);
  std::vector<double> t(n), w(n);
  for (size_t i = 0; i < n; ++i) {
    t[i] = positive[i] ? t_pos : t_neg;
    w[i] = weights.empty() ? 1.0 : weights[i];
  }
  // Objective: weighted cross-entropy between targets and 1/(1+exp(a f + b)).
  auto objective = [&](double a, double b) {
    double v = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double z = a * f[i] + b;
      // -(t log p + (1-t) log(1-p)) with p = 1/(1+e^z) equals t z' ... written stably:
      v += w[i] * (z >= 0.0 ? t[i] * z + std::log1p(std::exp(-z)) : (t[i] - 1.0) * z + std::log1p(std::exp(z)));
    }
    return v;
  };
  double a = 0.0;
  double b = std::log((w_neg + 1.0) / (w_pos + 1.0));
  double value = objective(a, b);
  constexpr double kSigma = 1e-12;  // keeps the Hessian positive definite
  for (int iter = 0; iter < 100; ++iter) {
    double h11 = kSigma, h22 = kSigma, h21 = 0.0, g1 = 0.0, g2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double z = a * f[i] + b;
      double p, q;  // p = 1/(1+e^z), q = 1 - p
      if (z >= 0.0) {
        p = std::exp(-z) / (1.0 + std::exp(-z));
        q = 1.0 / (1.0 + std::exp(-z));
      } else {
        p = 1.0 / (1.0 + std::exp(z));
        q = std::exp(z) / (1.0 + std::exp(z));
      }
      const double d2 = w[i] * p * q;
      h11 += f[i] * f[i] * d2;
      h22 += d2;
      h21 += f[i] * d2;
      const double d1 = w[i] * (t[i] - p);
      g1 += f[i] * d1;
      g2 += d1;
    }
    if (std::fabs(g1) < 1e-6 && std::fabs(g2) < 1e-6) break;
    const double det = h11 * h22 - h21 * h21;
    const double da = -(h22 * g1 - h21 * g2) / det;
    const double db = -(-h21 * g1 + h11 * g2) / det;
    const double gd = g1 * da + g2 * db;
    double step = 1.0;
    bool moved = false;
    while (step >= 1e-10) {
      const double na = a + step * da, nb = b + step * db;
      const double nv = objective(na, nb);
      if (nv < value + 1e-4 * step * gd) {
        a = na, b = nb, value = nv;
        moved = true;
        break;
      }
      step *= 0.5;
    }
    if (!moved) break;
  }
  return PlattSigmoid{a, b};
}

void FloorAndNormalise(double floor, std::vector<double>* p) {
  if (p->empty()) return;
  const double k = static_cast<double>(p->size());
  floor = std::clamp(floor, 0.0, (1.0 - 1e-9) / k);
  double sum = 0.0;
  bool finite = true;
  for (double v : *p) {
    finite = finite && std::isfinite(v) && v >= 0.0;
    sum += v;
  }
  for (double& v : *p) {
    const double share = finite && sum > 0.0 ? v / sum : 1.0 / k;
    v = floor + (1.0 - k * floor) * share;
  }
}

double LogLoss(const std::vector<std::vector<double>>& probabilities, std::span<const int> labels,
               std::span<const double> weights) {
  double sum = 0.0, total = 0.0;
  for (size_t i = 0; i < labels.size() && i < probabilities.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const int y = labels[i];
    const double p = y >= 0 && y < static_cast<int>(probabilities[i].size()) ? probabilities[i][y] : 0.0;
    sum += -w * std::log(std::max(p, 1e-15));
    total += w;
  }
  return total > 0.0 ? sum / total : 0.0;
}

}  // namespace avs::offboard::place_properties
