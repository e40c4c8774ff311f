#include "trial/trial_export.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/units.hpp"
#include "trial/chart_ticks.hpp"

namespace rrf {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

namespace {

// One double channel of an axis: its name stem, SI unit, degree unit (empty: stays SI) and member.
struct AxisChannel {
  const char* stem;
  const char* si_unit;
  const char* deg_unit;
  double AxisSample::*member;
};

constexpr AxisChannel kAxisChannels[] = {
    {"ref_angle", "rad", "deg", &AxisSample::ref_angle_rad},
    {"ref_velocity", "rad_s", "deg_s", &AxisSample::ref_velocity_rad_s},
    {"ref_accel", "rad_s2", "deg_s2", &AxisSample::ref_accel_rad_s2},
    {"torque_ref", "Nm", "", &AxisSample::torque_ref_Nm},
    {"joint_angle", "rad", "deg", &AxisSample::joint_angle_rad},
    {"proximal_angle", "rad", "deg", &AxisSample::proximal_angle_rad},
    {"motor_velocity", "rad_s", "deg_s", &AxisSample::motor_velocity_rad_s},
    {"joint_torque_est", "Nm", "", &AxisSample::joint_torque_est_Nm},
    {"torque_cmd", "Nm", "", &AxisSample::torque_cmd_Nm},
    {"speed_limit_motor", "rad_s", "deg_s", &AxisSample::speed_limit_motor_rad_s},
    {"error", "rad", "deg", &AxisSample::error_rad},
};
// The adaptive estimates: always SI (their units are the law's own).
constexpr const char* kEstimateColumns[] = {"est_psi_Nm_s2_per_rad", "est_b_per_s",      "est_H_rad_s2",
                                            "est_theta1_per_s2",     "est_theta2_per_s", "est_theta3"};
constexpr const char* kFlagColumns[] = {"in_contact", "active", "enabled", "io_ok"};
constexpr std::size_t kHeadColumns = 6;  // cycle, t_s, state, mode, wake_latency_ns, compute_ns
constexpr std::size_t kAxisColumns = std::size(kAxisChannels) + std::size(kEstimateColumns) + std::size(kFlagColumns);

double* estimate(AxisSample& a, std::size_t i) {
  switch (i) {
    case 0:
      return &a.estimates.psi;
    case 1:
      return &a.estimates.b;
    case 2:
      return &a.estimates.H;
    default:
      return &a.estimates.theta[i - 3];
  }
}

void putDouble(std::string& line, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  line.append(buf, r.ptr);
}

void putInt(std::string& line, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, r.ptr);
}

std::string csvEscape(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string htmlEscape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string joinTags(const std::vector<std::string>& tags) {
  std::string s;
  for (const auto& t : tags) s += (s.empty() ? "" : ";") + t;
  return s;
}

}  // namespace

std::vector<std::string> sampleCsvColumns(ExportUnit unit) {
  std::vector<std::string> c = {"cycle", "t_s", "state", "mode", "wake_latency_ns", "compute_ns"};
  for (Joint j : kAllJoints) {
    const std::string p = std::string(jointName(j)) + "_";
    for (const AxisChannel& ch : kAxisChannels) {
      const bool deg = unit == ExportUnit::Degrees && ch.deg_unit[0] != '\0';
      c.push_back(p + ch.stem + "_" + (deg ? ch.deg_unit : ch.si_unit));
    }
    for (const char* e : kEstimateColumns) c.push_back(p + e);
    for (const char* f : kFlagColumns) c.push_back(p + f);
  }
  return c;
}

void writeSamplesCsv(std::ostream& out, const std::vector<EngineSample>& samples, ExportUnit unit) {
  const std::vector<std::string> cols = sampleCsvColumns(unit);
  std::string line;
  for (std::size_t i = 0; i < cols.size(); ++i) line += (i ? "," : "") + cols[i];
  out << line << '\n';
  for (const EngineSample& s : samples) {
    line.clear();
    putInt(line, static_cast<std::int64_t>(s.cycle));
    line += ',';
    putDouble(line, s.t_s);
    line += ',';
    putInt(line, static_cast<std::int64_t>(s.state));
    line += ',';
    putInt(line, static_cast<std::int64_t>(s.mode));
    line += ',';
    putInt(line, s.wake_latency_ns);
    line += ',';
    putInt(line, s.compute_ns);
    for (const AxisSample& a : s.axes) {
      for (const AxisChannel& ch : kAxisChannels) {
        const bool deg = unit == ExportUnit::Degrees && ch.deg_unit[0] != '\0';
        line += ',';
        putDouble(line, deg ? radToDeg(a.*ch.member) : a.*ch.member);
      }
      AxisSample copy = a;
      for (std::size_t i = 0; i < std::size(kEstimateColumns); ++i) {
        line += ',';
        putDouble(line, *estimate(copy, i));
      }
      for (std::uint8_t f : {a.in_contact, static_cast<std::uint8_t>(a.active), a.enabled, a.io_ok}) {
        line += ',';
        putInt(line, f);
      }
    }
    line += '\n';
    out << line;
  }
}

std::vector<EngineSample> readSamplesCsv(std::istream& in) {
  std::string header;
  if (!std::getline(in, header)) throw std::runtime_error("sample CSV: empty (no header line)");
  if (!header.empty() && header.back() == '\r') header.pop_back();
  ExportUnit unit = ExportUnit::Si;
  std::vector<std::string> names;
  {
    std::string cell;
    std::istringstream hs(header);
    while (std::getline(hs, cell, ',')) names.push_back(cell);
  }
  if (names == sampleCsvColumns(ExportUnit::Degrees))
    unit = ExportUnit::Degrees;
  else if (names != sampleCsvColumns(ExportUnit::Si))
    throw std::runtime_error("sample CSV, line 1: not the header of an RRF sample export (expected " +
                             std::to_string(sampleCsvColumns().size()) + " columns cycle,t_s,state,...)");
  const std::size_t ncols = names.size();
  std::vector<EngineSample> out;
  std::string line;
  std::size_t line_no = 1;
  std::vector<std::string_view> cells;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    cells.clear();
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      cells.emplace_back(line.data() + start, (comma == std::string::npos ? line.size() : comma) - start);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    const auto where = [&](std::size_t col) {
      return "sample CSV, line " + std::to_string(line_no) + ", column " + std::to_string(col + 1) + " (" +
             (col < ncols ? names[col] : std::string("?")) + ")";
    };
    if (cells.size() != ncols)
      throw std::runtime_error("sample CSV, line " + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                               " values, expected " + std::to_string(ncols));
    const auto real = [&](std::size_t col) {
      double v = 0.0;
      const auto r = std::from_chars(cells[col].data(), cells[col].data() + cells[col].size(), v);
      if (r.ec != std::errc() || r.ptr != cells[col].data() + cells[col].size())
        throw std::runtime_error(where(col) + ": '" + std::string(cells[col]) + "' is not a number");
      return v;
    };
    const auto whole = [&](std::size_t col, std::int64_t lo, std::int64_t hi) {
      std::int64_t v = 0;
      const auto r = std::from_chars(cells[col].data(), cells[col].data() + cells[col].size(), v);
      if (r.ec != std::errc() || r.ptr != cells[col].data() + cells[col].size() || v < lo || v > hi)
        throw std::runtime_error(where(col) + ": '" + std::string(cells[col]) + "' is not a whole number in " +
                                 std::to_string(lo) + ".." + std::to_string(hi));
      return v;
    };
    EngineSample s;
    {
      std::uint64_t c = 0;
      const auto r = std::from_chars(cells[0].data(), cells[0].data() + cells[0].size(), c);
      if (r.ec != std::errc() || r.ptr != cells[0].data() + cells[0].size())
        throw std::runtime_error(where(0) + ": '" + std::string(cells[0]) + "' is not a cycle number");
      s.cycle = c;
    }
    s.t_s = real(1);
    s.state = static_cast<EngineState>(whole(2, 0, 4));
    s.mode = static_cast<ControlMode>(whole(3, 0, 2));
    s.wake_latency_ns = whole(4, INT64_MIN, INT64_MAX);
    s.compute_ns = whole(5, INT64_MIN, INT64_MAX);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      AxisSample& a = s.axes[j];
      std::size_t col = kHeadColumns + j * kAxisColumns;
      for (const AxisChannel& ch : kAxisChannels) {
        const bool deg = unit == ExportUnit::Degrees && ch.deg_unit[0] != '\0';
        const double v = real(col++);
        a.*ch.member = deg ? degToRad(v) : v;
      }
      for (std::size_t i = 0; i < std::size(kEstimateColumns); ++i) *estimate(a, i) = real(col++);
      a.in_contact = static_cast<std::uint8_t>(whole(col++, 0, 1));
      a.active = static_cast<ActiveLaw>(whole(col++, 0, 3));
      a.enabled = static_cast<std::uint8_t>(whole(col++, 0, 1));
      a.io_ok = static_cast<std::uint8_t>(whole(col++, 0, 1));
    }
    out.push_back(s);
  }
  return out;
}

void exportTrialCsv(const TrialStore& store, TrialId id, const std::filesystem::path& file, ExportUnit unit) {
  const std::vector<EngineSample> samples = store.loadSamples(id);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  writeSamplesCsv(out, samples, unit);
  out.flush();
  if (!out) throw std::runtime_error("writing " + file.string() + " failed (disk full?)");
}

// --- comparison table -------------------------------------------------------------------------------

namespace {

struct Cell {
  std::string text;
};

std::string num(double v, int digits = 6) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

double angle(double rad, ExportUnit u) { return u == ExportUnit::Degrees ? radToDeg(rad) : rad; }
const char* unitName(ExportUnit u) { return u == ExportUnit::Degrees ? "deg" : "rad"; }

std::string trialLabel(const TrialSummary& s) { return "#" + std::to_string(s.id.value) + " " + s.controller; }

}  // namespace

void writeComparisonCsv(std::ostream& out, const TrialComparison& c, ExportUnit unit) {
  const std::string u = unitName(unit);
  out << "row_kind,group,trial_id,controller,footwear_id,tags,status,joint,steady_start_s,steady_rmse_" << u
      << ",whole_rmse_" << u << ",max_abs_error_" << u << ",range_" << u << ",pct_of_range,contact_rmse_" << u
      << ",swing_rmse_" << u << ",n,sd_steady_rmse_" << u << ",delta_steady_rmse_" << u << ",rms_error_diff_time_" << u
      << ",rms_angle_diff_time_" << u << ",rms_error_diff_cycle_" << u << ",rms_angle_diff_cycle_" << u
      << ",is_baseline\n";
  const auto a = [&](double rad) { return num(angle(rad, unit), 9); };
  for (const ComparisonGroup& g : c.groups) {
    for (std::size_t r : g.rows) {
      const ComparisonRow& row = c.rows[r];
      for (const TrialJointMetrics& jm : row.metrics.joints) {
        if (!jm.present) continue;
        const auto& m = jm.metrics;
        const auto& d = row.deviation[jointIndex(jm.joint)];
        out << "trial," << csvEscape(g.key) << ',' << row.summary.id.value << ',' << csvEscape(row.summary.controller)
            << ',' << csvEscape(row.summary.footwear_id) << ',' << csvEscape(joinTags(row.summary.tags)) << ','
            << trialStatusName(row.summary.status) << ',' << jointName(jm.joint) << ','
            << num(row.metrics.steady_start_s, 9) << ',' << a(m.steady_rmse_rad) << ',' << a(m.rmse_rad) << ','
            << a(m.max_abs_error_rad) << ',' << a(m.range_rad) << ',' << num(m.steady_pct_of_range, 9) << ','
            << a(m.contact_rmse_rad) << ',' << a(m.swing_rmse_rad) << ",1,," << (d ? a(d->delta_steady_rmse_rad) : "")
            << ',' << (d ? a(d->rms_error_diff_time_rad) : "") << ',' << (d ? a(d->rms_angle_diff_time_rad) : "") << ','
            << (d ? a(d->rms_error_diff_cycle_rad) : "") << ',' << (d ? a(d->rms_angle_diff_cycle_rad) : "") << ','
            << (row.is_baseline ? 1 : 0) << '\n';
      }
    }
    for (Joint j : kAllJoints) {
      const GroupJointStatistics& st = g.joints[jointIndex(j)];
      if (st.steady_rmse_rad.n == 0) continue;
      out << "group," << csvEscape(g.key) << ",,,,,," << jointName(j) << ",," << a(st.steady_rmse_rad.mean) << ','
          << a(st.whole_rmse_rad.mean) << ",," << a(st.mean_range_rad) << ',' << num(st.pct_of_range, 9) << ','
          << a(st.contact_rmse_rad.mean) << ',' << a(st.swing_rmse_rad.mean) << ',' << st.steady_rmse_rad.n << ','
          << a(st.steady_rmse_rad.sd) << ",,,,,,0\n";
    }
  }
}

void writeComparisonJson(std::ostream& out, const TrialComparison& c) {
  using nlohmann::json;
  const auto v = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  const auto stats = [&](const TrialStatistics& s) { return json{{"n", s.n}, {"mean", v(s.mean)}, {"sd", v(s.sd)}}; };
  json j;
  j["group_by"] = groupByName(c.group_by);
  j["baseline"] = c.baseline ? json(c.baseline->value) : json(nullptr);
  j["units"] = "SI (rad)";
  const auto aspects = [](const std::vector<SetupAspect>& list) {
    json names = json::array();
    for (SetupAspect x : list) names.push_back(setupAspectName(x));
    return names;
  };
  j["differs_in"] = aspects(c.differs_in);
  json rows = json::array();
  for (const ComparisonRow& r : c.rows) {
    json jr;
    jr["id"] = r.summary.id.value;
    jr["controller"] = r.summary.controller;
    jr["footwear_id"] = r.summary.footwear_id;
    jr["tags"] = r.summary.tags;
    jr["status"] = trialStatusName(r.summary.status);
    jr["outcome"] =
        r.summary.end.outcome == TrialOutcome::Unknown ? json(nullptr) : json(trialOutcomeName(r.summary.end.outcome));
    jr["ended_as"] = describeTrialEnd(r.summary.end);
    json setup = json::object();
    for (SetupAspect a : kAllSetupAspects) setup[setupAspectName(a)] = r.setup[a].text;
    jr["setup"] = setup;
    jr["steady_start_s"] = r.metrics.steady_start_s;
    jr["running_duration_s"] = r.metrics.running_duration_s;
    jr["is_baseline"] = r.is_baseline;
    jr["speed_limited_fraction"] = v(r.metrics.speed_limited_fraction);
    json joints = json::object();
    for (const TrialJointMetrics& jm : r.metrics.joints) {
      if (!jm.present) continue;
      const auto& m = jm.metrics;
      json x{{"steady_rmse_rad", v(m.steady_rmse_rad)},     {"whole_rmse_rad", v(m.rmse_rad)},
             {"max_abs_error_rad", v(m.max_abs_error_rad)}, {"range_rad", v(m.range_rad)},
             {"pct_of_range", v(m.steady_pct_of_range)},    {"contact_rmse_rad", v(m.contact_rmse_rad)},
             {"swing_rmse_rad", v(m.swing_rmse_rad)},       {"samples", m.samples},
             {"steady_samples", m.steady_samples},          {"speed_limited_fraction", v(jm.speed_limited_fraction)}};
      if (const auto& d = r.deviation[jointIndex(jm.joint)])
        x["baseline_deviation"] = {{"delta_steady_rmse_rad", v(d->delta_steady_rmse_rad)},
                                   {"rms_error_diff_time_rad", v(d->rms_error_diff_time_rad)},
                                   {"rms_angle_diff_time_rad", v(d->rms_angle_diff_time_rad)},
                                   {"rms_error_diff_cycle_rad", v(d->rms_error_diff_cycle_rad)},
                                   {"rms_angle_diff_cycle_rad", v(d->rms_angle_diff_cycle_rad)}};
      joints[std::string(jointName(jm.joint))] = x;
    }
    jr["joints"] = joints;
    rows.push_back(jr);
  }
  j["rows"] = rows;
  json groups = json::array();
  for (const ComparisonGroup& g : c.groups) {
    json jg;
    jg["key"] = g.key;
    json ids = json::array();
    for (std::size_t r : g.rows) ids.push_back(c.rows[r].summary.id.value);
    jg["trials"] = ids;
    jg["differs_in"] = aspects(g.differs_in);
    json joints = json::object();
    for (Joint jt : kAllJoints) {
      const GroupJointStatistics& st = g.joints[jointIndex(jt)];
      if (st.steady_rmse_rad.n == 0) continue;
      joints[std::string(jointName(jt))] = {
          {"steady_rmse_rad", stats(st.steady_rmse_rad)},   {"whole_rmse_rad", stats(st.whole_rmse_rad)},
          {"contact_rmse_rad", stats(st.contact_rmse_rad)}, {"swing_rmse_rad", stats(st.swing_rmse_rad)},
          {"mean_range_rad", v(st.mean_range_rad)},         {"pct_of_range", v(st.pct_of_range)}};
    }
    jg["joints"] = joints;
    groups.push_back(jg);
  }
  j["groups"] = groups;
  // Trials left out for damaged sample batches (ComparisonOptions::skip_damaged): always present, so a
  // reader can tell "none" from a file of a build that did not check.
  json left_out = json::array();
  for (const LeftOutTrial& l : c.left_out) {
    json batches = json::array();
    for (const DamagedBatch& d : l.damaged)
      batches.push_back({{"seq", d.seq},
                         {"first_t_s", v(d.first_t_s)},
                         {"last_t_s", v(d.last_t_s)},
                         {"sample_count", d.sample_count},
                         {"problem", d.problem},
                         {"message", d.describe()}});
    left_out.push_back({{"id", l.id.value}, {"was_baseline", l.was_baseline}, {"damaged_batches", batches}});
  }
  j["left_out"] = left_out;
  out << j.dump(2) << '\n';
}

// --- HTML report ------------------------------------------------------------------------------------

namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

struct Box {
  double x0 = 60, y0 = 20, w = 480, h = 220;  // plot area inside the SVG
};

double mapY(const Box& b, double v, double lo, double hi) { return b.y0 + b.h - (v - lo) / (hi - lo) * b.h; }

// Axes with round y ticks (chart_ticks.hpp) across the plot area as grid lines; with x_axis, round x
// ticks below it (the x axis then maps x_axis->lo .. hi onto the box's width).
void svgAxes(std::ostream& o, const Box& b, const ChartAxis& y_axis, const std::string& y_label,
             const std::string& x_label, const ChartAxis* x_axis = nullptr) {
  o << "<line x1='" << b.x0 << "' y1='" << b.y0 + b.h << "' x2='" << b.x0 + b.w << "' y2='" << b.y0 + b.h
    << "' stroke='#000'/>\n<line x1='" << b.x0 << "' y1='" << b.y0 << "' x2='" << b.x0 << "' y2='" << b.y0 + b.h
    << "' stroke='#000'/>\n";
  for (double v : y_axis.ticks) {
    const double y = mapY(b, v, y_axis.lo, y_axis.hi);
    o << "<line x1='" << b.x0 - 4 << "' y1='" << y << "' x2='" << b.x0 + b.w << "' y2='" << y
      << "' stroke='#ddd'/><text class='ytick' x='" << b.x0 - 6 << "' y='" << y + 4
      << "' font-size='10' text-anchor='end'>" << tickLabel(v, y_axis) << "</text>\n";
  }
  if (x_axis) {
    for (double v : x_axis->ticks) {
      const double x = b.x0 + (v - x_axis->lo) / (x_axis->hi - x_axis->lo) * b.w;
      o << "<line x1='" << x << "' y1='" << b.y0 + b.h << "' x2='" << x << "' y2='" << b.y0 + b.h + 4
        << "' stroke='#000'/><text class='xtick' x='" << x << "' y='" << b.y0 + b.h + 16
        << "' font-size='10' text-anchor='middle'>" << tickLabel(v, *x_axis) << "</text>\n";
    }
  }
  o << "<text x='12' y='" << b.y0 + b.h / 2 << "' font-size='11' transform='rotate(-90 12 " << b.y0 + b.h / 2
    << ")' text-anchor='middle'>" << htmlEscape(y_label) << "</text>\n";
  o << "<text x='" << b.x0 + b.w / 2 << "' y='" << b.y0 + b.h + 32 << "' font-size='11' text-anchor='middle'>"
    << htmlEscape(x_label) << "</text>\n";
}

void rmseBarChart(std::ostream& o, const TrialComparison& c, Joint j, ExportUnit unit) {
  const std::size_t ji = jointIndex(j);
  std::vector<std::pair<std::string, double>> bars;
  for (const ComparisonRow& r : c.rows)
    if (r.metrics.joints[ji].present && std::isfinite(r.metrics.joints[ji].metrics.steady_rmse_rad))
      bars.emplace_back(trialLabel(r.summary), angle(r.metrics.joints[ji].metrics.steady_rmse_rad, unit));
  if (bars.empty()) return;
  double top = 0.0;
  for (const auto& b : bars) top = std::max(top, b.second);
  const ChartAxis y_axis = niceAxis(0.0, top > 0.0 ? top * 1.05 : 1.0, 5);
  const double hi = y_axis.hi;
  Box b;
  o << "<figure><svg xmlns='http://www.w3.org/2000/svg' width='560' height='290' class='chart'>\n";
  svgAxes(o, b, y_axis, std::string("steady RMSE (") + unitName(unit) + ")", "trial");
  const double slot = b.w / static_cast<double>(bars.size());
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double x = b.x0 + slot * static_cast<double>(i) + slot * 0.15;
    const double y = mapY(b, bars[i].second, 0.0, hi);
    o << "<rect x='" << x << "' y='" << y << "' width='" << slot * 0.7 << "' height='" << b.y0 + b.h - y << "' fill='"
      << kPalette[i % std::size(kPalette)] << "'><title>" << htmlEscape(bars[i].first) << ": " << num(bars[i].second, 4)
      << "</title></rect>\n";
    o << "<text x='" << x + slot * 0.35 << "' y='" << b.y0 + b.h + 14 << "' font-size='10' text-anchor='middle'>"
      << htmlEscape(bars[i].first) << "</text>\n";
  }
  o << "</svg><figcaption>Steady-state RMSE per trial, " << jointName(j) << "</figcaption></figure>\n";
}

void bandChart(std::ostream& o, const std::vector<double>& phase, const PhaseBand& band, const PhaseBand* ref,
               ExportUnit unit, const std::string& y_label, const std::string& caption) {
  double lo = kInf, hi = -kInf;
  for (std::size_t i = 0; i < phase.size(); ++i) {
    lo = std::min({lo, band.mean[i] - band.sd[i], ref ? ref->mean[i] : kInf});
    hi = std::max({hi, band.mean[i] + band.sd[i], ref ? ref->mean[i] : -kInf});
  }
  lo = angle(lo, unit);
  hi = angle(hi, unit);
  if (!(hi > lo)) {
    lo -= 1.0;
    hi += 1.0;
  }
  const ChartAxis y = niceAxis(lo, hi, 5);
  lo = y.lo;
  hi = y.hi;
  const ChartAxis x = niceAxis(0.0, 100.0, 5);  // 0, 20, ..., 100 % of the gait cycle
  Box b;
  const auto X = [&](double p) { return b.x0 + p / 100.0 * b.w; };
  o << "<figure><svg xmlns='http://www.w3.org/2000/svg' width='560' height='290' class='chart'>\n";
  svgAxes(o, b, y, y_label, "gait cycle (%)", &x);
  o << "<polygon fill='#1f77b4' fill-opacity='0.25' stroke='none' points='";
  for (std::size_t i = 0; i < phase.size(); ++i)
    o << X(phase[i]) << ',' << mapY(b, angle(band.mean[i] + band.sd[i], unit), lo, hi) << ' ';
  for (std::size_t i = phase.size(); i-- > 0;)
    o << X(phase[i]) << ',' << mapY(b, angle(band.mean[i] - band.sd[i], unit), lo, hi) << ' ';
  o << "'/>\n<polyline fill='none' stroke='#1f77b4' stroke-width='1.5' points='";
  for (std::size_t i = 0; i < phase.size(); ++i)
    o << X(phase[i]) << ',' << mapY(b, angle(band.mean[i], unit), lo, hi) << ' ';
  o << "'/>\n";
  if (ref) {
    o << "<polyline fill='none' stroke='#d62728' stroke-dasharray='4 3' stroke-width='1.2' points='";
    for (std::size_t i = 0; i < phase.size(); ++i)
      o << X(phase[i]) << ',' << mapY(b, angle(ref->mean[i], unit), lo, hi) << ' ';
    o << "'/>\n";
  }
  o << "</svg><figcaption>" << htmlEscape(caption) << "</figcaption></figure>\n";
}

void tableCell(std::ostream& o, const std::string& s) { o << "<td>" << htmlEscape(s) << "</td>"; }

}  // namespace

void writeHtmlReport(std::ostream& o, const TrialComparison& c, const HtmlReportOptions& opt) {
  const ExportUnit u = opt.unit;
  const std::string un = unitName(u);
  const auto a = [&](double rad) { return num(angle(rad, u), 4); };
  o << "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'><title>" << htmlEscape(opt.title)
    << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}td:first-child,"
       "th:first-child{text-align:left}tr.group td{font-weight:bold;background:#f6f6f6}figure{display:inline-block;"
       "margin:0.5em}table.setup td{text-align:left}td.differs{background:#fff3cd}p.warning{color:#8a4b00}"
       "</style></head><body>\n";
  o << "<h1>" << htmlEscape(opt.title) << "</h1>\n";
  if (!opt.workspace.empty()) o << "<p>Workspace: <code>" << htmlEscape(opt.workspace) << "</code></p>\n";
  o << "<p>Grouped by " << groupByName(c.group_by)
    << ". Steady RMSE over t &ge; the trial's steady start; SD is the "
       "sample SD (n - 1) across the group's trials; % of range = mean RMSE / mean reference range.";
  if (c.baseline) o << " Baseline (golden): trial #" << c.baseline->value << ".";
  o << "</p>\n";
  // What differed between the trials: their setup, and a warning for every group that mixes setups.
  if (!c.differs_in.empty())
    o << "<p class='differs'><strong>These trials differ in: " << htmlEscape(setupAspectList(c.differs_in))
      << ".</strong></p>\n";
  for (const ComparisonGroup& g : c.groups)
    if (!g.differs_in.empty())
      o << "<p class='differs warning'><strong>Group " << htmlEscape(g.key)
        << ": these trials differ in: " << htmlEscape(setupAspectList(g.differs_in))
        << "</strong> - its mean and SD mix different setups.</p>\n";
  // Trials whose samples are damaged are named, with the lost time ranges, rather than silently absent.
  for (const LeftOutTrial& l : c.left_out) {
    o << "<p class='warning'><strong>Trial #" << l.id.value << (l.was_baseline ? " (the baseline)" : "")
      << " is left out: its samples are damaged.</strong>";
    for (const DamagedBatch& d : l.damaged) o << "<br>" << htmlEscape(d.describe());
    o << "</p>\n";
  }
  o << "<h2>Trials</h2>\n<table class='setup'><tr><th>trial</th><th>outcome</th>";
  for (SetupAspect aspect : kAllSetupAspects) o << "<th>" << setupAspectName(aspect) << "</th>";
  o << "</tr>\n";
  for (const ComparisonRow& row : c.rows) {
    o << "<tr>";
    tableCell(o, trialLabel(row.summary) + (row.is_baseline ? " (golden)" : ""));
    tableCell(o, describeTrialEnd(row.summary.end));
    for (SetupAspect aspect : kAllSetupAspects) {
      const bool differs = std::find(c.differs_in.begin(), c.differs_in.end(), aspect) != c.differs_in.end();
      o << (differs ? "<td class='differs'>" : "<td>") << htmlEscape(row.setup[aspect].text) << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</table>\n";
  for (Joint j : kAllJoints) {
    const std::size_t ji = jointIndex(j);
    bool any = false;
    for (const auto& r : c.rows) any = any || r.metrics.joints[ji].present;
    if (!any) continue;
    o << "<h2>" << (j == Joint::Ankle ? "Ankle" : "MTP") << "</h2>\n<table><tr><th>trial</th><th>group</th>"
      << "<th>footwear</th><th>tags</th><th>status</th><th>steady RMSE (" << un << ")</th><th>whole RMSE (" << un
      << ")</th><th>max |e| (" << un << ")</th><th>% of range</th><th>contact RMSE (" << un << ")</th><th>swing RMSE ("
      << un << ")</th>";
    if (c.baseline)
      o << "<th>&Delta; RMSE vs baseline (" << un << ")</th><th>RMS &Delta;e, time (" << un
        << ")</th><th>RMS &Delta;e, cycle (" << un << ")</th>";
    o << "</tr>\n";
    for (const ComparisonGroup& g : c.groups) {
      for (std::size_t r : g.rows) {
        const ComparisonRow& row = c.rows[r];
        const TrialJointMetrics& jm = row.metrics.joints[ji];
        if (!jm.present) continue;
        o << "<tr>";
        tableCell(o, trialLabel(row.summary) + (row.is_baseline ? " (golden)" : ""));
        tableCell(o, g.key);
        tableCell(o, row.summary.footwear_id);
        tableCell(o, joinTags(row.summary.tags));
        tableCell(o, std::string(trialStatusName(row.summary.status)));
        tableCell(o, a(jm.metrics.steady_rmse_rad));
        tableCell(o, a(jm.metrics.rmse_rad));
        tableCell(o, a(jm.metrics.max_abs_error_rad));
        tableCell(o, num(jm.metrics.steady_pct_of_range, 3));
        tableCell(o, a(jm.metrics.contact_rmse_rad));
        tableCell(o, a(jm.metrics.swing_rmse_rad));
        if (c.baseline) {
          const auto& d = row.deviation[ji];
          tableCell(o, d ? a(d->delta_steady_rmse_rad) : "");
          tableCell(o, d ? a(d->rms_error_diff_time_rad) : "");
          tableCell(o, d ? a(d->rms_error_diff_cycle_rad) : "");
        }
        o << "</tr>\n";
      }
      const GroupJointStatistics& st = g.joints[ji];
      if (st.steady_rmse_rad.n == 0) continue;
      o << "<tr class='group'>";
      tableCell(o, g.key + ": average (n = " + std::to_string(st.steady_rmse_rad.n) + ")");
      tableCell(o, g.key);
      tableCell(o, "");
      tableCell(o, "");
      tableCell(o, "SD " + a(st.steady_rmse_rad.sd));
      tableCell(o, a(st.steady_rmse_rad.mean));
      tableCell(o, a(st.whole_rmse_rad.mean));
      tableCell(o, "");
      tableCell(o, num(st.pct_of_range, 3));
      tableCell(o, a(st.contact_rmse_rad.mean));
      tableCell(o, a(st.swing_rmse_rad.mean));
      if (c.baseline) o << "<td></td><td></td><td></td>";
      o << "</tr>\n";
    }
    o << "</table>\n";
    if (opt.rmse_bar_chart) rmseBarChart(o, c, j, u);
  }
  if (!opt.gait_cycles.empty()) {
    o << "<h2>Gait cycles (mean &plusmn; SD across cycles; dashed: reference)</h2>\n";
    for (const ReportTrialCycles& tc : opt.gait_cycles) {
      for (Joint j : kAllJoints) {
        const auto& jc = tc.cycles.joints[jointIndex(j)];
        if (!jc) continue;
        const std::string what = tc.label + ", " + std::string(jointName(j)) + ": " +
                                 std::to_string(jc->cycles.size()) + " cycles (" + cycleSourceName(jc->source) + ", " +
                                 num(jc->mean_period_s, 4) + " s)";
        bandChart(o, tc.cycles.phase_pct, jc->measured_rad, &jc->reference_rad, u, "angle (" + un + ")",
                  what + ", angle");
        bandChart(o, tc.cycles.phase_pct, jc->error_rad, nullptr, u, "error (" + un + ")", what + ", tracking error");
      }
    }
  }
  if (!opt.images.empty()) {
    o << "<h2>Plots</h2>\n";
    for (const ReportImage& im : opt.images)
      o << "<figure><img src='" << htmlEscape(im.path) << "' alt='" << htmlEscape(im.caption) << "'><figcaption>"
        << htmlEscape(im.caption) << "</figcaption></figure>\n";
  }
  o << "</body></html>\n";
}

void writeHtmlReportFile(const std::filesystem::path& file, const TrialComparison& c,
                         const HtmlReportOptions& options) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  writeHtmlReport(out, c, options);
  out.flush();
  if (!out) throw std::runtime_error("writing " + file.string() + " failed (disk full?)");
}

}  // namespace rrf
