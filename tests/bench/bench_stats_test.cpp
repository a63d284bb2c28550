#include "scripts/bench/bench_stats.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <vector>

namespace exo::bench {
namespace {

Series series_of(std::initializer_list<double> values) {
  Series series;
  for (double value : values) series.add(value);
  return series;
}

TEST(Series, MedianOfAnOddCountIsTheMiddleValueInOrder) {
  EXPECT_DOUBLE_EQ(series_of({3, 1, 2}).median(), 2);
  EXPECT_DOUBLE_EQ(series_of({5, 9, -1, 7, 0}).median(), 5);
  EXPECT_DOUBLE_EQ(series_of({42}).median(), 42);
}

TEST(Series, MedianOfAnEvenCountIsTheMeanOfTheTwoMiddleValues) {
  EXPECT_DOUBLE_EQ(series_of({4, 1, 3, 2}).median(), 2.5);
  EXPECT_DOUBLE_EQ(series_of({10, 0}).median(), 5);
  EXPECT_DOUBLE_EQ(series_of({1, 1, 100, 100}).median(), 50.5);
}

TEST(Series, MinAndMaxAreTheExtremesWhereverTheyCame) {
  const Series series = series_of({1.5, -3, 8, 0.25, 7});
  EXPECT_DOUBLE_EQ(series.min(), -3);
  EXPECT_DOUBLE_EQ(series.max(), 8);
}

TEST(Series, AnEmptySeriesGivesZerosAndSaysItIsEmpty) {
  const Series series;
  EXPECT_TRUE(series.empty());
  EXPECT_EQ(series.size(), 0u);
  EXPECT_EQ(series.median(), 0.0);
  EXPECT_EQ(series.min(), 0.0);
  EXPECT_EQ(series.max(), 0.0);
}

TEST(Series, KeepsTheValuesInTheOrderTheyWereAddedAfterAMedian) {
  const Series series = series_of({3, 1, 2});
  EXPECT_DOUBLE_EQ(series.median(), 2);
  EXPECT_FALSE(series.empty());
  EXPECT_EQ(series.size(), 3u);
  EXPECT_EQ(series.values(), (std::vector<double>{3, 1, 2}));
}

}  // namespace
}  // namespace exo::bench
