#include "src/hal/sim/exact_memo.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

namespace exo {
namespace {

TEST(ExactMemo, ReturnsWhatTheFunctionGaveForTheSameBitsWithoutAskingAgain) {
  ExactMemo memo;
  int calls = 0;
  const auto f = [&](double x) noexcept {
    ++calls;
    return std::sin(x);
  };
  EXPECT_EQ(memo.at(0.25, f), std::sin(0.25));
  EXPECT_EQ(memo.at(0.25, f), std::sin(0.25));
  EXPECT_EQ(calls, 1);
  // Another value, even one bit away or the other zero, is its own argument.
  EXPECT_EQ(memo.at(std::nextafter(0.25, 1.0), f), std::sin(std::nextafter(0.25, 1.0)));
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(memo.at(0.0, f), 0.0);
  EXPECT_TRUE(std::signbit(memo.at(-0.0, f)));
  EXPECT_EQ(calls, 4);
}

TEST(ExactMemo, ClearForgetsEveryValue) {
  ExactMemo memo;
  double scale = 1;
  const auto f = [&](double x) noexcept { return scale * x; };
  EXPECT_EQ(memo.at(3.0, f), 3.0);
  scale = 2;  // the function changed: the memo must be cleared
  EXPECT_EQ(memo.at(3.0, f), 3.0);
  memo.clear();
  EXPECT_EQ(memo.at(3.0, f), 6.0);
}

TEST(ExactMemo, EveryArgumentGetsItsOwnValueWhateverCollides) {
  // Far more arguments than slots: collisions replace slots, never mix values up.
  ExactMemo memo;
  const auto f = [](double x) noexcept { return x * x + 1; };
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < 4 * static_cast<int>(ExactMemo::kSlots); ++i) {
      const double x = 1e-3 * i;
      ASSERT_EQ(memo.at(x, f), f(x)) << i;
    }
  }
}

TEST(ExactMemo, TheEmptyMarkIsNeverMistakenForAValue) {
  // The all-ones NaN marks an empty slot: asked for it, the memo evaluates every time.
  ExactMemo memo;
  int calls = 0;
  const double marked = std::bit_cast<double>(~uint64_t{0});
  const auto f = [&](double) noexcept {
    ++calls;
    return 5.0;
  };
  EXPECT_EQ(memo.at(marked, f), 5.0);
  EXPECT_EQ(memo.at(marked, f), 5.0);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace exo
