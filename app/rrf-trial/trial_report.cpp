#include "trial_report.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/units.hpp"

namespace rrf::cli {
namespace {

std::string controllerTitle(const ReportRow& r) {
  if (r.friction_comp)
    return r.controller == ControllerKind::Pid ? "PID + friction comp." : "Adaptive + friction comp.";
  return r.controller == ControllerKind::Pid ? "PID Control" : "Robust Adaptive Control";
}

std::string fmt(double v, int decimals, const char* suffix) {
  if (std::isnan(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v << suffix;
  return s.str();
}

// The paper's Table 3, for comparison when the reference is the paper's sine.
struct PaperRow {
  double mean_deg, sd_deg, pct;
};
PaperRow paperRow(ControllerKind k) {
  return k == ControllerKind::Pid ? PaperRow{0.8001, 0.0051, 1.6002} : PaperRow{0.8109, 0.0305, 1.6219};
}

}  // namespace

TrialStatistics ReportRow::stats() const {
  std::vector<double> v;
  for (const auto& m : trials) v.push_back(m.steady_rmse_rad);
  return summarize(v.data(), v.size());
}

double ReportRow::pctOfRange() const {
  return reference_range_rad > 0.0 ? 100.0 * stats().mean / reference_range_rad : std::nan("");
}

void writeTable3Text(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows) {
  out << h.software << " - digital twin (" << h.twin << ")" << (h.workspace.empty() ? "" : ", saved to " + h.workspace)
      << "\n";
  out << "Reference: " << h.reference << " (" << modeName(h.mode) << " mode)\n";
  out << h.seeds.size() << " trial(s) of " << fmt(h.duration_s, 1, " s") << " at " << fmt(h.control_rate_hz, 0, " Hz")
      << ", seeds " << h.seeds.front() << "-" << h.seeds.back() << "; RMSE over the steady state "
      << fmt(h.steady_start_s, 1, "") << "-" << fmt(h.duration_s, 1, " s") << "\n";

  for (Joint j : kAllJoints) {
    std::vector<const ReportRow*> cols;
    for (const auto& r : rows)
      if (r.joint == j) cols.push_back(&r);
    if (cols.empty()) continue;
    if (cols.front()->trials.empty()) {
      out << "\n" << jointName(j) << ": no trial produced a result\n";
      continue;
    }
    const bool phases = !std::isnan(cols.front()->trials.front().contact_rmse_rad);
    const int w0 = 18, w = 26;
    out << "\nTable 3 (" << jointName(j) << "): RMSE of " << cols.front()->trials.size() << " control trials\n";
    out << std::left << std::setw(w0) << "Control Trials";
    for (auto* c : cols) out << std::setw(w) << controllerTitle(*c);
    out << "\n";
    for (std::size_t i = 0; i < cols.front()->trials.size(); ++i) {
      out << std::setw(w0) << std::to_string(i + 1);
      for (auto* c : cols) {
        if (i >= c->trials.size()) {
          out << std::setw(w) << "-";
          continue;
        }
        std::string cell = fmt(radToDeg(c->trials[i].steady_rmse_rad), 4, "°");
        if (c->unstable[i]) cell += " (unstable)";
        out << std::setw(w + 1) << cell;  // +1: the degree sign is two bytes
      }
      out << "\n";
    }
    auto row = [&](const char* title, auto cell, int extra_bytes) {
      out << std::setw(w0) << title;
      for (auto* c : cols) out << std::setw(w + extra_bytes) << cell(*c);
      out << "\n";
    };
    row(
        "Average", [](const ReportRow& r) { return fmt(radToDeg(r.stats().mean), 4, "°"); }, 1);
    row(
        "% to Max Range", [](const ReportRow& r) { return fmt(r.pctOfRange(), 4, "%"); }, 0);
    row(
        "SD", [](const ReportRow& r) { return fmt(radToDeg(r.stats().sd), 4, "°"); }, 1);
    if (phases) {
      auto phaseMean = [](const ReportRow& r, bool contact) {
        std::vector<double> v;
        for (const auto& m : r.trials) v.push_back(contact ? m.contact_rmse_rad : m.swing_rmse_rad);
        return fmt(radToDeg(summarize(v.data(), v.size()).mean), 4, "°");
      };
      row(
          "Contact RMSE", [&](const ReportRow& r) { return phaseMean(r, true); }, 1);
      row(
          "Swing RMSE", [&](const ReportRow& r) { return phaseMean(r, false); }, 1);
    }
    if (h.is_paper_sine && j == Joint::Ankle) {
      row(
          "Paper (Table 3)",
          [](const ReportRow& r) {
            const PaperRow p = paperRow(r.controller);
            return fmt(p.mean_deg, 4, "") + " ± " + fmt(p.sd_deg, 4, "°");
          },
          2);  // the plus-minus and degree signs are two bytes each
    }
  }
}

namespace {

// Mean over the row's trials of one figure (NaN entries skipped).
template <class F>
double meanOf(const ReportRow& r, F figure) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const JointRunFigures& f : r.figures) {
    const double v = figure(f);
    if (std::isnan(v)) continue;
    sum += v;
    ++n;
  }
  return n ? sum / static_cast<double>(n) : std::nan("");
}

double maxOf(const ReportRow& r, double (*figure)(const JointRunFigures&)) {
  double m = std::nan("");
  for (const JointRunFigures& f : r.figures) {
    const double v = figure(f);
    if (!std::isnan(v) && !(v <= m)) m = v;
  }
  return m;
}

// "; stopped: torque chattering x9" - what stopped the row's trials, by cause.
std::string tripsOf(const ReportRow& r) {
  std::map<std::string, int> n;
  for (const auto& c : r.trip_causes)
    if (!c.empty()) ++n[c];
  std::string out;
  for (const auto& [cause, count] : n)
    out += (out.empty() ? "; stopped: " : ", ") + cause + " x" + std::to_string(count);
  return out;
}

constexpr const char* kEstimateNames[6] = {"psi", "b", "H", "theta_1", "theta_2", "theta_3"};

// "3.2 % psi": the estimate with the largest mean share of the steady window at a bound.
std::string worstAtBound(const ReportRow& r) {
  std::size_t worst = 0;
  double share = -1.0;
  for (std::size_t b = 0; b < 6; ++b) {
    const double v = meanOf(r, [b](const JointRunFigures& f) { return f.at_bound_fraction[b]; });
    if (v > share) {
      share = v;
      worst = b;
    }
  }
  return fmt(100.0 * share, 1, " % ") + kEstimateNames[worst];
}

}  // namespace

void writeFiguresNote(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows) {
  for (const auto& r : rows) {
    if (r.figures.empty()) continue;
    out << "\n"
        << controllerTitle(r) << " (" << jointName(r.joint) << ", " << modeName(h.mode)
        << " mode), mean over the trials: command rms "
        << fmt(meanOf(r, [](const JointRunFigures& f) { return f.command_rms_Nm; }), 3, " N m") << ", at its clamp "
        << fmt(100.0 * meanOf(r, [](const JointRunFigures& f) { return f.command_at_clamp_fraction; }), 1, " %")
        << ", speed limiter (Eq. 10) active "
        << fmt(100.0 * meanOf(r, [](const JointRunFigures& f) { return f.speed_limited_fraction; }), 2, " %")
        << " of the steady window\n";
    if (r.controller == ControllerKind::Adaptive) {
      out << "  estimates at a projection bound (share of the steady window):";
      for (std::size_t b = 0; b < 6; ++b)
        out << " " << kEstimateNames[b] << " "
            << fmt(100.0 * meanOf(r, [b](const JointRunFigures& f) { return f.at_bound_fraction[b]; }), 1, " %");
      const AdaptiveEstimates& e = r.figures.back().final_estimates;
      out << "\n  final estimates (last trial): psi " << fmt(e.psi, 4, " N m s^2/rad") << ", b " << fmt(e.b, 3, " 1/s")
          << ", H " << fmt(e.H, 3, " rad/s^2") << ", theta " << fmt(e.theta[0], 3, "") << " / "
          << fmt(e.theta[1], 3, "") << " / " << fmt(e.theta[2], 3, "") << "\n";
    }
    const bool switches = r.figures.front().strike_error_rad.n > 0;
    if (switches) {
      out << "  foot strike: |angle error| mean "
          << fmt(radToDeg(meanOf(r, [](const JointRunFigures& f) { return f.strike_error_rad.meanAbs(); })), 3, " deg")
          << ", max "
          << fmt(radToDeg(maxOf(r, [](const JointRunFigures& f) { return f.strike_error_rad.maxAbs(); })), 3, " deg")
          << "; toe-off: mean "
          << fmt(radToDeg(meanOf(r, [](const JointRunFigures& f) { return f.toe_off_error_rad.meanAbs(); })), 3, " deg")
          << ", max "
          << fmt(radToDeg(maxOf(r, [](const JointRunFigures& f) { return f.toe_off_error_rad.maxAbs(); })), 3, " deg")
          << "; command step at a switch: max "
          << fmt(maxOf(r, [](const JointRunFigures& f) { return f.switch_step_Nm.maxAbs(); }), 3, " N m") << "\n";
    }
    if (h.mode != ControlMode::Position)
      out << "  joint torque in contact: RMSE (estimate - reference) "
          << fmt(meanOf(r, [](const JointRunFigures& f) { return f.contact_torque_error_Nm.rms(); }), 3, " N m")
          << "\n";
  }
}

void writeAblationText(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows) {
  out << h.software << " - ablation of the robust adaptive law - digital twin (" << h.twin << ")\n";
  out << "Reference: " << h.reference << " (" << modeName(h.mode) << " mode)\n";
  out << h.seeds.size() << " trial(s) per line of " << fmt(h.duration_s, 1, " s") << " at "
      << fmt(h.control_rate_hz, 0, " Hz") << ", seeds " << h.seeds.front() << "-" << h.seeds.back()
      << "; RMSE over the steady state " << fmt(h.steady_start_s, 1, "") << "-" << fmt(h.duration_s, 1, " s") << "\n";
  for (Joint j : kAllJoints) {
    bool any = false;
    for (const auto& r : rows) any = any || r.joint == j;
    if (!any) continue;
    out << "\n" << jointName(j) << "\n";
    out << std::left << std::setw(16) << "law" << std::right << std::setw(18) << "RMSE mean +- SD" << std::setw(9)
        << "% range" << std::setw(10) << "contact" << std::setw(10) << "swing" << std::setw(12) << "cmd rms"
        << std::setw(10) << "at clamp" << std::setw(10) << "limiter" << std::setw(16) << "worst at bound"
        << std::setw(10) << "unstable"
        << "  gains\n";
    for (const auto& r : rows) {
      if (r.joint != j) continue;
      const TrialStatistics st = r.stats();
      std::vector<double> c, sw;
      for (const auto& m : r.trials) {
        c.push_back(m.contact_rmse_rad);
        sw.push_back(m.swing_rmse_rad);
      }
      int unstable = 0;
      for (bool u : r.unstable) unstable += u ? 1 : 0;
      const std::string rmse = fmt(radToDeg(st.mean), 4, "") + " +- " + fmt(radToDeg(st.sd), 4, "");
      out << std::left << std::setw(16) << r.label << std::right << std::setw(18) << rmse << std::setw(9)
          << fmt(r.pctOfRange(), 3, "") << std::setw(10) << fmt(radToDeg(summarize(c.data(), c.size()).mean), 4, "")
          << std::setw(10) << fmt(radToDeg(summarize(sw.data(), sw.size()).mean), 4, "") << std::setw(12)
          << fmt(meanOf(r, [](const JointRunFigures& f) { return f.command_rms_Nm; }), 3, " N m") << std::setw(10)
          << fmt(100.0 * meanOf(r, [](const JointRunFigures& f) { return f.command_at_clamp_fraction; }), 1, " %")
          << std::setw(10)
          << fmt(100.0 * meanOf(r, [](const JointRunFigures& f) { return f.speed_limited_fraction; }), 2, " %")
          << std::setw(16)
          << (r.controller == ControllerKind::Adaptive && r.has_bounds ? worstAtBound(r) : std::string("-"))
          << std::setw(10) << (std::to_string(unstable) + "/" + std::to_string(r.unstable.size())) << "  "
          << r.description << tripsOf(r) << "\n";
    }
  }
  out << "\nRMSE, contact and swing in degrees; cmd rms, at clamp and limiter (Eq. 10's speed limit cutting the "
         "torque) over the steady window; worst at bound: the "
         "estimate that sat at a projection bound longest, with its share of the steady window. Paper (Table 3): PID "
         "0.8001 +- 0.0051, robust "
         "adaptive 0.8109 +- 0.0305 deg.\n";
}

void writeSavedNote(std::ostream& out, const ReportHeader& h) {
  if (h.workspace.empty()) return;
  out << "\nSaved to " << h.workspace << ":";
  for (const auto& t : h.saved) out << " #" << t.id << " (" << t.controller << ", seed " << t.seed << ")";
  out << "\n";
}

void writeJson(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows) {
  using nlohmann::json;
  auto deg = [](double rad) { return std::isnan(rad) ? json(nullptr) : json(radToDeg(rad)); };
  json j;
  j["software"] = h.software;
  j["reference"] = h.reference;
  j["twin"] = h.twin;
  j["duration_s"] = h.duration_s;
  j["steady_start_s"] = h.steady_start_s;
  j["control_rate_hz"] = h.control_rate_hz;
  j["mode"] = modeName(h.mode);
  j["seeds"] = h.seeds;
  if (!h.workspace.empty()) {
    j["workspace"] = h.workspace;
    json saved = json::array();
    for (const auto& t : h.saved)
      saved.push_back(
          {{"id", t.id}, {"controller", t.controller}, {"seed", t.seed}, {"samples", t.samples}, {"events", t.events}});
    j["saved_trials"] = saved;
  }
  j["rows"] = json::array();
  for (const auto& r : rows) {
    json row;
    row["controller"] = std::string(controllerName(r.controller));
    if (!r.label.empty()) row["label"] = r.label;
    if (!r.description.empty()) row["description"] = r.description;
    row["friction_compensation"] = r.friction_comp;
    row["joint"] = std::string(jointName(r.joint));
    json rmse = json::array(), whole = json::array(), maxe = json::array(), contact = json::array(),
         swing = json::array();
    for (const auto& m : r.trials) {
      rmse.push_back(deg(m.steady_rmse_rad));
      whole.push_back(deg(m.rmse_rad));
      maxe.push_back(deg(m.max_abs_error_rad));
      contact.push_back(deg(m.contact_rmse_rad));
      swing.push_back(deg(m.swing_rmse_rad));
    }
    const TrialStatistics s = r.stats();
    row["rmse_deg"] = rmse;
    if (!r.trial_ids.empty()) row["trial_ids"] = r.trial_ids;
    row["mean_deg"] = deg(s.mean);
    row["sd_deg"] = deg(s.sd);
    row["pct_of_range"] = std::isnan(r.pctOfRange()) ? json(nullptr) : json(r.pctOfRange());
    row["whole_trial_rmse_deg"] = whole;
    row["max_abs_error_deg"] = maxe;
    row["contact_rmse_deg"] = contact;
    row["swing_rmse_deg"] = swing;
    int unstable = 0;
    for (bool u : r.unstable) unstable += u ? 1 : 0;
    row["unstable_trials"] = unstable;
    row["trip_causes"] = r.trip_causes;
    json figs = json::array();
    for (const JointRunFigures& f : r.figures) {
      json fj;
      fj["command_rms_Nm"] = std::isnan(f.command_rms_Nm) ? json(nullptr) : json(f.command_rms_Nm);
      fj["command_at_clamp_fraction"] = f.command_at_clamp_fraction;
      fj["speed_limited_fraction"] =
          std::isnan(f.speed_limited_fraction) ? json(nullptr) : json(f.speed_limited_fraction);
      if (r.controller == ControllerKind::Adaptive) {
        const AdaptiveEstimates& e = f.final_estimates;
        fj["final_estimates"] = {{"psi_Nm_s2_per_rad", e.psi}, {"b_per_s", e.b}, {"H_rad_s2", e.H}, {"theta", e.theta}};
        json at;
        for (std::size_t b = 0; b < 6; ++b) at[kEstimateNames[b]] = f.at_bound_fraction[b];
        fj["at_bound_fraction"] = at;
      }
      if (f.strike_error_rad.n > 0) {
        const auto stats = [&](const AbsStats& a, bool angle) {
          const double k = angle ? radToDeg(1.0) : 1.0;
          return json{{"count", a.n}, {"mean_abs", k * a.meanAbs()}, {"max_abs", k * a.maxAbs()}, {"rms", k * a.rms()}};
        };
        fj["foot_strike_error_deg"] = stats(f.strike_error_rad, true);
        fj["toe_off_error_deg"] = stats(f.toe_off_error_rad, true);
        fj["switch_command_step_Nm"] = stats(f.switch_step_Nm, false);
      }
      if (f.contact_torque_error_Nm.n > 0) fj["contact_torque_rmse_Nm"] = f.contact_torque_error_Nm.rms();
      figs.push_back(fj);
    }
    row["figures"] = figs;
    if (h.is_paper_sine && r.joint == Joint::Ankle) {
      const PaperRow p = paperRow(r.controller);
      row["paper"] = {{"mean_deg", p.mean_deg}, {"sd_deg", p.sd_deg}, {"pct_of_range", p.pct}};
    }
    j["rows"].push_back(row);
  }
  out << j.dump(2) << "\n";
}

}  // namespace rrf::cli
