#include "footwear/durability_protocol.hpp"

#include <gtest/gtest.h>

#include <string>

namespace rrf {
namespace {

const char* kGood = R"({
  "format": "rrf-durability-protocol", "version": 1,
  "name": "10k cycles, inspection every 2000",
  "profile": {"file": "profiles/run.csv", "map": "pct=pct,ankle=a,contact=c", "stride_s": 0.864},
  "controller": "adaptive",
  "contact_torque_Nm": 8,
  "cycles": 10000,
  "pauses": [{"every_cycles": 2000, "prompt": "check the upper"}, {"at_cycle": 5000, "prompt": "weigh the shoe"}],
  "raw_samples": {"first_cycles": 5, "every_cycles": 1000, "last_cycles": 3, "flagged": false},
  "trends": [{"quantity": "bending_stiffness", "joint": "mtp", "limit_fraction": 0.1, "direction": "fall"}],
  "maintenance": {"command_effort_rise": 0.3, "baseline_cycles": 50}
})";

std::string refusal(const std::string& text) {
  try {
    parseDurabilityProtocol(text, "p.json");
  } catch (const DurabilityProtocolError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string withKey(const std::string& extra) {
  return R"({"format": "rrf-durability-protocol", "version": 1, "name": "n", )" + extra + "}";
}

TEST(DurabilityProtocol, ReadsEveryFieldAndResolvesTheProfileAgainstItsFolder) {
  const DurabilityProtocol p = parseDurabilityProtocol(kGood, "p.json", "/lab/protocols");
  EXPECT_EQ(p.name, "10k cycles, inspection every 2000");
  EXPECT_EQ(p.profile_file, "/lab/protocols/profiles/run.csv");
  EXPECT_EQ(p.profile_map, "pct=pct,ankle=a,contact=c");
  ASSERT_TRUE(p.stride_s.has_value());
  EXPECT_DOUBLE_EQ(*p.stride_s, 0.864);
  EXPECT_EQ(p.controller, "adaptive");
  EXPECT_DOUBLE_EQ(*p.contact_torque_Nm, 8.0);
  EXPECT_EQ(p.cycles, 10000u);
  ASSERT_EQ(p.pauses.size(), 2u);
  EXPECT_EQ(p.pauses[0].every_cycles, 2000u);
  EXPECT_EQ(p.pauses[1].at_cycle, 5000u);
  EXPECT_EQ(p.raw.first_cycles, 5u);
  EXPECT_FALSE(p.raw.flagged);
  ASSERT_EQ(p.trends.size(), 1u);
  EXPECT_EQ(p.trends[0].quantity, CycleQuantity::BendingStiffness);
  EXPECT_EQ(p.trends[0].joint, Joint::Mtp);
  EXPECT_EQ(p.trends[0].direction, -1);
  EXPECT_DOUBLE_EQ(p.maintenance.command_effort_rise, 0.3);
  EXPECT_EQ(p.maintenance_baseline_cycles, 50u);
}

TEST(DurabilityProtocol, RoundTripsThroughItsOwnJson) {
  const DurabilityProtocol p = parseDurabilityProtocol(kGood, "p.json");
  const DurabilityProtocol q = parseDurabilityProtocol(durabilityProtocolJson(p), "again");
  EXPECT_EQ(durabilityProtocolJson(q), durabilityProtocolJson(p));
  EXPECT_EQ(q.pauses.size(), 2u);
  EXPECT_EQ(q.trends[0].direction, -1);
}

TEST(DurabilityProtocol, PausesComeInOrderAndTheEndIsNoPause) {
  const DurabilityProtocol p = parseDurabilityProtocol(kGood, "p.json");
  auto n = p.nextPause(0, 10000);
  ASSERT_TRUE(n);
  EXPECT_EQ(n->first, 2000u);
  EXPECT_EQ(n->second, "check the upper");
  n = p.nextPause(4000, 10000);
  EXPECT_EQ(n->first, 5000u);
  EXPECT_EQ(n->second, "weigh the shoe");
  n = p.nextPause(5000, 10000);
  EXPECT_EQ(n->first, 6000u);
  EXPECT_FALSE(p.nextPause(8000, 10000)) << "cycle 10000 is the end of the run, not a pause";
}

TEST(DurabilityProtocol, KeepsTheFirstAndEveryKthCycle) {
  const DurabilityProtocol p = parseDurabilityProtocol(kGood, "p.json");
  EXPECT_TRUE(p.keepsRaw(0));
  EXPECT_TRUE(p.keepsRaw(4));
  EXPECT_FALSE(p.keepsRaw(5));
  EXPECT_TRUE(p.keepsRaw(999));  // the 1000th cycle
  EXPECT_FALSE(p.keepsRaw(1000));
}

TEST(DurabilityProtocol, ATimeBecomesWholeCycles) {
  const DurabilityProtocol p = parseDurabilityProtocol(withKey(R"("duration_s": 3600)"), "p.json");
  EXPECT_EQ(p.plannedCycles(0.864), 4166u);
  EXPECT_EQ(p.trends.size(), defaultTrendRules().size());
}

TEST(DurabilityProtocol, RefusalsNameTheFileTheKeyAndWhy) {
  EXPECT_EQ(refusal("{"), refusal("{"));  // deterministic
  EXPECT_NE(refusal("{").find("p.json: not valid JSON"), std::string::npos) << refusal("{");
  EXPECT_EQ(refusal(R"({"format": "x"})"), "p.json: format: must be \"rrf-durability-protocol\"");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "pauses": [{"every_cycle": 5}])")),
            "p.json: pauses[0].every_cycle: unknown key");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "duration_s": 5)")),
            "p.json: give exactly one of \"cycles\" and \"duration_s\" (how long the run lasts)");
  EXPECT_EQ(refusal(withKey(R"("cycles": -3)")), "p.json: cycles: must be a whole number >= 0");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "controller": "lqr")")),
            "p.json: controller: must be \"pid\" or \"adaptive\" (is \"lqr\")");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "trends": [{"quantity": "hardness", "joint": "mtp"}])")),
            "p.json: trends[0].quantity: unknown quantity \"hardness\"");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "raw_samples": {"last_cycles": 5000})")),
            "p.json: raw_samples.last_cycles: must be between 0 and 1000 (is 5000)");
  EXPECT_EQ(refusal(withKey(R"("cycles": 10, "pauses": [{"every_cycles": 5, "at_cycle": 3}])")),
            "p.json: pauses[0]: give exactly one of every_cycles and at_cycle");
  EXPECT_EQ(refusal(R"({"format": "rrf-durability-protocol", "version": 1, "cycles": 3})"),
            "p.json: name: missing: a protocol needs a name");
}

TEST(DurabilityProtocol, AMissingFileIsNamed) {
  try {
    loadDurabilityProtocol("/nonexistent/protocol.json");
    FAIL();
  } catch (const DurabilityProtocolError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/protocol.json: cannot be read");
  }
}

}  // namespace
}  // namespace rrf
