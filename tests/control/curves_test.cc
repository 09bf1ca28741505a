#include "control/curves.h"

#include <gtest/gtest.h>

namespace gridrl::control {
namespace {

TEST(VoltVar, Ieee1547CategoryBPoints) {
  const VoltVarCurve c;
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 0.90), 0.44);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 0.92), 0.44);
  EXPECT_NEAR(volt_var_q_pu(c, 0.95), 0.22, 1e-12);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 0.98), 0.0);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 1.00), 0.0);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 1.02), 0.0);
  EXPECT_NEAR(volt_var_q_pu(c, 1.05), -0.22, 1e-12);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 1.08), -0.44);
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 1.20), -0.44);
}

TEST(VoltWatt, Ieee1547CategoryBPoints) {
  const VoltWattCurve c;
  EXPECT_DOUBLE_EQ(volt_watt_p_pu(c, 1.00), 1.0);
  EXPECT_DOUBLE_EQ(volt_watt_p_pu(c, 1.06), 1.0);
  EXPECT_NEAR(volt_watt_p_pu(c, 1.08), 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(volt_watt_p_pu(c, 1.10), 0.2);
  EXPECT_DOUBLE_EQ(volt_watt_p_pu(c, 1.30), 0.2);
}

TEST(VoltVar, CustomCurveWithoutDeadBand) {
  VoltVarCurve c;
  c.v2 = c.v3 = 1.0;
  EXPECT_TRUE(c.IsValid());
  EXPECT_DOUBLE_EQ(volt_var_q_pu(c, 1.0), 0.0);
  EXPECT_NEAR(volt_var_q_pu(c, 0.96), 0.44 * 0.5, 1e-12);
}

}  // namespace
}  // namespace gridrl::control
