#include "footwear/durability_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "footwear/cycle_fields.hpp"

namespace rrf {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* jointKey(Joint j) { return j == Joint::Ankle ? "ankle" : "mtp"; }
const char* jointTitle(Joint j) { return j == Joint::Ankle ? "Ankle" : "MTP"; }

std::string num(double x, int digits = 5) {
  if (!std::isfinite(x)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string pct(double f) {
  if (!std::isfinite(f)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f %%", 100.0 * f);
  return b;
}

// An SVG line plot of one figure against the cycle number, min/max-decimated to at most 600 columns.
std::string trendSvg(const DurabilityReportData& d, Joint j, std::size_t field,
                     const std::vector<std::uint64_t>& marks) {
  const CycleField& f = kCycleFields[field];
  std::vector<std::pair<double, double>> pts;
  for (const StoredCycle& c : d.cycles) {
    const double y = c.metrics.joints[jointIndex(j)].*(f.member);
    if (std::isfinite(y)) pts.emplace_back(static_cast<double>(c.metrics.index), y);
  }
  if (pts.size() < 2) return "<p>(no cycles with this figure)</p>";
  const double x0 = pts.front().first, x1 = std::max(pts.back().first, x0 + 1.0);
  double y0 = pts.front().second, y1 = y0;
  for (const auto& p : pts) y0 = std::min(y0, p.second), y1 = std::max(y1, p.second);
  if (y1 - y0 < 1e-12 * (std::abs(y0) + 1.0)) y1 = y0 + 1.0;
  constexpr int W = 640, H = 200, L = 60, B = 30;
  const auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - 10); };
  const auto Y = [&](double y) { return 10 + (y1 - y) / (y1 - y0) * (H - B - 10); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" role=\"img\" aria-label=\"" << jointTitle(j) << " " << f.label << " against cycle\">";
  s << "<rect x=\"" << L << "\" y=\"10\" width=\"" << W - L - 10 << "\" height=\"" << H - B - 10
    << "\" fill=\"none\" stroke=\"#888\"/>";
  // Columns: min and max of each, so a 30,000-cycle run draws as fast as a short one and loses no spike.
  constexpr std::size_t cols = W - L - 10;
  std::vector<double> lo(cols, kNaN), hi(cols, kNaN);
  for (const auto& p : pts) {
    const auto c = static_cast<std::size_t>(
        std::clamp((p.first - x0) / (x1 - x0) * static_cast<double>(cols - 1), 0.0, static_cast<double>(cols - 1)));
    lo[c] = std::isnan(lo[c]) ? p.second : std::min(lo[c], p.second);
    hi[c] = std::isnan(hi[c]) ? p.second : std::max(hi[c], p.second);
  }
  s << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1\" points=\"";
  for (std::size_t c = 0; c < cols; ++c) {
    if (std::isnan(lo[c])) continue;
    const double x = L + static_cast<double>(c);
    s << x << "," << Y(lo[c]) << " " << x << "," << Y(hi[c]) << " ";
  }
  s << "\"/>";
  for (std::uint64_t m : marks) {
    const double x = X(static_cast<double>(m));
    s << "<line x1=\"" << x << "\" x2=\"" << x << "\" y1=\"10\" y2=\"" << H - B
      << "\" stroke=\"#d62728\" stroke-dasharray=\"4 3\"/>";
  }
  s << "<text x=\"" << L - 4 << "\" y=\"16\" font-size=\"11\" text-anchor=\"end\">" << num(y1, 4) << "</text>";
  s << "<text x=\"" << L - 4 << "\" y=\"" << H - B << "\" font-size=\"11\" text-anchor=\"end\">" << num(y0, 4)
    << "</text>";
  s << "<text x=\"" << L << "\" y=\"" << H - 12 << "\" font-size=\"11\">cycle " << num(x0, 8) << "</text>";
  s << "<text x=\"" << W - 10 << "\" y=\"" << H - 12 << "\" font-size=\"11\" text-anchor=\"end\">cycle " << num(x1, 8)
    << "</text>";
  s << "<text x=\"" << (L + W) / 2 << "\" y=\"" << H - 12 << "\" font-size=\"11\" text-anchor=\"middle\">" << f.label
    << " (" << f.unit << ")</text></svg>";
  return s.str();
}

bool isShoeField(std::size_t i) {
  const std::string n = kCycleFields[i].name;
  return n == "bending_stiffness_Nm_per_rad" || n == "energy_loop_J" || n == "torque_max_Nm" || n == "angle_max_rad" ||
         n == "contact_duration_s";
}

}  // namespace

DurabilityReportData loadDurabilityReport(const DurabilityLog& log, std::int64_t run, const TrialStore* trial_store) {
  DurabilityReportData d;
  d.run = log.run(run);
  d.segments = log.segments(run);
  d.cycles = log.cycles(run);
  d.notices = log.notices(run);
  if (trial_store)
    for (const DurabilitySegment& s : d.segments)
      if (s.trial) d.segment_trials.push_back(trial_store->meta(*s.trial));
  return d;
}

std::vector<FigureSummary> summarizeFigures(const DurabilityReportData& d, std::size_t summary_cycles) {
  std::vector<FigureSummary> out;
  for (Joint j : kAllJoints) {
    for (std::size_t f = 0; f < kCycleFields.size(); ++f) {
      FigureSummary s;
      s.joint = j;
      s.field = f;
      double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0, a = 0, b = 0;
      std::vector<double> values;
      for (const StoredCycle& c : d.cycles) {
        const double y = c.metrics.joints[jointIndex(j)].*(kCycleFields[f].member);
        if (!std::isfinite(y)) continue;
        const double x = static_cast<double>(c.metrics.index);
        sx += x, sy += y, sxx += x * x, sxy += x * y, n += 1;
        values.push_back(y);
      }
      if (values.empty()) continue;
      const std::size_t k = std::min(summary_cycles, values.size());
      for (std::size_t i = 0; i < k; ++i) a += values[i];
      for (std::size_t i = values.size() - k; i < values.size(); ++i) b += values[i];
      s.start_n = s.end_n = k;
      s.start_mean = a / static_cast<double>(k);
      s.end_mean = b / static_cast<double>(k);
      s.change_fraction = s.start_mean != 0.0 ? s.end_mean / s.start_mean - 1.0 : kNaN;
      const double den = n * sxx - sx * sx;
      s.slope_per_1000_cycles = den > 0.0 ? 1000.0 * (n * sxy - sx * sy) / den : kNaN;
      out.push_back(s);
    }
  }
  return out;
}

void writeDurabilityCsv(std::ostream& out, const DurabilityReportData& d) {
  out << "# durability run " << d.run.id << " (" << d.run.run_uid << "): " << d.run.name << "; footwear "
      << d.run.footwear_id << "; " << d.cycles.size() << " cycles; SI units\n";
  out << "cycle,segment,start_s,end_s,samples,complete,flags,raw_kept";
  for (Joint j : kAllJoints) {
    out << "," << jointKey(j) << "_present";
    for (const CycleField& f : kCycleFields) out << "," << jointKey(j) << "_" << f.name;
    out << "," << jointKey(j) << "_speed_limited_samples";
  }
  out << "\n";
  char b[64];
  const auto real = [&](double x) {
    if (!std::isfinite(x)) return std::string();
    std::snprintf(b, sizeof b, "%.17g", x);
    return std::string(b);
  };
  for (const StoredCycle& c : d.cycles) {
    const CycleMetrics& m = c.metrics;
    out << m.index << "," << c.segment << "," << real(m.start_s) << "," << real(m.end_s) << "," << m.samples << ","
        << int(m.complete) << "," << c.flags << "," << (c.raw_kept ? 1 : 0);
    for (Joint j : kAllJoints) {
      const JointCycleMetrics& jm = m.joints[jointIndex(j)];
      out << "," << int(jm.present);
      for (const CycleField& f : kCycleFields) out << "," << real(jm.*(f.member));
      out << "," << jm.speed_limited_samples;
    }
    out << "\n";
  }
}

void writeDurabilityCsvFile(const std::filesystem::path& file, const DurabilityReportData& d) {
  std::ofstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error(file.string() + ": cannot be written");
  writeDurabilityCsv(f, d);
  if (!f.flush()) throw std::runtime_error(file.string() + ": writing failed (disk full?)");
}

std::string durabilityHtml(const std::vector<DurabilityReportData>& runs) {
  std::ostringstream h;
  h << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>Footwear durability report</title><style>"
       "body{font-family:sans-serif;margin:2em;max-width:60em}table{border-collapse:collapse;margin:0.5em 0}"
       "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}td.l,th.l{text-align:left}"
       ".warn{color:#b00}</style></head><body><h1>Footwear durability report</h1>";
  if (runs.size() > 1) {
    h << "<h2>Across shoes</h2><table><tr><th class=l>footwear</th><th class=l>run</th><th>cycles</th>";
    for (Joint j : {Joint::Mtp, Joint::Ankle})
      h << "<th>" << jointTitle(j) << " stiffness start (N m/rad)</th><th>end</th><th>change</th>";
    h << "</tr>";
    for (const auto& d : runs) {
      h << "<tr><td class=l>" << esc(d.run.footwear_id) << "</td><td class=l>" << d.run.id << " " << esc(d.run.name)
        << "</td><td>" << d.cycles.size() << "</td>";
      const auto sums = summarizeFigures(d);
      for (Joint j : {Joint::Mtp, Joint::Ankle}) {
        bool found = false;
        for (const auto& s : sums)
          if (s.joint == j && std::string(kCycleFields[s.field].name) == "bending_stiffness_Nm_per_rad") {
            h << "<td>" << num(s.start_mean) << "</td><td>" << num(s.end_mean) << "</td><td>" << pct(s.change_fraction)
              << "</td>";
            found = true;
          }
        if (!found) h << "<td></td><td></td><td></td>";
      }
      h << "</tr>";
    }
    h << "</table>";
  }
  for (const auto& d : runs) {
    h << "<h2>Footwear " << esc(d.run.footwear_id.empty() ? "(none given)" : d.run.footwear_id) << " - run " << d.run.id
      << ": " << esc(d.run.name) << "</h2>";
    h << "<table><tr><th class=l>status</th><td class=l>" << runStatusName(d.run.status)
      << (d.run.status_reason.empty() ? "" : " (" + esc(d.run.status_reason) + ")") << "</td></tr>"
      << "<tr><th class=l>cycles</th><td class=l>" << d.cycles.size() << " of " << d.run.planned_cycles << ", stride "
      << num(d.run.stride_s) << " s</td></tr>"
      << "<tr><th class=l>started</th><td class=l>" << esc(d.run.created_utc) << ", last written "
      << esc(d.run.updated_utc) << "</td></tr>"
      << "<tr><th class=l>operator</th><td class=l>" << esc(d.run.operator_name) << "</td></tr>"
      << "<tr><th class=l>segments</th><td class=l>" << d.segments.size() << "</td></tr>";
    if (!d.segment_trials.empty()) {
      const TrialMeta& t = d.segment_trials.front();
      h << "<tr><th class=l>profile</th><td class=l>" << esc(t.profile_name) << "</td></tr>"
        << "<tr><th class=l>controller, mode</th><td class=l>" << esc(t.controller) << ", " << esc(t.mode)
        << "</td></tr>"
        << "<tr><th class=l>rig</th><td class=l>"
        << (t.drive_identity.empty() ? std::string("digital twin") : esc(t.drive_identity)) << "</td></tr>";
    }
    h << "</table>";
    h << "<h3>Start and end of the run</h3><p>Mean of the first and the last 100 cycles (or fewer), the change, and "
         "the least-squares trend.</p><table><tr><th class=l>joint</th><th "
         "class=l>figure</th><th>unit</th><th>start</th>"
         "<th>end</th><th>change</th><th>trend per 1000 cycles</th></tr>";
    for (const auto& s : summarizeFigures(d)) {
      if (!isShoeField(s.field)) continue;
      const CycleField& f = kCycleFields[s.field];
      h << "<tr><td class=l>" << jointTitle(s.joint) << "</td><td class=l>" << f.label << "</td><td>" << f.unit
        << "</td><td>" << num(s.start_mean) << "</td><td>" << num(s.end_mean) << "</td><td>" << pct(s.change_fraction)
        << "</td><td>" << num(s.slope_per_1000_cycles) << "</td></tr>";
    }
    h << "</table>";
    std::vector<std::uint64_t> marks;
    h << "<h3>Pauses, detections and warnings</h3><table><tr><th>cycle</th><th class=l>time (UTC)</th><th "
         "class=l>kind</th><th class=l>what</th></tr>";
    for (const DurabilityNotice& n : d.notices) {
      const bool warn = n.kind == NoticeKind::Detection || n.kind == NoticeKind::Maintenance ||
                        n.kind == NoticeKind::Failure || n.kind == NoticeKind::Interrupted;
      if (n.kind == NoticeKind::Detection || n.kind == NoticeKind::Maintenance) marks.push_back(n.cycle);
      h << "<tr" << (warn ? " class=warn" : "") << "><td>" << n.cycle << "</td><td class=l>" << esc(n.utc)
        << "</td><td class=l>" << noticeKindName(n.kind) << "</td><td class=l>" << esc(n.text) << "</td></tr>";
    }
    h << "</table><h3>Trends</h3><p>Dashed red lines: detections and maintenance warnings.</p>";
    for (Joint j : {Joint::Mtp, Joint::Ankle})
      for (std::size_t f = 0; f < kCycleFields.size(); ++f) {
        const std::string n = kCycleFields[f].name;
        if (n != "bending_stiffness_Nm_per_rad" && n != "energy_loop_J" && n != "torque_max_Nm" &&
            n != "contact_command_rms_Nm")
          continue;
        h << "<h4>" << jointTitle(j) << ": " << kCycleFields[f].label << "</h4>" << trendSvg(d, j, f, marks);
      }
  }
  h << "<p>Figures in SI units; definitions in the RRF Workbench documentation (docs/footwear.md).</p></body></html>\n";
  return h.str();
}

void writeDurabilityHtmlFile(const std::filesystem::path& file, const std::vector<DurabilityReportData>& runs) {
  std::ofstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error(file.string() + ": cannot be written");
  f << durabilityHtml(runs);
  if (!f.flush()) throw std::runtime_error(file.string() + ": writing failed (disk full?)");
}

}  // namespace rrf
