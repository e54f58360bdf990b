// The bench's comparison of two path tracers at equal error (host/bench/path_bench.h) on curves whose
// answer is known in closed form: relMSE = c / spp, the law of an unbiased Monte Carlo estimator.
#include <cmath>

#include <gtest/gtest.h>

#include "bench/path_bench.h"

namespace rs::bench {
namespace {

std::vector<ErrorPoint> inverse_law(double c, std::vector<double> spps)
{
    std::vector<ErrorPoint> curve;
    for (double n : spps)
        curve.push_back({n, 0.0, c / n});
    return curve;
}

TEST(PathBench, SppAtErrorInvertsAPowerLawBetweenPoints)
{
    const auto curve = inverse_law(0.3, {4, 16, 64});
    // Log-log interpolation is exact for a power law, between and at the points.
    EXPECT_NEAR(*spp_at_error(curve, 0.3 / 8), 8.0, 1e-9);
    EXPECT_NEAR(*spp_at_error(curve, 0.3 / 40), 40.0, 1e-9);
    EXPECT_NEAR(*spp_at_error(curve, 0.3 / 4), 4.0, 1e-9);
    EXPECT_NEAR(*spp_at_error(curve, 0.3 / 64), 64.0, 1e-9);
    EXPECT_FALSE(spp_at_error(curve, 0.3 / 2).has_value()); // outside the measured range: no extrapolation
    EXPECT_FALSE(spp_at_error(curve, 0.3 / 128).has_value());
}

TEST(PathBench, SppAtErrorUsesTheRunningMinimumOfANoisyCurve)
{
    // A noisy upward step at 16 spp: the curve already reached 0.02 at 8 spp.
    const std::vector<ErrorPoint> curve{{4, 0, 0.08}, {8, 0, 0.02}, {16, 0, 0.025}, {32, 0, 0.01}};
    EXPECT_NEAR(*spp_at_error(curve, 0.02), 8.0, 1e-9);
    EXPECT_GT(*spp_at_error(curve, 0.015), 16.0);
    EXPECT_LT(*spp_at_error(curve, 0.015), 32.0);
}

TEST(PathBench, EqualErrorRatioWeighsSpeedBySampleEfficiency)
{
    // raystack makes 0.1 M samples/s and needs twice the samples of the peer (c twice as large), which makes
    // 0.4 M samples/s: at equal error raystack is 0.1 / 0.4 / 2 = 0.125 of the peer.
    const auto ours = inverse_law(0.6, {4, 8, 16, 32, 64});
    const auto peer = inverse_law(0.3, {4, 8, 16, 32, 64});
    const auto r = equal_error_ratio(ours, 1e5, peer, 4e5);
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->value, 0.125, 1e-9);
    EXPECT_NEAR(r->min, 0.125, 1e-9);
    EXPECT_NEAR(r->max, 0.125, 1e-9);
    EXPECT_NEAR(r->samples_ratio, 0.5, 1e-9);
    // The overlap of the two error ranges: [0.6/64, 0.3/4].
    EXPECT_NEAR(r->error_low, 0.6 / 64, 1e-12);
    EXPECT_NEAR(r->error_high, 0.3 / 4, 1e-12);

    // Curves whose errors do not overlap give no ratio rather than an extrapolated one.
    EXPECT_FALSE(equal_error_ratio(inverse_law(0.3, {1, 2}), 1e5, inverse_law(0.3, {64, 128}), 1e5).has_value());
}

} // namespace
} // namespace rs::bench
