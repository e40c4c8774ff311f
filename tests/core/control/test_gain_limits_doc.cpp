// The gain descriptors: their checks and messages, and the user guide's table of ranges kept equal to
// them (docs/user-guide.md, "Gain ranges").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "control/gain_limits.hpp"
#include "control/paper_presets.hpp"
#include "control/torque_controller.hpp"
#include "engine/supervisor.hpp"

namespace rrf {
namespace {

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::stringstream ss(row);
  std::string c;
  std::getline(ss, c, '|');  // before the first '|'
  while (std::getline(ss, c, '|')) {
    const auto b = c.find_first_not_of(' ');
    const auto e = c.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? std::string() : c.substr(b, e - b + 1));
  }
  return out;
}

TEST(GainLimitsDoc, UserGuideTableMatchesTheDescriptors) {
  std::ifstream in(RRF_RESOURCES_DIR "/../docs/user-guide.md");
  ASSERT_TRUE(in) << "docs/user-guide.md";
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  for (const GainSetLimits* set : allGainLimits())
    for (const GainLimit& g : set->gains) {
      const std::string head = "| `" + std::string(g.key) + "` |";
      const std::string* row = nullptr;
      for (const std::string& l : lines)
        if (l.rfind(head, 0) == 0) row = &l;
      ASSERT_NE(row, nullptr) << "no row for " << g.key << " in the user guide's gain ranges";
      const auto c = cells(*row);
      ASSERT_GE(c.size(), 5u) << *row;
      EXPECT_EQ(c[1], g.unit) << *row;
      EXPECT_EQ(c[2], formatGainValue(g.reference)) << *row;
      EXPECT_EQ(c[3], formatGainValue(g.plausible_min) + "-" + formatGainValue(g.plausible_max)) << *row;
      const std::string hard =
          g.hard_min_excluded ? "above " + formatGainValue(g.hard_min) + " and at most " + formatGainValue(g.hard_max)
                              : formatGainValue(g.hard_min) + "-" + formatGainValue(g.hard_max);
      EXPECT_EQ(c[4], hard) << *row;
    }
}

TEST(GainLimits, EveryRangeIsOrderedAndHoldsThePapersValue) {
  for (const GainSetLimits* set : allGainLimits())
    for (const GainLimit& g : set->gains) {
      EXPECT_LE(g.hard_min, g.plausible_min) << g.key;
      EXPECT_LE(g.plausible_min, g.reference) << g.key;
      EXPECT_LE(g.reference, g.plausible_max) << g.key;
      EXPECT_LE(g.plausible_max, g.hard_max) << g.key;
      EXPECT_EQ(checkGain(g, g.reference).verdict, GainVerdict::Plausible) << g.key;
      EXPECT_FALSE(g.risk.empty()) << g.key;
      EXPECT_EQ(findGainLimit(g.key), &g);
    }
  // The references are the paper's tables (and the project's torque-loop defaults).
  const PaperPidTable t2;
  EXPECT_EQ(findGainLimit("K")->reference, t2.K);
  EXPECT_EQ(findGainLimit("K_I")->reference, t2.K_I);
  EXPECT_EQ(findGainLimit("K_D")->reference, t2.K_D);
  const PaperAdaptiveTable t1;
  EXPECT_EQ(findGainLimit("k")->reference, t1.k);
  EXPECT_EQ(findGainLimit("lambda")->reference, t1.lambda);
  EXPECT_EQ(findGainLimit("delta")->reference, t1.delta);
  EXPECT_EQ(findGainLimit("mu")->reference, t1.mu);
  EXPECT_EQ(findGainLimit("rho")->reference, t1.rho);
  EXPECT_EQ(findGainLimit("gamma_1")->reference, t1.gamma[0]);
  EXPECT_EQ(findGainLimit("sigma")->reference, t1.sigma);
  const TorqueGains tg;
  EXPECT_EQ(findGainLimit("torque_kp")->reference, tg.kp);
  EXPECT_EQ(findGainLimit("torque_ki")->reference, tg.ki_per_s);
  // The output limits' hard bound is the supervisor's torque limit: beyond it the command trips.
  EXPECT_EQ(findGainLimit("output_limit_Nm")->hard_max, AxisSafetyLimits{}.max_torque_cmd_Nm);
  EXPECT_EQ(findGainLimit("torque_output_limit_Nm")->hard_max, AxisSafetyLimits{}.max_torque_cmd_Nm);
}

TEST(GainLimits, MessagesUseTheFieldsUnit) {
  const GainLimit& K = *findGainLimit("K");
  const GainCheck neg = checkGain(K, -5.0);
  EXPECT_EQ(neg.verdict, GainVerdict::Refused);
  EXPECT_EQ(neg.message, "PID K = -5 cmd/deg is refused: it must be within 0-180 cmd/deg (hard limit)");
  EXPECT_EQ(checkGain(K, 1e6).verdict, GainVerdict::Refused);
  EXPECT_NE(checkGain(K, 1e6).message.find("1e+06 cmd/deg"), std::string::npos);
  const GainCheck high = checkGain(K, 100.0);
  EXPECT_EQ(high.verdict, GainVerdict::NeedsConfirmation);
  EXPECT_EQ(
      high.message.rfind("PID K = 100 cmd/deg is outside its plausible range 6-54 cmd/deg (paper: 18 cmd/deg): ", 0),
      0u)
      << high.message;
  EXPECT_EQ(checkGain(K, 5.0).verdict, GainVerdict::NeedsConfirmation);
  EXPECT_EQ(checkGain(K, 54.0).verdict, GainVerdict::Plausible);
  EXPECT_EQ(checkGain(K, 180.0).verdict, GainVerdict::NeedsConfirmation);
  EXPECT_EQ(checkGain(K, 180.0001).verdict, GainVerdict::Refused);
  const GainLimit& k = *findGainLimit("k");
  EXPECT_EQ(checkGain(k, 0.0).message,
            "adaptive k = 0 1/s is refused: it must be above 0 1/s and at most 3000 1/s (hard limit)");
  EXPECT_EQ(checkGain(*findGainLimit("torque_kp"), 9.0).message,
            "torque loop K_P = 9 is refused: it must be within 0-2 (hard limit)");
  EXPECT_EQ(checkGain(K, std::nan("")).verdict, GainVerdict::Refused);
}

}  // namespace
}  // namespace rrf
