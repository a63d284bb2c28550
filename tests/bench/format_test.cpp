#include "scripts/bench/format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace exo::bench {
namespace {

TEST(Significant, KeepsThreeSignificantDigitsByDefault) {
  struct Case {
    double value;
    std::string text;
  };
  const Case cases[] = {
      {2.41234, "2.41"},   {24.1234, "24.1"},     {241.234, "241"},     {0.0241234, "0.0241"},
      {0.000123456, "0.000123"}, {1, "1.00"},     {10, "10.0"},         {100, "100"},
      {-2.41234, "-2.41"}, {-0.5, "-0.500"},      {0, "0.00"},          {2.005, "2.00"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.value);
    EXPECT_EQ(significant(c.value), c.text);
  }
}

TEST(Significant, RoundingThatCarriesIntoTheNextPowerOfTenKeepsTheDigitCount) {
  EXPECT_EQ(significant(9.996), "10.0");
  EXPECT_EQ(significant(0.9999), "1.00");
  EXPECT_EQ(significant(99.96), "100");
  EXPECT_EQ(significant(-9.996), "-10.0");
}

TEST(RateText, RoundingUpToTheNextPrefixUsesThatPrefix) {
  EXPECT_EQ(rate_text(999999, "steps"), "1.00 M steps/s");
  EXPECT_EQ(rate_text(999.9, "steps"), "1.00 k steps/s");
}

TEST(Significant, NeverUsesAnExponentForLargeValues) {
  EXPECT_EQ(significant(2412.34), "2412");
  EXPECT_EQ(significant(123456789.0), "123456789");
  EXPECT_EQ(significant(1.5e-7), "0.000000150");
}

TEST(Significant, TakesTheNumberOfDigitsAsked) {
  EXPECT_EQ(significant(1.23456, 2), "1.2");
  EXPECT_EQ(significant(0.25, 2), "0.25");
  EXPECT_EQ(significant(1.23456, 5), "1.2346");
  EXPECT_EQ(significant(98.7, 1), "99");
}

TEST(Significant, SaysNotAvailableForNonFiniteValues) {
  EXPECT_EQ(significant(std::nan("")), "n/a");
  EXPECT_EQ(significant(std::numeric_limits<double>::infinity()), "n/a");
  EXPECT_EQ(significant(-std::numeric_limits<double>::infinity()), "n/a");
}

TEST(RateScale, PicksMegaKiloOrNoPrefixAtTheThresholds) {
  struct Case {
    double per_s;
    double scale;
    std::string prefix;
  };
  const Case cases[] = {
      {0, 1, ""}, {999, 1, ""}, {1e3, 1e3, "k "}, {999e3, 1e3, "k "}, {1e6, 1e6, "M "}, {4.2e9, 1e6, "M "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.per_s);
    std::string prefix = "unset";
    EXPECT_EQ(rate_scale(c.per_s, &prefix), c.scale);
    EXPECT_EQ(prefix, c.prefix);
  }
}

TEST(RateText, WritesTheRateWithItsPrefixAndUnit) {
  EXPECT_EQ(rate_text(2.41e6, "steps"), "2.41 M steps/s");
  EXPECT_EQ(rate_text(4850, "rec"), "4.85 k rec/s");
  EXPECT_EQ(rate_text(999, "steps"), "999 steps/s");
  EXPECT_EQ(rate_text(1000, "steps"), "1.00 k steps/s");
  EXPECT_EQ(rate_text(0.5, "records"), "0.500 records/s");
  EXPECT_EQ(rate_text(std::nan(""), "steps"), "n/a steps/s");
}

}  // namespace
}  // namespace exo::bench
