#include <gtest/gtest.h>

#include "reference/contact_torque.hpp"
#include "reference/profile_csv.hpp"

namespace rrf {
namespace {

TEST(ContactTorque, HalfSineOverTheProfilesContactPhaseZeroInSwing) {
  const GaitProfile p = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=1.0,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  const auto tq = syntheticContactTorque(*p.joint(Joint::Ankle), 5.0);
  ASSERT_NE(tq, nullptr);
  // Contact at 0..34 % of a 1 s cycle (toe-off between 34 and 35 %): peak -5 N m mid-contact.
  EXPECT_NEAR(tq->torqueAtNm(0.175), -5.0, 0.01);
  EXPECT_DOUBLE_EQ(tq->torqueAtNm(0.6), 0.0);
  EXPECT_NEAR(tq->torqueAtNm(1.175), -5.0, 0.01);  // loops with the profile
  EXPECT_LT(tq->torqueAtNm(0.01), 0.0);
  EXPECT_GT(tq->torqueAtNm(0.01), -1.0);  // starts from zero at touchdown
}

}  // namespace
}  // namespace rrf
