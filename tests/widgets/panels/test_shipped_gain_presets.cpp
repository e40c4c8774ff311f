// The gain preset shipped in resources/gains/ (installed with the package, loadable with the Gains
// dock's Load...) is exactly the paper's Tables 1-2 as the code defines them, for both joints.
// To regenerate it after a deliberate change of the presets:
//   RRF_WRITE_GAIN_PRESETS=1 rrf_widget_tests --gtest_filter='ShippedGainPresets.*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "panels/gain_set_file.hpp"

namespace rrf::gui {
namespace {

const std::filesystem::path kPreset = std::filesystem::path(RRF_RESOURCES_DIR) / "gains" / "paper-tables-1-2.json";

GainFieldsByJoint paperFields() {
  GainFieldsByJoint f{};
  for (auto& j : f) {
    j.pid = paperTable2Fields();
    j.adaptive = paperTable1Fields();
  }
  return f;
}

TEST(ShippedGainPresets, PaperTablesFileEqualsTheCodesPresets) {
  if (std::getenv("RRF_WRITE_GAIN_PRESETS") != nullptr) {
    std::filesystem::create_directories(kPreset.parent_path());
    saveGainSet(kPreset, "Paper Tables 1 (adaptive) and 2 (PID), both joints", paperFields());
  }
  const GainSet set = loadGainSet(kPreset);
  const GainFieldsByJoint want = paperFields();
  for (std::size_t i = 0; i < want.size(); ++i) {
    const JointGainFields& got = set.joints[i];
    EXPECT_DOUBLE_EQ(got.pid.K_cmd_per_deg, want[i].pid.K_cmd_per_deg);
    EXPECT_DOUBLE_EQ(got.pid.K_I_cmd_per_deg_s, want[i].pid.K_I_cmd_per_deg_s);
    EXPECT_DOUBLE_EQ(got.pid.K_D_cmd_s_per_deg, want[i].pid.K_D_cmd_s_per_deg);
    EXPECT_DOUBLE_EQ(got.pid.derivative_cutoff_hz, want[i].pid.derivative_cutoff_hz);
    EXPECT_DOUBLE_EQ(got.pid.output_limit_Nm, want[i].pid.output_limit_Nm);
    EXPECT_DOUBLE_EQ(got.adaptive.k_per_s, want[i].adaptive.k_per_s);
    EXPECT_DOUBLE_EQ(got.adaptive.lambda_per_s, want[i].adaptive.lambda_per_s);
    EXPECT_DOUBLE_EQ(got.adaptive.delta, want[i].adaptive.delta);
    EXPECT_DOUBLE_EQ(got.adaptive.mu, want[i].adaptive.mu);
    EXPECT_DOUBLE_EQ(got.adaptive.rho, want[i].adaptive.rho);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(got.adaptive.gamma[k], want[i].adaptive.gamma[k]);
    EXPECT_DOUBLE_EQ(got.adaptive.sigma_per_s, want[i].adaptive.sigma_per_s);
    EXPECT_DOUBLE_EQ(got.adaptive.psi_upper_factor, want[i].adaptive.psi_upper_factor);
    EXPECT_DOUBLE_EQ(got.adaptive.boundary_layer_deg_s, want[i].adaptive.boundary_layer_deg_s);
  }
  // Table 2's K is 18 cmd/deg (the paper's units survive the file).
  EXPECT_DOUBLE_EQ(set.joints[0].pid.K_cmd_per_deg, 18.0);
}

}  // namespace
}  // namespace rrf::gui
