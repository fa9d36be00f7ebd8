#include "perennial/filter/chi_square.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

// Reference quantiles from published chi-square tables.
TEST(FilterChiSquare, QuantilesMatchTables) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841458821, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.99, 2), 9.210340372, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.95, 3), 7.814727903, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.5, 10), 9.341817766, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.975, 100), 129.5612, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.025, 100), 74.2219, 1e-3);
}

TEST(FilterChiSquare, CdfOfTwoDofIsExponential) {
  for (const double x : {0.1, 1.0, 4.0, 20.0})
    EXPECT_NEAR(chi_square_cdf(x, 2), 1.0 - std::exp(-0.5 * x), 1e-12);
}

TEST(FilterChiSquare, RejectsBadArguments) {
  EXPECT_THROW((void)chi_square_quantile(1.0, 3), OptionsError);
  EXPECT_THROW((void)chi_square_quantile(0.5, 0), OptionsError);
}

}  // namespace
}  // namespace perennial::filter
