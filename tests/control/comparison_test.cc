// The optimality gap and the energy share against hand-computed values.
#include "control/comparison.h"

#include <gtest/gtest.h>

namespace gridrl::control {
namespace {

TEST(Comparison, GapIsTheShareOfTheMarginLeftOpen) {
  // oracle 2.0, MPPT -1.0: a margin of 3; a reward of 1.4 leaves 0.6 of it open.
  EXPECT_DOUBLE_EQ(*optimality_gap(1.4, 2.0, -1.0), 0.2);
  EXPECT_DOUBLE_EQ(*optimality_gap(2.0, 2.0, -1.0), 0.0);
  EXPECT_DOUBLE_EQ(*optimality_gap(-1.0, 2.0, -1.0), 1.0);
  EXPECT_DOUBLE_EQ(*optimality_gap(-4.0, 2.0, -1.0), 2.0);  // worse than MPPT: above 1
  EXPECT_FALSE(optimality_gap(1.0, 2.0, 2.0));              // MPPT already optimal
  EXPECT_FALSE(optimality_gap(1.0, 2.0, 2.0 - 1e-12));      // a margin below resolution
}

TEST(Comparison, EnergyIsDeliveredOverTheOraclesDelivered) {
  // the oracle curtails 10%, the controller 28%: it delivers 0.72 / 0.9 = 0.8 of it.
  EXPECT_DOUBLE_EQ(*energy_vs_oracle(0.28, 0.1), 0.8);
  EXPECT_DOUBLE_EQ(*energy_vs_oracle(0.0, 0.0), 1.0);
  EXPECT_FALSE(energy_vs_oracle(0.5, 1.0));  // the oracle delivered nothing
}

}  // namespace
}  // namespace gridrl::control
