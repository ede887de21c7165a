#include "hsc/protocols/settings.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace hsc::protocols {
namespace {

// The defaults are ARCHITECTURE §3's numbers; these tests restate them from the design text.
TEST(Settings, TaskDefaultsAreTheLabsCartPendulum) {
  const TaskSettings t;
  EXPECT_EQ(t.model.gravity_mps2, 9.81);
  EXPECT_EQ(t.model.length_m, 2.0);
  EXPECT_EQ(t.model.mass_kg, 0.1);
  EXPECT_EQ(t.model.damping, 0.1);
  EXPECT_EQ(t.model.coupling, core::Coupling::kPaper);
  EXPECT_EQ(t.model.u_sat_mps2, 20.0);
  EXPECT_EQ(t.initial_theta_rad, std::numbers::pi);
  EXPECT_EQ(t.track_half_length_m, 5.0);
  EXPECT_EQ(t.cart_per_arm, 10.0);
}

TEST(Settings, ControllerDefaultsAreTheDesigns) {
  const ControllerSettings c;
  EXPECT_EQ(c.filter_period_s, 1.0 / 60.0);
  EXPECT_EQ(c.sac.horizon_s, 1.5);
  EXPECT_LE(c.sac.gamma, -5.0);
  EXPECT_GE(c.sac.gamma, -15.0);
  EXPECT_GE(c.sac.beta, 0.55);
  EXPECT_LE(c.sac.beta, 1.6);
  EXPECT_EQ(c.sac.lambda0_s, 0.5);
  EXPECT_EQ(c.sac.omega, 0.55);
  EXPECT_EQ(c.sac.k_max, 6);
  EXPECT_EQ(c.sac.q_diag, (std::array<double, 4>{200.0, 0.0, 50.0, 10.0}));
  EXPECT_EQ(c.sac.r, 0.3);
  EXPECT_EQ(c.lqr_handover, (LqrHandoverSettings{0.15, 0.6, 0.25, 1.0}));
}

TEST(Settings, CriterionDefaultsAreUnassistedWithMigZeroNominalAndOcipRightAngle) {
  const AssistanceSettings a;
  EXPECT_EQ(a.criterion.type, CriterionType::kNone);
  EXPECT_FALSE(a.shadow.has_value());
  EXPECT_EQ(a.criterion.mig.nominal, MigNominal::kZero);
  EXPECT_EQ(a.criterion.ocip.gamma_rad, std::numbers::pi / 2.0);
  EXPECT_FALSE(a.criterion.ocip.indifference_deadband_mps2.has_value());
}

TEST(Settings, MetricDefaultsAreThePapers) {
  const MetricSettings m;
  EXPECT_EQ(m.region_abs_theta_rad, 0.15);
  EXPECT_EQ(m.region_abs_theta_dot_radps, 0.6);
  EXPECT_EQ(m.ergodic_k, 10);
  EXPECT_EQ(m.ergodic_theta_dot_limit_radps, 10.0);
  EXPECT_EQ(m.pra_deadband_mps2, 0.5);
  EXPECT_EQ(m.rms_variant, RmsVariant::kAngle);
}

TEST(Settings, TaskEqualityComparesEveryField) {
  TaskSettings a;
  TaskSettings b;
  EXPECT_EQ(a, b);
  b.model.coupling = core::Coupling::kPhysical;
  EXPECT_FALSE(a == b);
  b = a;
  b.cart_per_arm = 11.0;
  EXPECT_FALSE(a == b);
  b = a;
  b.model.damping = 0.2;
  EXPECT_FALSE(a == b);
}

TEST(Settings, NamesAreTheFileSpellings) {
  EXPECT_STREQ(ToString(CriterionType::kNone), "none");
  EXPECT_STREQ(ToString(CriterionType::kMig), "mig");
  EXPECT_STREQ(ToString(CriterionType::kOcip), "ocip");
  EXPECT_STREQ(ToString(MigNominal::kController), "controller");
  EXPECT_STREQ(ToString(RmsVariant::kFullState), "full_state");
}

}  // namespace
}  // namespace hsc::protocols
