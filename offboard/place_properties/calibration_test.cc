// Platt scaling, the probability floor and log-loss.
#include "offboard/place_properties/calibration.h"

#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace avs::offboard::place_properties {
namespace {

using ::testing::HasSubstr;

// Uniform in [0, 1) from the engine's raw output (defined by the standard).
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
// Standard normal by Box–Muller.
double Normal(std::mt19937_64& rng) {
  const double u = 1.0 - Uniform01(rng), v = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.14159265358979323846 * v);
}

TEST(PlaceCalibrationTest, SigmoidIsStableAtExtremes) {
  const PlattSigmoid s{-2.0, 0.5};
  EXPECT_NEAR(s(0.0), 1.0 / (1.0 + std::exp(0.5)), 1e-15);
  EXPECT_NEAR(s(1e6), 1.0, 1e-15);
  EXPECT_GE(s(-1e6), 0.0);
  EXPECT_LT(s(-1e6), 1e-300);
  EXPECT_TRUE(std::isfinite(s(-1e6)));
}

TEST(PlaceCalibrationTest, RecoversTheSigmoidThatGeneratedTheLabels) {
  std::mt19937_64 rng(7);
  const PlattSigmoid truth{-2.0, 0.5};
  std::vector<double> f;
  std::vector<bool> y;
  for (int i = 0; i < 20000; ++i) {
    f.push_back(-3.0 + 6.0 * Uniform01(rng));
    y.push_back(Uniform01(rng) < truth(f.back()));
  }
  absl::StatusOr<PlattSigmoid> fit = FitPlatt(f, y);
  ASSERT_TRUE(fit.ok()) << fit.status();
  EXPECT_NEAR(fit->a, -2.0, 0.1);
  EXPECT_NEAR(fit->b, 0.5, 0.06);
}

TEST(PlaceCalibrationTest, BalancedWeightsRemoveTheClassPrior) {
  // Decision values f | positive ~ N(1, 1), f | negative ~ N(-1, 1), four negatives per
  // positive. Under equal priors the posterior log-odds are 2f (a = -2, b = 0); under the
  // sample's own 1:4 prior b = ln 4.
  std::mt19937_64 rng(11);
  std::vector<double> f, w;
  std::vector<bool> y;
  for (int i = 0; i < 25000; ++i) {
    const bool positive = i % 5 == 0;
    f.push_back((positive ? 1.0 : -1.0) + Normal(rng));
    y.push_back(positive);
    w.push_back(positive ? 2.5 : 0.625);  // each class's weights sum to half the samples
  }
  absl::StatusOr<PlattSigmoid> natural = FitPlatt(f, y);
  absl::StatusOr<PlattSigmoid> balanced = FitPlatt(f, y, w);
  ASSERT_TRUE(natural.ok() && balanced.ok());
  EXPECT_NEAR(natural->a, -2.0, 0.1);
  EXPECT_NEAR(natural->b, std::log(4.0), 0.1);
  EXPECT_NEAR(balanced->a, -2.0, 0.1);
  EXPECT_NEAR(balanced->b, 0.0, 0.1);
}

TEST(PlaceCalibrationTest, SeparableDataStaysFinite) {
  // Perfectly separated classes: Platt's regularised targets keep a and b finite.
  std::vector<double> f = {-3, -2, -1, 1, 2, 3};
  std::vector<bool> y = {false, false, false, true, true, true};
  absl::StatusOr<PlattSigmoid> fit = FitPlatt(f, y);
  ASSERT_TRUE(fit.ok());
  EXPECT_TRUE(std::isfinite(fit->a) && std::isfinite(fit->b));
  EXPECT_LT(fit->a, 0.0);
  EXPECT_GT((*fit)(3.0), 0.75);
  EXPECT_LT((*fit)(-3.0), 0.25);
}

TEST(PlaceCalibrationTest, BadInputIsAnError) {
  const std::vector<double> f = {0.0, 1.0};
  EXPECT_THAT(FitPlatt(f, {true}).status().message(), HasSubstr("2 decision values, 1 labels"));
  EXPECT_THAT(FitPlatt(f, {true, true}).status().message(), HasSubstr("positive and negative"));
  const std::vector<double> w = {1.0, -1.0};
  EXPECT_EQ(FitPlatt(f, {true, false}, w).status().code(), absl::StatusCode::kInvalidArgument);
  const std::vector<double> nan = {0.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_EQ(FitPlatt(nan, {true, false}).status().code(), absl::StatusCode::kInvalidArgument);
  // A class whose only samples weigh 0 is absent.
  const std::vector<double> zero = {1.0, 0.0};
  EXPECT_EQ(FitPlatt(f, {true, false}, zero).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PlaceCalibrationTest, FloorAndNormalise) {
  std::vector<double> p = {0.0, 3.0, 1.0, 0.0};
  FloorAndNormalise(0.01, &p);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(p[0], 0.01);
  EXPECT_DOUBLE_EQ(p[3], 0.01);
  EXPECT_NEAR(p[1], 0.01 + 0.96 * 0.75, 1e-12);
  EXPECT_GT(p[1], p[2]);
  std::vector<double> zeros = {0.0, 0.0, 0.0};
  FloorAndNormalise(0.01, &zeros);
  for (double v : zeros) EXPECT_NEAR(v, 1.0 / 3.0, 1e-12);
  std::vector<double> bad = {0.5, std::numeric_limits<double>::quiet_NaN()};
  FloorAndNormalise(0.01, &bad);
  EXPECT_DOUBLE_EQ(bad[0], 0.5);
  EXPECT_DOUBLE_EQ(bad[1], 0.5);
  std::vector<double> plain = {1.0, 3.0};
  FloorAndNormalise(0.0, &plain);
  EXPECT_DOUBLE_EQ(plain[0], 0.25);
}

TEST(PlaceCalibrationTest, LogLoss) {
  const std::vector<std::vector<double>> p = {{0.5, 0.5}, {0.25, 0.75}, {1.0, 0.0}};
  const std::vector<int> y = {0, 1, 1};
  // -(ln 0.5 + ln 0.75 + ln 1e-15) / 3
  EXPECT_NEAR(LogLoss(p, y), -(std::log(0.5) + std::log(0.75) + std::log(1e-15)) / 3.0, 1e-12);
  const std::vector<double> w = {1.0, 1.0, 0.0};
  EXPECT_NEAR(LogLoss(p, y, w), -(std::log(0.5) + std::log(0.75)) / 2.0, 1e-12);
}

}  // namespace
}  // namespace avs::offboard::place_properties
