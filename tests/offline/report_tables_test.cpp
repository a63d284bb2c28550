#include <gtest/gtest.h>

#include <optional>

#include "src/offline/report_tables.hpp"

namespace exo {
namespace {

TEST(ReportTables, NumbersHaveTwoDecimalsAndADashWhenAbsent) {
  struct Case {
    std::optional<double> value;
    const char* text;
  } cases[] = {
      {1.0, "1.00"}, {-22.565, "-22.57"}, {12.344, "12.34"}, {std::nullopt, "-"},
      // A tiny negative share (an arm at rest) rounds to zero and prints without a sign.
      {-0.001, "0.00"}, {-0.0, "0.00"}, {-0.005001, "-0.01"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_EQ(two_decimals(c.value), c.text);
  }
}

}  // namespace
}  // namespace exo
