#include "workspace_commands.hpp"

#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/units.hpp"
#include "trial/trial_metadata.hpp"
#include "trial/trial_metrics_sink.hpp"
#include "trial_options.hpp"

namespace rrf::cli {

namespace {

using nlohmann::json;

std::string deg(double rad, int decimals = 4) {
  if (!std::isfinite(rad)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << radToDeg(rad) << "°";
  return s.str();
}

std::string fixed(double v, int decimals, const char* suffix = "") {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v << suffix;
  return s.str();
}

std::string csvCell(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string tagsText(const std::vector<std::string>& tags) {
  std::string s;
  for (const auto& t : tags) s += (s.empty() ? "" : ",") + t;
  return s.empty() ? "-" : s;
}

// Pads to a display width, counting UTF-8 code points (the degree sign is two bytes, one column).
std::string pad(const std::string& s, std::size_t width) {
  std::size_t cols = 0;
  for (char ch : s)
    if ((static_cast<unsigned char>(ch) & 0xC0u) != 0x80u) ++cols;
  return cols >= width ? s + " " : s + std::string(width - cols, ' ');
}

json damagedJson(const DamagedBatch& d) {
  const auto v = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"trial", d.trial.value},    {"seq", d.seq},         {"first_t_s", v(d.first_t_s)},
          {"last_t_s", v(d.last_t_s)}, {"problem", d.problem}, {"message", d.describe()}};
}

json summaryJson(const TrialSummary& t) {
  return {{"id", t.id.value},
          {"started_utc", t.started_utc},
          {"ended_utc", t.ended_utc},
          {"status", std::string(trialStatusName(t.status))},
          {"controller", t.controller},
          {"mode", t.mode},
          {"rate_hz", t.rate_hz},
          {"profile_name", t.profile_name},
          {"operator", t.operator_name},
          {"footwear_id", t.footwear_id},
          {"tags", t.tags},
          {"sample_count", t.sample_count},
          {"last_t_s", std::isfinite(t.last_t_s) ? json(t.last_t_s) : json(nullptr)},
          {"event_count", t.event_count},
          {"outcome",
           t.end.outcome == TrialOutcome::Unknown ? json(nullptr) : json(std::string(trialOutcomeName(t.end.outcome)))},
          {"outcome_trip_cause",
           t.end.trip_cause == TripCause::None ? json(nullptr) : json(std::string(tripName(t.end.trip_cause)))},
          {"outcome_reason", t.end.reason},
          {"ended_as", describeTrialEnd(t.end)},
          {"trial_uid", t.trial_uid},
          {"rig_id", t.rig_id},
          {"rig_name", t.rig_name},
          {"recorded_by", t.recorded_by},
          {"synced_to", t.synced_to}};
}

// The outcome's code for a table column: "-" while recording.
std::string outcomeCell(const TrialEnd& e) {
  return e.outcome == TrialOutcome::Unknown ? std::string("-") : std::string(trialOutcomeName(e.outcome));
}

}  // namespace

TrialStore openExistingWorkspace(const std::filesystem::path& file) {
  std::error_code ec;
  if (!TrialStore::isLabStoreLocation(file.string()) && !std::filesystem::exists(file, ec))
    throw std::runtime_error("workspace " + file.string() + " does not exist (rrf-trial run --workspace creates one)");
  return TrialStore::open(file);
}

void listTrials(const TrialStore& store, TableFormat format, std::ostream& out, const TrialFilter& filter) {
  std::vector<TrialSummary> trials = store.listTrials();
  std::erase_if(trials, [&](const TrialSummary& t) { return !matches(t, filter); });
  if (format == TableFormat::Json) {
    json j = json::array();
    for (const auto& t : trials) j.push_back(summaryJson(t));
    out << json{{"workspace", store.file().string()}, {"trials", j}}.dump(2) << "\n";
    return;
  }
  if (format == TableFormat::Csv) {
    out << "id,started_utc,status,controller,mode,rate_hz,profile_name,operator,footwear_id,tags,sample_count,"
           "last_t_s,event_count,outcome,outcome_reason,trial_uid,rig_id,rig_name,recorded_by,synced_to\n";
    for (const auto& t : trials)
      out << t.id.value << ',' << t.started_utc << ',' << trialStatusName(t.status) << ',' << csvCell(t.controller)
          << ',' << t.mode << ',' << t.rate_hz << ',' << csvCell(t.profile_name) << ',' << csvCell(t.operator_name)
          << ',' << csvCell(t.footwear_id) << ',' << csvCell(t.tags.empty() ? "" : tagsText(t.tags)) << ','
          << t.sample_count << ',' << (std::isfinite(t.last_t_s) ? fixed(t.last_t_s, 3) : "") << ',' << t.event_count
          << ',' << trialOutcomeName(t.end.outcome) << ',' << csvCell(t.end.reason) << ',' << t.trial_uid << ','
          << t.rig_id << ',' << csvCell(t.rig_name) << ',' << csvCell(t.recorded_by) << ','
          << csvCell(t.synced_to.empty() ? "" : tagsText(t.synced_to)) << "\n";
    return;
  }
  // A lab store by how it was reached (its user, host and database; a location never holds a password).
  out << (store.isLabStore() ? "Lab store " + store.describe().substr(std::string("lab store ").size())
                             : "Workspace " + store.file().string())
      << ": " << trials.size() << " trial(s)\n";
  out << pad("id", 6) << pad("started (UTC)", 26) << pad("status", 12) << pad("outcome", 12) << pad("controller", 12)
      << pad("rate", 8) << pad("length", 10) << pad("samples", 10) << pad("events", 8) << pad("footwear", 12)
      << pad("operator", 12) << pad("rig", 14) << pad("synced", 8) << "tags\n";
  for (const auto& t : trials) {
    // Every recorded sample (armed, running, stopping) at the trial's rate.
    const double duration = t.rate_hz > 0.0 ? static_cast<double>(t.sample_count) / t.rate_hz : 0.0;
    out << pad(std::to_string(t.id.value), 6) << pad(t.started_utc, 26)
        << pad(std::string(trialStatusName(t.status)), 12) << pad(outcomeCell(t.end), 12)
        << pad(t.controller.empty() ? "-" : t.controller, 12) << pad(fixed(t.rate_hz, 0), 8)
        << pad(fixed(duration, 1, " s"), 10) << pad(std::to_string(t.sample_count), 10)
        << pad(std::to_string(t.event_count), 8) << pad(t.footwear_id.empty() ? "-" : t.footwear_id, 12)
        << pad(t.operator_name.empty() ? "-" : t.operator_name, 12) << pad(t.rig_name.empty() ? "-" : t.rig_name, 14)
        << pad(t.synced_to.empty() ? "-" : "yes", 8) << tagsText(t.tags) << "\n";
  }
}

bool showTrial(const TrialStore& store, TrialId id, TableFormat format, std::ostream& out) {
  std::vector<DamagedBatch> damaged;
  const LoadedTrial t = loadTrial(store, id, damaged);
  const TrialMetrics m = computeTrialMetrics(t.samples, t.meta);
  // The figures beyond Table 3 (command, estimates at their bounds), with the bounds the trial ran with.
  const StoredTrialConfig stored = parseStoredTrialConfig(t.meta.config_json);
  TrialMetricsSink figures(m.steady_start_s, stored.adaptive_bounds, stored.clamp_Nm);
  figures.onSamples(t.samples.data(), t.samples.size());
  const auto events = store.loadEvents(id);
  if (format == TableFormat::Json) {
    json j = summaryJson(t.summary);
    j["profile_hash"] = t.meta.profile_hash;
    j["software_version"] = t.meta.software_version;
    j["drive_identity"] = t.meta.drive_identity;
    j["notes"] = t.meta.notes;
    j["config"] = json::parse(t.meta.config_json.empty() ? "null" : t.meta.config_json, nullptr, false);
    j["twin_params"] = json::parse(t.meta.twin_params_json.empty() ? "null" : t.meta.twin_params_json, nullptr, false);
    j["steady_start_s"] = m.steady_start_s;
    json joints = json::object();
    for (const auto& jm : m.joints) {
      if (!jm.present) continue;
      const auto v = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
      joints[std::string(jointName(jm.joint))] = {
          {"steady_rmse_rad", v(jm.metrics.steady_rmse_rad)},      {"whole_rmse_rad", v(jm.metrics.rmse_rad)},
          {"max_abs_error_rad", v(jm.metrics.max_abs_error_rad)},  {"pct_of_range", v(jm.metrics.steady_pct_of_range)},
          {"contact_rmse_rad", v(jm.metrics.contact_rmse_rad)},    {"swing_rmse_rad", v(jm.metrics.swing_rmse_rad)},
          {"speed_limited_fraction", v(jm.speed_limited_fraction)}};
      const JointRunFigures& f = figures.figures(jm.joint);
      json& jj = joints[std::string(jointName(jm.joint))];
      jj["command_rms_Nm"] = v(f.command_rms_Nm);
      jj["command_at_clamp_fraction"] = f.command_at_clamp_fraction;
      if (stored.adaptive_bounds[jointIndex(jm.joint)]) {
        const AdaptiveEstimates& e = f.final_estimates;
        jj["final_estimates"] = {{"psi_Nm_s2_per_rad", e.psi}, {"b_per_s", e.b}, {"H_rad_s2", e.H}, {"theta", e.theta}};
        json at = json::object();
        for (std::size_t b = 0; b < kEstimateCount; ++b) at[estimateName(b)] = f.at_bound_fraction[b];
        jj["at_bound_fraction"] = at;
      }
    }
    j["metrics"] = joints;
    j["speed_limited_fraction"] =
        std::isfinite(m.speed_limited_fraction) ? json(m.speed_limited_fraction) : json(nullptr);
    json bad = json::array();
    for (const DamagedBatch& d : damaged) bad.push_back(damagedJson(d));
    j["damaged_batches"] = bad;
    out << j.dump(2) << "\n";
    return damaged.empty();
  }
  const TrialSummary& s = t.summary;
  out << "Trial #" << s.id.value << " (" << trialStatusName(s.status) << ") in " << store.file().string() << "\n";
  // First, so that nobody reads the figures below without knowing what they leave out.
  for (const DamagedBatch& d : damaged) out << "  DAMAGED      " << d.describe() << "\n";
  if (!damaged.empty())
    out << "               the figures below leave out its " << damaged.size() << " damaged batch"
        << (damaged.size() == 1 ? "" : "es") << "\n";
  out << "  started      " << s.started_utc << "\n  ended        " << (s.ended_utc.empty() ? "-" : s.ended_utc) << "\n";
  out << "  outcome      " << describeTrialEnd(s.end) << "\n";
  out << "  controller   " << s.controller << ", mode " << s.mode << ", " << fixed(s.rate_hz, 0, " Hz") << "\n";
  // The CCM friction feed-forward, per joint that ran it (records from before it ran none).
  for (Joint jt : kAllJoints) {
    const auto& f = stored.friction[jointIndex(jt)];
    if (!f || !f->enabled) continue;
    const std::string& src = stored.friction_model_source[jointIndex(jt)];
    out << "  friction     " << jointName(jt) << ": compensated, gain " << f->gain << ", blend " << f->blend_s
        << " s, model " << (src.empty() ? "-" : src) << " (kappa_eta " << f->model.kappa_eta_Nm << " N m, rho "
        << f->model.bw_rho_per_rad << " 1/rad, sigma " << f->model.bw_sigma << ", n " << f->model.bw_n << ")\n";
  }
  out << "  profile      " << (s.profile_name.empty() ? "-" : s.profile_name) << " ("
      << (t.meta.profile_hash.empty() ? "no hash" : t.meta.profile_hash) << ")\n";
  out << "  rig          "
      << (!t.meta.drive_identity.empty() ? t.meta.drive_identity
                                         : (t.meta.twin_params_json.empty() ? "-" : "digital twin (parameters stored)"))
      << "\n";
  out << "  software     " << t.meta.software_version << "\n";
  out << "  operator     " << (s.operator_name.empty() ? "-" : s.operator_name) << "\n";
  out << "  footwear     " << (s.footwear_id.empty() ? "-" : s.footwear_id) << "\n";
  out << "  tags         " << tagsText(s.tags) << "\n";
  out << "  notes        " << (t.meta.notes.empty() ? "-" : t.meta.notes) << "\n";
  out << "  samples      " << s.sample_count << " (" << m.running_samples << " running, "
      << fixed(m.running_duration_s, 3, " s") << ")\n";
  out << "  events       " << events.size() << "\n";
  out << "  steady state t >= " << fixed(m.steady_start_s, 2, " s") << "\n";
  for (const auto& jm : m.joints) {
    if (!jm.present) continue;
    const auto& x = jm.metrics;
    out << "  " << pad(std::string(jointName(jm.joint)), 11) << "RMSE " << deg(x.steady_rmse_rad) << " (whole trial "
        << deg(x.rmse_rad) << "), max |e| " << deg(x.max_abs_error_rad) << ", " << fixed(x.steady_pct_of_range, 4, " %")
        << " of range; contact " << deg(x.contact_rmse_rad) << ", swing " << deg(x.swing_rmse_rad)
        << "; speed limiter active " << fixed(100.0 * jm.speed_limited_fraction, 2, " %") << "\n";
    const JointRunFigures& f = figures.figures(jm.joint);
    out << "  " << pad("", 11) << "command rms " << fixed(f.command_rms_Nm, 3, " N m") << ", at its clamp "
        << fixed(100.0 * f.command_at_clamp_fraction, 1, " %") << "\n";
    if (const auto& g = stored.adaptive_bounds[jointIndex(jm.joint)]) {
      const AdaptiveEstimates& e = f.final_estimates;
      out << "  " << pad("", 11) << "adaptive (" << adaptationVariantName(g->variant) << "): final psi "
          << fixed(e.psi, 4, "") << " N m s^2/rad, b " << fixed(e.b, 3, " 1/s") << ", H " << fixed(e.H, 3, " rad/s^2")
          << ", theta " << fixed(e.theta[0], 3, "") << " / " << fixed(e.theta[1], 3, "") << " / "
          << fixed(e.theta[2], 3, "") << "\n";
      if (g->variant != AdaptationVariant::Literal) {
        out << "  " << pad("", 11) << "at a projection bound:";
        for (std::size_t b = 0; b < kEstimateCount; ++b)
          out << " " << estimateName(b) << " " << fixed(100.0 * f.at_bound_fraction[b], 1, " %");
        out << " of the steady window\n";
      }
    }
  }
  return damaged.empty();
}

void writeComparisonText(const TrialComparison& c, std::ostream& out) {
  out << "Comparison of " << c.rows.size() << " trial(s), grouped by " << groupByName(c.group_by);
  if (c.baseline) out << "; baseline (golden) trial #" << c.baseline->value;
  out << "\nRMSE over the steady state (t >= each trial's steady start); SD: sample SD (n - 1) across the group\n";
  for (const LeftOutTrial& l : c.left_out)
    for (const DamagedBatch& d : l.damaged)
      out << "WARNING: trial #" << l.id.value << (l.was_baseline ? " (the baseline)" : "")
          << " is left out: " << d.describe() << "\n";
  if (!c.differs_in.empty()) out << "Note: the compared trials differ in: " << setupAspectList(c.differs_in) << "\n";
  for (const auto& g : c.groups)
    if (!g.differs_in.empty())
      out << "WARNING: group " << g.key << ": these trials differ in: " << setupAspectList(g.differs_in)
          << " (its mean and SD mix different setups)\n";
  for (Joint j : kAllJoints) {
    const std::size_t ji = jointIndex(j);
    std::vector<const ComparisonGroup*> cols;
    std::size_t depth = 0;
    bool phases = false;
    for (const auto& g : c.groups) {
      if (g.joints[ji].steady_rmse_rad.n == 0) continue;
      cols.push_back(&g);
      depth = std::max(depth, g.joints[ji].steady_rmse_rad.n);
      phases = phases || g.joints[ji].contact_rmse_rad.n > 0;
    }
    if (cols.empty()) continue;
    const std::size_t w0 = 18, w = 24;
    out << "\nTable 3 (" << jointName(j) << ")\n" << pad("Control Trials", w0);
    for (const auto* g : cols) out << pad(g->key, w);
    out << "\n";
    for (std::size_t i = 0; i < depth; ++i) {
      out << pad(std::to_string(i + 1), w0);
      for (const auto* g : cols) {
        std::vector<std::size_t> present;
        for (std::size_t r : g->rows)
          if (c.rows[r].metrics.joints[ji].present) present.push_back(r);
        std::string cell;
        if (i < present.size()) {
          const ComparisonRow& row = c.rows[present[i]];
          cell = "#" + std::to_string(row.summary.id.value) + " " + deg(row.metrics.joints[ji].metrics.steady_rmse_rad);
          if (row.summary.status != TrialStatus::Complete)
            cell += " (" + std::string(trialStatusName(row.summary.status)) + ")";
        }
        out << pad(cell, w);
      }
      out << "\n";
    }
    const auto line = [&](const char* title, auto cell) {
      out << pad(title, w0);
      for (const auto* g : cols) out << pad(cell(g->joints[ji]), w);
      out << "\n";
    };
    line("Average", [](const GroupJointStatistics& s) { return deg(s.steady_rmse_rad.mean); });
    line("% to Max Range", [](const GroupJointStatistics& s) { return fixed(s.pct_of_range, 4, "%"); });
    line("SD", [](const GroupJointStatistics& s) { return deg(s.steady_rmse_rad.sd); });
    line("Whole-trial RMSE", [](const GroupJointStatistics& s) { return deg(s.whole_rmse_rad.mean); });
    if (phases) {
      line("Contact RMSE", [](const GroupJointStatistics& s) { return deg(s.contact_rmse_rad.mean); });
      line("Swing RMSE", [](const GroupJointStatistics& s) { return deg(s.swing_rmse_rad.mean); });
    }
  }
  out << "\nPer trial\n"
      << pad("trial", 8) << pad("joint", 7) << pad("controller", 12) << pad("footwear", 11) << pad("steady", 10)
      << pad("whole", 10) << pad("max|e|", 10) << pad("%range", 9) << pad("contact", 10) << pad("swing", 10)
      << pad("limiter", 9);
  if (c.baseline) out << pad("dRMSE", 11) << pad("RMS de(t)", 11) << pad("RMS de(cyc)", 11);
  out << "\n";
  for (const auto& row : c.rows) {
    for (const auto& jm : row.metrics.joints) {
      if (!jm.present) continue;
      const auto& x = jm.metrics;
      out << pad("#" + std::to_string(row.summary.id.value) + (row.is_baseline ? "*" : ""), 8)
          << pad(std::string(jointName(jm.joint)), 7) << pad(row.summary.controller, 12)
          << pad(row.summary.footwear_id.empty() ? "-" : row.summary.footwear_id, 11) << pad(deg(x.steady_rmse_rad), 10)
          << pad(deg(x.rmse_rad), 10) << pad(deg(x.max_abs_error_rad), 10) << pad(fixed(x.steady_pct_of_range, 3), 9)
          << pad(deg(x.contact_rmse_rad), 10) << pad(deg(x.swing_rmse_rad), 10)
          << pad(fixed(100.0 * jm.speed_limited_fraction, 2, " %"), 9);
      if (c.baseline) {
        const auto& d = row.deviation[jointIndex(jm.joint)];
        out << pad(d ? deg(d->delta_steady_rmse_rad) : "-", 11) << pad(d ? deg(d->rms_error_diff_time_rad) : "-", 11)
            << pad(d ? deg(d->rms_error_diff_cycle_rad) : "-", 11);
      }
      out << "\n";
    }
  }
  out << "(limiter: share of the steady state in which the drive's speed limiter cut the torque)\n";
  if (c.baseline) out << "(* the baseline; d: trial minus baseline; de: RMS difference of the tracking errors)\n";
  out << "\nSetup and outcome per trial\n";
  for (const auto& row : c.rows) {
    out << pad("#" + std::to_string(row.summary.id.value), 8) << describeTrialEnd(row.summary.end) << "\n";
    for (SetupAspect a : kAllSetupAspects) {
      const bool differs = std::find(c.differs_in.begin(), c.differs_in.end(), a) != c.differs_in.end();
      out << "        " << pad(std::string(setupAspectName(a)) + (differs ? " *" : ""), 14) << row.setup[a].text
          << "\n";
    }
  }
  if (!c.differs_in.empty()) out << "(* differs between the compared trials)\n";
}

std::vector<ReportTrialCycles> reportCycles(const TrialStore& store, const TrialComparison& c) {
  std::vector<ReportTrialCycles> out;
  for (const auto& row : c.rows) {
    const LoadedTrial t = loadTrial(store, row.summary.id);
    out.push_back({row.summary.id, "#" + std::to_string(row.summary.id.value) + " " + row.summary.controller,
                   trialGaitCycles(t)});
  }
  return out;
}

namespace {

ComparisonOptions comparisonOptions(const WorkspaceOptions& o) {
  ComparisonOptions c;
  if (o.group_by) c.group_by = *o.group_by;
  c.baseline = o.baseline;
  c.steady_start_s = o.steady_start_s;
  return c;
}

// The trials a comparison left out, one line per damaged batch, to err (the figures go to out).
void reportLeftOut(const TrialComparison& c, const std::string& command, std::ostream& err) {
  for (const LeftOutTrial& l : c.left_out)
    for (const DamagedBatch& d : l.damaged)
      err << "rrf-trial " << command << ": trial #" << l.id.value << (l.was_baseline ? " (the baseline)" : "")
          << " left out: " << d.describe() << "\n";
}

// --- MAT export ---------------------------------------------------------------------------------------

struct MatVarFree {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};
using MatVar = std::unique_ptr<matvar_t, MatVarFree>;

MatVar checked(matvar_t* v, const char* what) {
  if (v == nullptr) throw std::runtime_error(std::string("MAT export: cannot create ") + what);
  return MatVar(v);
}

template <typename T>
MatVar numericColumn(const std::vector<T>& v, matio_classes cls, matio_types type, int flags = 0) {
  std::size_t dims[2] = {v.size(), 1};
  // Mat_VarCreate copies the data (no MAT_F_DONT_COPY_DATA), so v may go.
  return checked(Mat_VarCreate(nullptr, cls, type, 2, dims, const_cast<T*>(v.data()), flags), "a column");
}

MatVar doubles(const std::vector<double>& v) { return numericColumn(v, MAT_C_DOUBLE, MAT_T_DOUBLE); }
MatVar scalar(double x) { return doubles({x}); }

MatVar emptyDouble() {
  std::size_t dims[2] = {0, 0};
  return checked(Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, nullptr, 0), "an empty value");
}

// UTF-8 to the UTF-16 code units a MAT char array holds (what Matlab writes itself); a malformed byte
// reads as U+FFFD.
std::vector<std::uint16_t> utf16(const std::string& s) {
  std::vector<std::uint16_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::uint32_t cp = 0xFFFD;
    std::size_t len = 1;
    if (b < 0x80) {
      cp = b;
    } else if ((b >> 5) == 0x6 || (b >> 4) == 0xE || (b >> 3) == 0x1E) {
      len = (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : 4;
      cp = b & (len == 2 ? 0x1Fu : len == 3 ? 0x0Fu : 0x07u);
      bool ok = i + len <= s.size();
      for (std::size_t k = 1; ok && k < len; ++k) {
        const auto c = static_cast<unsigned char>(s[i + k]);
        ok = (c >> 6) == 0x2;
        cp = (cp << 6) | (c & 0x3Fu);
      }
      if (!ok) {
        cp = 0xFFFD;
        len = 1;
      }
    }
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<std::uint16_t>(cp));
    }
    i += len;
  }
  return out;
}

MatVar text(const std::string& s) {
  const std::vector<std::uint16_t> u = utf16(s);
  std::size_t dims[2] = {1, u.size()};
  return checked(Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT16, 2, dims, const_cast<std::uint16_t*>(u.data()), 0),
                 "a string");
}

// A cell array of strings: a column (n x 1) or a row (1 x n).
MatVar cellOfText(const std::vector<std::string>& v, bool column) {
  std::size_t dims[2] = {column ? v.size() : 1, column ? 1 : v.size()};
  MatVar cell = checked(Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0), "a cell array");
  for (std::size_t i = 0; i < v.size(); ++i) Mat_VarSetCell(cell.get(), static_cast<int>(i), text(v[i]).release());
  return cell;
}

// A 1 x 1 struct built field by field (in the order added).
class MatStruct {
 public:
  void add(std::string name, MatVar v) { fields_.emplace_back(std::move(name), std::move(v)); }
  MatVar build(const char* name) {
    std::vector<const char*> names;
    for (const auto& f : fields_) names.push_back(f.first.c_str());
    std::size_t dims[2] = {1, 1};
    MatVar s =
        checked(Mat_VarCreateStruct(name, 2, dims, names.data(), static_cast<unsigned>(names.size())), "a struct");
    for (auto& f : fields_) {
      // The struct owns the field from here on; the previous (empty) one is returned.
      if (matvar_t* old = Mat_VarSetStructFieldByName(s.get(), f.first.c_str(), 0, f.second.release()))
        Mat_VarFree(old);
    }
    fields_.clear();
    return s;
  }

 private:
  std::vector<std::pair<std::string, MatVar>> fields_;
};

// The double channels of an axis, as the CSV export names them in SI.
struct MatAxisChannel {
  const char* name;
  double AxisSample::*member;
};
constexpr MatAxisChannel kMatAxisChannels[] = {
    {"ref_angle_rad", &AxisSample::ref_angle_rad},
    {"ref_velocity_rad_s", &AxisSample::ref_velocity_rad_s},
    {"ref_accel_rad_s2", &AxisSample::ref_accel_rad_s2},
    {"torque_ref_Nm", &AxisSample::torque_ref_Nm},
    {"joint_angle_rad", &AxisSample::joint_angle_rad},
    {"proximal_angle_rad", &AxisSample::proximal_angle_rad},
    {"motor_velocity_rad_s", &AxisSample::motor_velocity_rad_s},
    {"joint_torque_est_Nm", &AxisSample::joint_torque_est_Nm},
    {"torque_cmd_Nm", &AxisSample::torque_cmd_Nm},
    {"speed_limit_motor_rad_s", &AxisSample::speed_limit_motor_rad_s},
    {"error_rad", &AxisSample::error_rad},
};

template <typename T, typename F>
std::vector<T> channel(const std::vector<EngineSample>& samples, F f) {
  std::vector<T> v;
  v.reserve(samples.size());
  for (const EngineSample& s : samples) v.push_back(static_cast<T>(f(s)));
  return v;
}

MatVar trialStruct(const LoadedTrial& t, const TrialMetrics& m, const std::string& name) {
  const TrialMeta& meta = t.meta;
  const auto& x = t.samples;
  MatStruct s;
  // Metadata first: what a reader looks at before the columns.
  s.add("id", scalar(static_cast<double>(t.summary.id.value)));
  s.add("started_utc", text(meta.started_utc));
  s.add("ended_utc", text(meta.ended_utc));
  s.add("status", text(std::string(trialStatusName(meta.status))));
  s.add("outcome", text(meta.end.outcome == TrialOutcome::Unknown ? std::string()
                                                                  : std::string(trialOutcomeName(meta.end.outcome))));
  s.add("outcome_trip_cause",
        text(meta.end.trip_cause == TripCause::None ? std::string() : std::string(tripName(meta.end.trip_cause))));
  s.add("outcome_reason", text(meta.end.reason));
  s.add("controller", text(meta.controller));
  s.add("mode", text(meta.mode));
  s.add("rate_hz", scalar(meta.rate_hz));
  s.add("profile_name", text(meta.profile_name));
  s.add("profile_hash", text(meta.profile_hash));
  s.add("operator", text(meta.operator_name));
  s.add("footwear_id", text(meta.footwear_id));
  s.add("tags", cellOfText(meta.tags, false));
  s.add("notes", text(meta.notes));
  s.add("software_version", text(meta.software_version));
  s.add("drive_identity", text(meta.drive_identity));
  s.add("twin_params_json", text(meta.twin_params_json));
  s.add("config_json", text(meta.config_json));
  s.add("steady_start_s", scalar(m.steady_start_s));
  // The samples, one column each, in the CSV export's order and SI units. Codes keep their integer
  // types (engine_types.hpp), flags are logical.
  s.add("cycle", numericColumn(channel<std::uint64_t>(x, [](const EngineSample& e) { return e.cycle; }), MAT_C_UINT64,
                               MAT_T_UINT64));
  s.add("t_s", doubles(channel<double>(x, [](const EngineSample& e) { return e.t_s; })));
  s.add("state", numericColumn(channel<std::uint8_t>(x, [](const EngineSample& e) { return e.state; }), MAT_C_UINT8,
                               MAT_T_UINT8));
  // "mode" is the trial's mode above; this is the engine's control mode per sample.
  s.add("control_mode", numericColumn(channel<std::uint8_t>(x, [](const EngineSample& e) { return e.mode; }),
                                      MAT_C_UINT8, MAT_T_UINT8));
  s.add("wake_latency_ns",
        numericColumn(channel<std::int64_t>(x, [](const EngineSample& e) { return e.wake_latency_ns; }), MAT_C_INT64,
                      MAT_T_INT64));
  s.add("compute_ns", numericColumn(channel<std::int64_t>(x, [](const EngineSample& e) { return e.compute_ns; }),
                                    MAT_C_INT64, MAT_T_INT64));
  for (Joint j : kAllJoints) {
    const std::size_t ji = jointIndex(j);
    const std::string p = std::string(jointName(j)) + "_";
    const auto axis = [&](auto f) { return [ji, f](const EngineSample& e) { return f(e.axes[ji]); }; };
    for (const MatAxisChannel& c : kMatAxisChannels) {
      const auto member = c.member;
      s.add(p + c.name, doubles(channel<double>(x, axis([member](const AxisSample& a) { return a.*member; }))));
    }
    s.add(p + "est_psi_Nm_s2_per_rad",
          doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.psi; }))));
    s.add(p + "est_b_per_s", doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.b; }))));
    s.add(p + "est_H_rad_s2", doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.H; }))));
    s.add(p + "est_theta1_per_s2",
          doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.theta[0]; }))));
    s.add(p + "est_theta2_per_s",
          doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.theta[1]; }))));
    s.add(p + "est_theta3",
          doubles(channel<double>(x, axis([](const AxisSample& a) { return a.estimates.theta[2]; }))));
    const auto flag = [&](auto f) {
      return numericColumn(channel<std::uint8_t>(x, axis(f)), MAT_C_UINT8, MAT_T_UINT8, MAT_F_LOGICAL);
    };
    s.add(p + "in_contact", flag([](const AxisSample& a) { return a.in_contact != 0; }));
    s.add(p + "active", numericColumn(channel<std::uint8_t>(x, axis([](const AxisSample& a) { return a.active; })),
                                      MAT_C_UINT8, MAT_T_UINT8));
    s.add(p + "enabled", flag([](const AxisSample& a) { return a.enabled != 0; }));
    s.add(p + "io_ok", flag([](const AxisSample& a) { return a.io_ok != 0; }));
    s.add(p + "speed_limited", flag([](const AxisSample& a) { return a.speed_limited; }));
  }
  return s.build(name.c_str());
}

// The comparison as `rrf-trial compare --format csv --units rad` writes it: one element per line (a
// trial and joint in a group, then the group's statistics per joint), as columns.
MatVar comparisonStruct(const TrialComparison& c) {
  constexpr double kNaN = TrackingMetrics::kNaN;
  std::vector<std::string> kind, group, controller, footwear, tags, status, joint;
  std::vector<double> trial_id, steady_start, steady, whole, max_abs, range, pct, contact, swing, n, sd, delta, e_time,
      a_time, e_cycle, a_cycle, limited;
  std::vector<std::uint8_t> baseline;
  for (const ComparisonGroup& g : c.groups) {
    for (std::size_t r : g.rows) {
      const ComparisonRow& row = c.rows[r];
      for (const TrialJointMetrics& jm : row.metrics.joints) {
        if (!jm.present) continue;
        const auto& m = jm.metrics;
        const auto& d = row.deviation[jointIndex(jm.joint)];
        kind.push_back("trial");
        group.push_back(g.key);
        trial_id.push_back(static_cast<double>(row.summary.id.value));
        controller.push_back(row.summary.controller);
        footwear.push_back(row.summary.footwear_id);
        std::string t;
        for (const auto& tag : row.summary.tags) t += (t.empty() ? "" : ",") + tag;
        tags.push_back(t);
        status.push_back(std::string(trialStatusName(row.summary.status)));
        joint.push_back(std::string(jointName(jm.joint)));
        steady_start.push_back(row.metrics.steady_start_s);
        steady.push_back(m.steady_rmse_rad);
        whole.push_back(m.rmse_rad);
        max_abs.push_back(m.max_abs_error_rad);
        range.push_back(m.range_rad);
        pct.push_back(m.steady_pct_of_range);
        contact.push_back(m.contact_rmse_rad);
        swing.push_back(m.swing_rmse_rad);
        n.push_back(1.0);
        sd.push_back(kNaN);
        delta.push_back(d ? d->delta_steady_rmse_rad : kNaN);
        e_time.push_back(d ? d->rms_error_diff_time_rad : kNaN);
        a_time.push_back(d ? d->rms_angle_diff_time_rad : kNaN);
        e_cycle.push_back(d ? d->rms_error_diff_cycle_rad : kNaN);
        a_cycle.push_back(d ? d->rms_angle_diff_cycle_rad : kNaN);
        limited.push_back(jm.speed_limited_fraction);
        baseline.push_back(row.is_baseline ? 1 : 0);
      }
    }
    for (Joint j : kAllJoints) {
      const GroupJointStatistics& st = g.joints[jointIndex(j)];
      if (st.steady_rmse_rad.n == 0) continue;
      kind.push_back("group");
      group.push_back(g.key);
      trial_id.push_back(kNaN);
      controller.emplace_back();
      footwear.emplace_back();
      tags.emplace_back();
      status.emplace_back();
      joint.push_back(std::string(jointName(j)));
      steady_start.push_back(kNaN);
      steady.push_back(st.steady_rmse_rad.mean);
      whole.push_back(st.whole_rmse_rad.mean);
      max_abs.push_back(kNaN);
      range.push_back(st.mean_range_rad);
      pct.push_back(st.pct_of_range);
      contact.push_back(st.contact_rmse_rad.mean);
      swing.push_back(st.swing_rmse_rad.mean);
      n.push_back(static_cast<double>(st.steady_rmse_rad.n));
      sd.push_back(st.steady_rmse_rad.sd);
      for (auto* v : {&delta, &e_time, &a_time, &e_cycle, &a_cycle, &limited}) v->push_back(kNaN);
      baseline.push_back(0);
    }
  }
  MatStruct s;
  s.add("row_kind", cellOfText(kind, true));
  s.add("group", cellOfText(group, true));
  s.add("trial_id", doubles(trial_id));
  s.add("controller", cellOfText(controller, true));
  s.add("footwear_id", cellOfText(footwear, true));
  s.add("tags", cellOfText(tags, true));
  s.add("status", cellOfText(status, true));
  s.add("joint", cellOfText(joint, true));
  s.add("steady_start_s", doubles(steady_start));
  s.add("steady_rmse_rad", doubles(steady));
  s.add("whole_rmse_rad", doubles(whole));
  s.add("max_abs_error_rad", doubles(max_abs));
  s.add("range_rad", doubles(range));
  s.add("pct_of_range", doubles(pct));
  s.add("contact_rmse_rad", doubles(contact));
  s.add("swing_rmse_rad", doubles(swing));
  s.add("n", doubles(n));
  s.add("sd_steady_rmse_rad", doubles(sd));
  s.add("delta_steady_rmse_rad", doubles(delta));
  s.add("rms_error_diff_time_rad", doubles(e_time));
  s.add("rms_angle_diff_time_rad", doubles(a_time));
  s.add("rms_error_diff_cycle_rad", doubles(e_cycle));
  s.add("rms_angle_diff_cycle_rad", doubles(a_cycle));
  s.add("speed_limited_fraction", doubles(limited));
  s.add("is_baseline", numericColumn(baseline, MAT_C_UINT8, MAT_T_UINT8, MAT_F_LOGICAL));
  return s.build("comparison");
}

MatVar comparisonOptionsStruct(const TrialComparison& c, const std::string& workspace) {
  MatStruct s;
  s.add("group_by", text(groupByName(c.group_by)));
  s.add("baseline", c.baseline ? scalar(static_cast<double>(c.baseline->value)) : emptyDouble());
  s.add("units", text("SI (rad)"));
  s.add("workspace", text(workspace));
  return s.build("comparison_options");
}

}  // namespace

void exportTrialsMat(const TrialStore& store, const std::vector<TrialId>& ids, const ComparisonOptions& options,
                     const std::filesystem::path& file) {
  ComparisonOptions o = options;
  o.skip_damaged = false;  // a damaged trial throws, naming its batch: no file with a hole in a trial
  const TrialComparison cmp = compareTrials(store, ids, o);
  const std::filesystem::path tmp = file.string() + ".tmp";
  struct MatClose {
    void operator()(mat_t* m) const noexcept { Mat_Close(m); }
  };
  std::unique_ptr<mat_t, MatClose> mat(Mat_CreateVer(tmp.string().c_str(), nullptr, MAT_FT_MAT5));
  if (!mat) throw std::runtime_error("cannot write " + file.string() + " (cannot create " + tmp.string() + ")");
  const auto write = [&](MatVar v) {
    if (Mat_VarWrite(mat.get(), v.get(), MAT_COMPRESSION_ZLIB) != 0) {
      mat.reset();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + file.string() + " (writing " + v->name + " failed)");
    }
  };
  // One trial in memory at a time beside the comparison's figures.
  for (const ComparisonRow& row : cmp.rows) {
    const LoadedTrial t = loadTrial(store, row.summary.id);
    write(trialStruct(t, row.metrics, "trial_" + std::to_string(row.summary.id.value)));
  }
  write(comparisonStruct(cmp));
  write(comparisonOptionsStruct(cmp, store.file().string()));
  mat.reset();
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

int verifyWorkspace(const std::filesystem::path& file, TableFormat format, std::ostream& out) {
  std::error_code ec;
  if (!TrialStore::isLabStoreLocation(file.string()) && !std::filesystem::exists(file, ec))
    throw std::runtime_error("workspace " + file.string() + " does not exist");
  std::optional<TrialStore> store;
  try {
    store.emplace(TrialStore::open(file));
  } catch (const TrialStoreError& e) {
    // Too damaged to open is a finding of verify, not a failure of it.
    if (e.kind() != TrialStoreError::Kind::Corrupt) throw;
    if (format == TableFormat::Json) {
      out << json{{"workspace", file.string()}, {"intact", false}, {"opened", false}, {"error", e.what()}}.dump(2)
          << "\n";
    } else {
      out << e.what() << "\n" << file.string() << ": damaged: the workspace cannot be opened\n";
    }
    return 1;
  }
  const WorkspaceCheck c = store->verify();
  if (format == TableFormat::Json) {
    json bad = json::array();
    for (const DamagedBatch& d : c.damaged) bad.push_back(damagedJson(d));
    out << json{{"workspace", file.string()}, {"intact", c.intact()},   {"opened", true},
                {"trials", c.trials},         {"batches", c.batches},   {"integrity", c.integrity},
                {"damaged_batches", bad},     {"problems", c.problems}, {"summary", c.summary()}}
               .dump(2)
        << "\n";
  } else {
    for (const std::string& line : c.integrity) out << "integrity_check: " << line << "\n";
    for (const DamagedBatch& d : c.damaged) out << d.describe() << "\n";
    for (const std::string& p : c.problems) out << p << "\n";
    out << c.summary() << "\n";
  }
  return c.intact() ? 0 : 1;
}

int workspaceCommand(const std::string& command, const WorkspaceOptions& o, std::ostream& out, std::ostream& err) {
  const std::vector<TrialId>& ids = o.ids;
  const auto need_ids = [&](std::size_t min, std::size_t max, const char* what) {
    if (ids.size() < min || ids.size() > max) throw UsageError("'" + command + "' needs " + what);
  };
  if (command == "list") {
    TrialStore store = openExistingWorkspace(o.workspace);
    listTrials(store, o.format, out, o.filter);
    return 0;
  }
  if (command == "verify") return verifyWorkspace(o.workspace, o.format, out);
  if (command == "show") {
    need_ids(1, 1, "one trial id");
    TrialStore store = openExistingWorkspace(o.workspace);
    return showTrial(store, ids[0], o.format, out) ? 0 : 1;
  }
  if (command == "golden") {
    if (o.clear) {
      need_ids(0, 0, "no trial id with --clear");
      TrialStore store = openExistingWorkspace(o.workspace);
      clearGoldenTrial(store);
      out << "no golden trial in " << o.workspace << "\n";
      return 0;
    }
    need_ids(1, 1, "one trial id (or --clear)");
    TrialStore store = openExistingWorkspace(o.workspace);
    setGoldenTrial(store, ids[0]);
    out << "trial #" << ids[0].value << " is the golden baseline of " << o.workspace << "\n";
    return 0;
  }
  if (command == "compare") {
    need_ids(1, 100000, "at least one trial id");
    ComparisonOptions c = comparisonOptions(o);
    c.skip_damaged = true;  // the others are compared, the damaged ones named
    const ExportUnit unit = o.units.value_or("deg") == "deg" ? ExportUnit::Degrees : ExportUnit::Si;
    TrialStore store = openExistingWorkspace(o.workspace);
    const TrialComparison cmp = compareTrials(store, ids, c);
    reportLeftOut(cmp, command, err);
    if (o.format == TableFormat::Json)
      writeComparisonJson(out, cmp);
    else if (o.format == TableFormat::Csv)
      writeComparisonCsv(out, cmp, unit);
    else if (!cmp.rows.empty())
      writeComparisonText(cmp, out);
    return cmp.left_out.empty() ? 0 : 1;
  }
  // export
  if (o.csv.has_value() + o.report.has_value() + o.mat.has_value() != 1)
    throw UsageError("'export' needs one of --csv OUT, --report OUT.html and --mat OUT.mat");
  if (o.csv) {
    need_ids(1, 1, "one trial id with --csv");
    const ExportUnit unit = o.units == "deg" ? ExportUnit::Degrees : ExportUnit::Si;
    TrialStore store = openExistingWorkspace(o.workspace);
    exportTrialCsv(store, ids[0], *o.csv, unit);
    out << "wrote " << *o.csv << " (trial #" << ids[0].value << ", " << store.loadSamples(ids[0]).size()
        << " samples)\n";
    return 0;
  }
  if (o.mat) {
    need_ids(1, 100000, "at least one trial id with --mat");
    TrialStore store = openExistingWorkspace(o.workspace);
    exportTrialsMat(store, ids, comparisonOptions(o), *o.mat);
    out << "wrote " << *o.mat << " (" << ids.size() << " trial(s), MAT level 5)\n";
    return 0;
  }
  need_ids(1, 100000, "at least one trial id with --report");
  ComparisonOptions c = comparisonOptions(o);
  c.skip_damaged = true;
  TrialStore store = openExistingWorkspace(o.workspace);
  const TrialComparison cmp = compareTrials(store, ids, c);
  reportLeftOut(cmp, command, err);
  if (cmp.rows.empty()) {
    err << "rrf-trial export: no trial left to report; " << *o.report << " not written\n";
    return 1;
  }
  HtmlReportOptions h;
  h.workspace = o.workspace;
  h.gait_cycles = reportCycles(store, cmp);
  writeHtmlReportFile(*o.report, cmp, h);
  out << "wrote " << *o.report << " (" << cmp.rows.size() << " trial(s)";
  if (!cmp.left_out.empty()) out << "; " << cmp.left_out.size() << " left out: damaged";
  out << ")\n";
  return cmp.left_out.empty() ? 0 : 1;
}

}  // namespace rrf::cli
