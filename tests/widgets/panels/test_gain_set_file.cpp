// Gain set files and the paper-unit conversion behind the gains panel.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "panel_test_support.hpp"
#include "panels/gain_set_file.hpp"

namespace rrf::gui {
namespace {

using test::TempDir;

std::string readAll(const QString& path) {
  std::ifstream in(path.toStdString(), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

GainFieldsByJoint sample() {
  GainFieldsByJoint g{};
  g[0] = JointGainFields{paperTable2Fields(), paperTable1Fields()};
  g[1] = g[0];
  g[1].pid.K_cmd_per_deg = 12.25;
  g[1].pid.output_limit_Nm = 15.0;
  g[1].adaptive.gamma = {0.2, 0.04, 0.003};
  g[1].adaptive.boundary_layer_deg_s = 1.5;
  g[1].adaptive.delta = 3.3e-5;
  return g;
}

void expectSame(const JointGainFields& a, const JointGainFields& b) {
  EXPECT_EQ(a.pid.K_cmd_per_deg, b.pid.K_cmd_per_deg);
  EXPECT_EQ(a.pid.K_I_cmd_per_deg_s, b.pid.K_I_cmd_per_deg_s);
  EXPECT_EQ(a.pid.K_D_cmd_s_per_deg, b.pid.K_D_cmd_s_per_deg);
  EXPECT_EQ(a.pid.derivative_cutoff_hz, b.pid.derivative_cutoff_hz);
  EXPECT_EQ(a.pid.output_limit_Nm, b.pid.output_limit_Nm);
  EXPECT_EQ(a.adaptive.k_per_s, b.adaptive.k_per_s);
  EXPECT_EQ(a.adaptive.lambda_per_s, b.adaptive.lambda_per_s);
  EXPECT_EQ(a.adaptive.delta, b.adaptive.delta);
  EXPECT_EQ(a.adaptive.mu, b.adaptive.mu);
  EXPECT_EQ(a.adaptive.rho, b.adaptive.rho);
  EXPECT_EQ(a.adaptive.gamma, b.adaptive.gamma);
  EXPECT_EQ(a.adaptive.sigma_per_s, b.adaptive.sigma_per_s);
  EXPECT_EQ(a.adaptive.psi_upper_factor, b.adaptive.psi_upper_factor);
  EXPECT_EQ(a.adaptive.boundary_layer_deg_s, b.adaptive.boundary_layer_deg_s);
}

// The message of the std::runtime_error loadGainSet throws ("" when it does not throw).
std::string loadError(const QString& path) {
  try {
    loadGainSet(path.toStdString());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(PaperUnits, Table2AndTable1RoundTripThroughSi) {
  const PaperPidFields pid = paperPidFields(pidFromPaper());
  EXPECT_NEAR(pid.K_cmd_per_deg, 18.0, 1e-12);
  EXPECT_NEAR(pid.K_I_cmd_per_deg_s, 3.0, 1e-12);
  EXPECT_NEAR(pid.K_D_cmd_s_per_deg, 0.432, 1e-12);
  const PidGains back = pidGainsFromFields(paperTable2Fields(), PidGains{});
  EXPECT_DOUBLE_EQ(back.kp_Nm_per_rad, pidFromPaper().kp_Nm_per_rad);
  EXPECT_NEAR(back.kp_Nm_per_rad, 0.1 * kDegPerRad * 18.0, 1e-9);  // K = C D K_p

  const PaperAdaptiveFields ad = paperAdaptiveFields(adaptiveFromPaper());
  const PaperAdaptiveFields t1 = paperTable1Fields();
  EXPECT_NEAR(ad.delta, t1.delta, 1e-15);
  EXPECT_NEAR(ad.rho, t1.rho, 1e-15);
  EXPECT_NEAR(ad.mu, t1.mu, 1e-15);
  EXPECT_NEAR(ad.psi_upper_factor, 1.2, 1e-12);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(ad.gamma[i], t1.gamma[i], 1e-15);
  const AdaptiveGains si = adaptiveGainsFromFields(t1, adaptiveFromPaper());
  const AdaptiveGains ref = adaptiveFromPaper();
  EXPECT_DOUBLE_EQ(si.delta, ref.delta);
  EXPECT_NEAR(si.delta, 0.1 * kDegPerRad * kDegPerRad * kDegPerRad * 1e-4, 1e-9);  // delta = C D^3 delta_p
  EXPECT_DOUBLE_EQ(si.rho, ref.rho);
  EXPECT_DOUBLE_EQ(si.upper.psi, ref.upper.psi);
}

TEST(PaperUnits, FieldsTheUiDoesNotShowComeFromTheBase) {
  PidGains base = pidFromPaper();
  base.integral_limit_Nm = 3.25;
  base.speed.kv_per_s = 1234.0;
  const PidGains g = pidGainsFromFields(paperTable2Fields(), base);
  EXPECT_EQ(g.integral_limit_Nm, 3.25);
  EXPECT_EQ(g.speed.kv_per_s, 1234.0);
  AdaptiveGains abase = adaptiveFromPaper();
  abase.proximal_cutoff_hz = 33.0;
  PaperAdaptiveFields f = paperTable1Fields();
  f.sigma_per_s = 0.02;
  const AdaptiveGains a = adaptiveGainsFromFields(f, abase);
  EXPECT_EQ(a.proximal_cutoff_hz, 33.0);
  EXPECT_EQ(a.sigma_psi_per_s, 0.02);
  // The default law's theta leakage is its own field (docs/adaptive-law.md): it stays the fields' value.
  EXPECT_EQ(a.sigma_theta_per_s[2], f.sigma_theta_per_s);
}

TEST(PaperUnits, AnotherCommandUnitConvertsThroughSi) {
  JointGainFields f{paperTable2Fields(), paperTable1Fields()};
  PaperUnitConvention half;
  half.command_unit_Nm = 0.05;
  const JointGainFields g = convertFields(f, PaperUnitConvention{}, half);
  EXPECT_NEAR(g.pid.K_cmd_per_deg, 36.0, 1e-9);  // twice as many units of half the torque
  EXPECT_NEAR(g.adaptive.delta, 2e-4, 1e-15);
  EXPECT_NEAR(g.adaptive.rho, 0.05, 1e-15);
}

TEST(GainSetFile, SaveAndLoadRoundTrip) {
  TempDir tmp;
  const QString file = tmp.path("set.json");
  const GainFieldsByJoint g = sample();
  saveGainSet(file.toStdString(), "race shoe \xc3\xa9", g);
  const GainSet s = loadGainSet(file.toStdString());
  EXPECT_EQ(s.name, "race shoe \xc3\xa9");
  EXPECT_EQ(s.units.command_unit_Nm, 0.1);
  EXPECT_FALSE(s.units.xi_in_degrees);
  expectSame(s.joints[0], g[0]);
  expectSame(s.joints[1], g[1]);

  // A readable file with the format marker, the version and the unit in every key.
  const auto doc = nlohmann::json::parse(readAll(file));
  EXPECT_EQ(doc.at("format"), "rrf-gain-set");
  EXPECT_EQ(doc.at("version"), 2);
  EXPECT_EQ(doc.at("command_unit_Nm"), 0.1);
  const auto& pid = doc.at("joints").at("mtp").at("pid");
  EXPECT_EQ(pid.at("K_cmd_per_deg"), 12.25);
  EXPECT_EQ(pid.at("K_D_cmd_s_per_deg"), 0.432);
  EXPECT_EQ(doc.at("joints").at("ankle").at("adaptive").at("delta_cmd_s4_per_deg3"), 0.0001);
  EXPECT_EQ(doc.at("joints").at("mtp").at("adaptive").at("boundary_layer_deg_s"), 1.5);
  EXPECT_FALSE(QFile::exists(file + QStringLiteral(".tmp")));
}

TEST(GainSetFile, ErrorsNameTheFileAndTheKey) {
  TempDir tmp;
  const QString good = tmp.path("good.json");
  saveGainSet(good.toStdString(), "x", sample());
  const auto doc = nlohmann::json::parse(readAll(good));
  auto variant = [&](const char* name, auto edit) {
    nlohmann::json d = doc;
    edit(d);
    return tmp.write(name, d.dump());
  };

  std::string e = loadError(tmp.write("truncated.json", readAll(good).substr(0, 100)));
  EXPECT_NE(e.find("truncated.json"), std::string::npos) << e;
  EXPECT_NE(e.find("not a JSON file"), std::string::npos) << e;

  e = loadError(variant("nokey.json", [](nlohmann::json& d) { d["joints"]["mtp"]["pid"].erase("K_I_cmd_per_deg_s"); }));
  EXPECT_NE(e.find("nokey.json"), std::string::npos) << e;
  EXPECT_NE(e.find("'joints.mtp.pid.K_I_cmd_per_deg_s' is missing"), std::string::npos) << e;

  e = loadError(variant("text.json", [](nlohmann::json& d) { d["joints"]["ankle"]["adaptive"]["mu_per_s2"] = "0.4"; }));
  EXPECT_NE(e.find("'joints.ankle.adaptive.mu_per_s2' must be a number"), std::string::npos) << e;

  e = loadError(variant("si.json", [](nlohmann::json& d) { d["joints"]["ankle"]["pid"]["K_Nm_per_rad"] = 103.1; }));
  EXPECT_NE(e.find("'joints.ankle.pid.K_Nm_per_rad' is not a gain set key"), std::string::npos) << e;

  e = loadError(variant("format.json", [](nlohmann::json& d) { d["format"] = "rrf-twin-params"; }));
  EXPECT_NE(e.find("key 'format'"), std::string::npos) << e;

  e = loadError(variant("newer.json", [](nlohmann::json& d) { d["version"] = 7; }));
  EXPECT_NE(e.find("key 'version' is 7"), std::string::npos) << e;

  e = loadError(variant("unit.json", [](nlohmann::json& d) { d["command_unit_Nm"] = 0; }));
  EXPECT_NE(e.find("'command_unit_Nm' must be > 0"), std::string::npos) << e;

  e = loadError(tmp.write("array.json", "[1, 2]"));
  EXPECT_NE(e.find("not an object"), std::string::npos) << e;

  e = loadError(tmp.path("absent.json"));
  EXPECT_NE(e.find("absent.json"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
}

TEST(GainSetFile, AnUnwritablePathThrowsNamingIt) {
  TempDir tmp;
  try {
    saveGainSet(tmp.path("no/such/dir/set.json").toStdString(), "x", sample());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("set.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rrf::gui
