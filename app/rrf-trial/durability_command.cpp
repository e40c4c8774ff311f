#include "durability_command.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ccm_check.hpp"
#include "footwear/durability_protocol.hpp"
#include "footwear/durability_recorder.hpp"
#include "footwear/durability_report.hpp"
#include "trial/store/durability_log.hpp"
#include "trial_options.hpp"
#include "workspace_commands.hpp"

namespace rrf::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onDurabilityInterrupt(int) { g_stop.store(true); }

}  // namespace

std::vector<std::string> withoutOptions(const std::vector<std::string>& args,
                                        const std::vector<std::string>& with_value,
                                        const std::vector<std::string>& flags) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    bool skip = std::find(flags.begin(), flags.end(), a) != flags.end();
    for (const std::string& o : with_value) {
      if (a == o) {
        ++i;  // and its value
        skip = true;
      } else if (a.rfind(o + "=", 0) == 0) {
        skip = true;
      }
    }
    if (!skip) out.push_back(a);
  }
  return out;
}

namespace {

// Ctrl-C stops the run as an operator would: at the end of the chunk of cycles in progress; the cycles
// done so far are kept and the run can be resumed. A second Ctrl-C is the default (kill).
struct InterruptGuard {
  using Handler = void (*)(int);
  Handler previous;
  InterruptGuard() : previous(std::signal(SIGINT, onDurabilityInterrupt)) { g_stop.store(false); }
  ~InterruptGuard() { std::signal(SIGINT, previous); }
};

bool hasOption(const std::vector<std::string>& args, const std::string& opt) {
  return std::any_of(args.begin(), args.end(),
                     [&](const std::string& a) { return a == opt || a.rfind(opt + "=", 0) == 0; });
}

// The protocol's profile and controller become trial options; giving them twice is refused, so that a
// run never silently follows something other than what its protocol says.
std::vector<std::string> withProtocolSetup(std::vector<std::string> args, const DurabilityProtocol& p) {
  const auto add = [&](const std::string& opt, const std::string& value) {
    if (value.empty()) return;
    if (hasOption(args, opt))
      throw UsageError(opt + " is given by the protocol (\"" + p.name + "\"): drop it from the command line");
    args.push_back(opt);
    args.push_back(value);
  };
  add("--profile", p.profile_file);
  add("--map", p.profile_map);
  add("--mtp-profile", p.mtp_profile_file);
  add("--mtp-map", p.mtp_profile_map);
  if (p.stride_s) {
    std::ostringstream s;
    s.precision(17);
    s << *p.stride_s;
    add("--stride", s.str());
  }
  if (p.contact_torque_Nm) {
    std::ostringstream s;
    s.precision(17);
    s << *p.contact_torque_Nm;
    add("--contact-torque", s.str());
  }
  add("--controller", p.controller);
  if (!hasOption(args, "--mode")) {
    args.push_back("--mode");
    args.push_back("hybrid");
  }
  return args;
}

// The arguments of `durability` that describe the setup (stored with the run, replayed on resume): all
// but the run's own options and the workspace (where the run is, not how it runs).
std::vector<std::string> setupArgs(const std::vector<std::string>& args) {
  return withoutOptions(args, {"--protocol", "--resume", "--stop-after-cycles", "--workspace"},
                        {"--through-pauses", "--quiet"});
}

std::string megabytes(double bytes) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(bytes < 1e7 ? 2 : 0);
  s << bytes / 1e6 << " MB";
  return s.str();
}

class SegmentFilter final : public RecordingFilter {
 public:
  SegmentFilter(const DurabilityProtocol& protocol, DurabilitySegmentPlan plan, DurabilityLog& log,
                std::optional<std::uint64_t> stop_at)
      : protocol_(protocol), plan_(plan), log_(log), stop_at_(stop_at) {}

  SampleSink& attach(TrialRecorder* recorder, TrialId trial) override {
    plan_.segment = log_.beginSegment(plan_.run, trial, plan_.first_cycle);
    rec_ = std::make_unique<DurabilityRecorder>(protocol_, plan_, log_, recorder);
    return *rec_;
  }
  void finish() override {
    try {
      rec_->finish();
    } catch (const TrialStoreError& e) {
      error_ = e.what();
    }
  }
  bool shouldStop() override {
    if (!rec_) return false;
    if (!rec_->logError().empty()) return true;
    if (g_stop.load()) return true;
    return stop_at_ && rec_->cyclesDone() >= *stop_at_;
  }
  DurabilityRecorder* recorder() const { return rec_.get(); }
  const std::string& error() const { return error_.empty() && rec_ ? rec_->logError() : error_; }

 private:
  const DurabilityProtocol& protocol_;
  DurabilitySegmentPlan plan_;
  DurabilityLog& log_;
  std::optional<std::uint64_t> stop_at_;
  std::unique_ptr<DurabilityRecorder> rec_;
  std::string error_;
};

// The digital twin's wear when a segment starts: its shoe has had the touchdowns of the cycles done and of
// every earlier segment's ramp-in, and its cables the proximal travel of those cycles. The twin of one
// segment cannot hand its state to the next (a crash loses it), so the state is rebuilt from the run's
// record: touchdowns counted exactly, travel estimated as the reference's own travel per cycle
// (transmission ratio x the sum of |d phi_ref| at the control rate) times the cycles. docs/footwear.md
// states this and its effect.
struct TwinWear {
  std::array<std::uint64_t, kJointCount> touchdowns{};
  std::array<double, kJointCount> travel_rad{};
};

TwinWear twinWearAfter(const EngineTrialSpec& gait, std::uint64_t cycles_before, double stride_s, double rate_hz) {
  TwinWear w;
  for (Joint j : kAllJoints) {
    const auto& setup = gait.trial.joints[jointIndex(j)];
    w.touchdowns[jointIndex(j)] = cycles_before;
    if (!setup || !setup->reference || cycles_before == 0) continue;
    const auto n = static_cast<std::size_t>(std::llround(stride_s * rate_hz));
    double travel = 0.0, prev = setup->reference->at(0.0).angle_rad;
    for (std::size_t i = 1; i <= n; ++i) {
      const double x = setup->reference->at(static_cast<double>(i) / rate_hz).angle_rad;
      travel += std::abs(x - prev);
      prev = x;
    }
    w.travel_rad[jointIndex(j)] =
        transmissionRatio(gait.trial.twin.axis(j)) * travel * static_cast<double>(cycles_before);
  }
  return w;
}

// Any trial of the run (a gait segment or a CCM check's excitation) runs on the twin worn so far.
void applyTwinWear(EngineTrialSpec& spec, const TwinWear& w) {
  for (Joint j : kAllJoints) {
    AxisTwinParams& a = spec.trial.twin.axis(j);
    a.shoe.initial_cycles += w.touchdowns[jointIndex(j)];
    a.wear.initial_travel_rad += w.travel_rad[jointIndex(j)];
  }
}

// A CCM check already stored at this cycle (a resumed run does not repeat it).
bool checkedAt(const DurabilityLog& log, std::int64_t run, std::uint64_t cycle) {
  for (const DurabilityNotice& n : log.notices(run))
    if (n.kind == NoticeKind::Reidentification && n.cycle == cycle) return true;
  return false;
}

int ccmCheck(const DurabilityProtocol& protocol, const std::vector<std::string>& setup, const std::string& workspace,
             const SegmentSpecFor& spec_for, TrialStore& store, DurabilityLog& log, std::int64_t run,
             std::uint64_t done, const TwinWear& wear, hw::RigKind rig, std::ostream& out, std::ostream& err) {
  std::vector<CcmCheckJoint> check;
  try {
    check = runCcmCheck(
        protocol, setup, workspace, spec_for,
        [&](EngineTrialSpec& s) {
          if (rig != hw::RigKind::SocketCan) applyTwinWear(s, wear);
        },
        store, "CCM check of durability run " + std::to_string(run) + " at cycle " + std::to_string(done));
  } catch (const std::exception& e) {
    const std::string why = std::string("the CCM check at cycle ") + std::to_string(done) + " failed: " + e.what();
    log.setStatus(run, RunStatus::Failed, why);
    log.addNotice(run, DurabilityNotice{done, {}, NoticeKind::Failure, why, "{}"});
    err << "rrf-trial: durability run " << run << ": " << why << "\n";
    return 1;
  }
  // The first check of the run is the reference.
  std::vector<CcmCheckJoint> first;
  for (const DurabilityNotice& n : log.notices(run))
    if (n.kind == NoticeKind::Reidentification) {
      first = ccmCheckFromJson(n.data_json);
      break;
    }
  std::ostringstream text;
  text.precision(4);
  text << "CCM check at cycle " << done << ":";
  std::vector<std::string> warnings;
  for (const CcmCheckJoint& c : check) {
    text << " " << jointName(c.joint) << " kappa_eta " << c.kappa_eta_Nm << " +- " << c.kappa_eta_se_Nm << " N m, nu_c "
         << c.nu_c_Nm_s_per_rad << " +- " << c.nu_c_se_Nm_s_per_rad << " N m s/rad (trial #" << c.trial.value << ")";
    for (const CcmCheckJoint& f : first) {
      if (f.joint != c.joint || f.kappa_eta_Nm <= 0.0 || f.nu_c_Nm_s_per_rad <= 0.0) continue;
      const double rise_k = c.kappa_eta_Nm / f.kappa_eta_Nm - 1.0;
      const double rise_n = c.nu_c_Nm_s_per_rad / f.nu_c_Nm_s_per_rad - 1.0;
      text << " [" << (rise_k >= 0 ? "+" : "") << 100.0 * rise_k << " %, " << (rise_n >= 0 ? "+" : "") << 100.0 * rise_n
           << " % over the first check]";
      // The warning follows kappa_eta, the friction's best-determined parameter (docs/identification.md);
      // nu_c is reported beside it, its standard error is several times larger.
      if (rise_k > protocol.maintenance.friction_rise) {
        std::ostringstream w;
        w.precision(3);
        w << "CCM maintenance due (" << jointName(c.joint) << "): friction (kappa_eta) up " << 100.0 * rise_k
          << " % since the first check (" << f.kappa_eta_Nm << " -> " << c.kappa_eta_Nm << " N m; nu_c "
          << f.nu_c_Nm_s_per_rad << " -> " << c.nu_c_Nm_s_per_rad << " N m s/rad; limit "
          << 100.0 * protocol.maintenance.friction_rise << " %)";
        warnings.push_back(w.str());
      }
    }
  }
  const std::string evidence = ccmCheckJson(check);
  log.addNotice(run, DurabilityNotice{done, {}, NoticeKind::Reidentification, text.str(), evidence});
  out << "  " << text.str() << "\n";
  for (const std::string& w : warnings) {
    log.addNotice(run, DurabilityNotice{done, {}, NoticeKind::Maintenance, w, evidence});
    out << "  cycle " << done << ": " << w << "\n";
  }
  return 0;
}

std::string resumeHint(const std::string& workspace, std::int64_t run) {
  return "rrf-trial durability --resume " + std::to_string(run) + " --workspace " + workspace;
}

}  // namespace

int durabilityCommand(const DurabilityOptions& o, const std::string& workspace, const std::vector<std::string>& args,
                      const SegmentSpecFor& spec_for, std::ostream& out, std::ostream& err) {
  if (o.protocol.has_value() == o.resume.has_value())
    throw UsageError("give --protocol FILE (a new run) or --resume RUN (continue one)");
  if (workspace.empty()) throw UsageError("a durability run needs --workspace FILE (where its cycles are stored)");
  if (TrialStore::isLabStoreLocation(workspace))
    throw UsageError("--workspace: a durability run is recorded into a workspace file on this PC, not the lab store");
  TrialStore store = TrialStore::open(workspace);
  DurabilityLog log = DurabilityLog::open(workspace);

  DurabilityProtocol protocol;
  std::vector<std::string> setup;
  std::int64_t run_id = 0;
  if (o.protocol) {
    protocol = loadDurabilityProtocol(*o.protocol);
    setup = withProtocolSetup(setupArgs(args), protocol);
  } else {
    run_id = *o.resume;
    const DurabilityRun r = log.run(run_id);
    if (r.status == RunStatus::Completed)
      throw UsageError("durability run " + std::to_string(run_id) + " is completed (" + std::to_string(r.cycles_done) +
                       " cycles); there is nothing to resume");
    protocol = parseDurabilityProtocol(r.protocol_json, "durability run " + std::to_string(run_id) + " protocol");
    const auto j = nlohmann::json::parse(r.setup_json);
    setup = j.at("args").get<std::vector<std::string>>();
    if (!setupArgs(args).empty())
      throw UsageError(
          "--resume continues the run with the setup it was started with; give only --resume, "
          "--workspace and --through-pauses / --stop-after-cycles / --quiet");
    if (r.status == RunStatus::Interrupted)
      log.addNotice(run_id, DurabilityNotice{r.cycles_done, {}, NoticeKind::Interrupted, r.status_reason, "{}"});
    log.addNotice(run_id, DurabilityNotice{r.cycles_done,
                                           {},
                                           NoticeKind::Resume,
                                           "resumed after " + std::string(runStatusName(r.status)) +
                                               (r.status_reason.empty() ? "" : " (" + r.status_reason + ")"),
                                           "{}"});
  }
  std::vector<std::string> full = setup;
  full.push_back("--workspace");
  full.push_back(workspace);
  EngineTrialSpec spec = spec_for(full);
  if (!spec.context.reference_period_s)
    throw UsageError("a durability run needs a gait profile with one cycle length (--profile, --stride)");
  const double stride = *spec.context.reference_period_s;
  const double rate = spec.trial.control_rate_hz;
  const std::uint64_t planned = protocol.plannedCycles(stride);
  if (planned == 0)
    throw UsageError("the protocol plans no whole gait cycle at a " + std::to_string(stride) + " s stride");

  if (o.protocol) {
    DurabilityRun r;
    r.name = protocol.name;
    r.footwear_id = spec.context.footwear_id;
    r.operator_name = spec.context.operator_name;
    r.planned_cycles = planned;
    r.stride_s = stride;
    r.protocol_json = durabilityProtocolJson(protocol);
    r.setup_json = nlohmann::json{{"source", "rrf-trial"}, {"args", setup}}.dump();
    run_id = log.createRun(r);
    log.addNotice(run_id, DurabilityNotice{0, {}, NoticeKind::Start, "started: " + protocol.name, "{}"});
  }
  const std::uint64_t done0 = log.cyclesDone(run_id);
  const DurabilityDiskEstimate disk = durabilityDiskEstimate(protocol, done0, planned, stride, rate);
  std::error_code ec;
  const auto space = std::filesystem::space(std::filesystem::absolute(workspace).parent_path(), ec);
  out << "durability run " << run_id << " \"" << protocol.name << "\": " << done0 << " of " << planned
      << " cycles done, stride " << stride << " s; raw samples of about " << disk.raw_cycles
      << " cycles; disk needed about " << megabytes(disk.bytes);
  if (!ec) out << " (" << megabytes(static_cast<double>(space.available)) << " free)";
  out << "\n";
  if (!ec && disk.bytes > static_cast<double>(space.available)) {
    log.setStatus(run_id, RunStatus::Failed, "not enough disk space for the run's raw samples");
    err << "rrf-trial: durability run " << run_id << ": the workspace's disk has "
        << megabytes(static_cast<double>(space.available)) << " free, the run needs about " << megabytes(disk.bytes)
        << " (raw_samples in the protocol keeps fewer cycles)\n";
    return 1;
  }

  InterruptGuard interrupt;
  const std::uint64_t first_seed = spec.trial.seed;
  for (;;) {
    const std::uint64_t done = log.cyclesDone(run_id);
    if (done >= planned) {
      log.setStatus(run_id, RunStatus::Completed);
      log.addNotice(run_id,
                    DurabilityNotice{done, {}, NoticeKind::End, "completed " + std::to_string(done) + " cycles", "{}"});
      out << "durability run " << run_id << " completed: " << done << " cycles\n";
      return 0;
    }
    const std::uint64_t segments_before = log.segments(run_id).size();
    if (protocol.reidentify_every_cycles > 0 && done % protocol.reidentify_every_cycles == 0 &&
        !checkedAt(log, run_id, done)) {
      const int rc = ccmCheck(protocol, setup, workspace, spec_for, store, log, run_id, done,
                              twinWearAfter(spec, done + segments_before * protocol.ramp_in_cycles, stride, rate),
                              spec.rig, out, err);
      if (rc != 0) return rc;
    }
    const std::uint64_t seg_end = protocol.segmentEnd(done, planned, !o.through_pauses);
    auto pause = o.through_pauses ? std::nullopt : protocol.nextPause(done, planned);
    if (pause && pause->first != seg_end) pause.reset();  // this segment ends at a CCM check
    DurabilitySegmentPlan plan;
    plan.run = run_id;
    plan.first_cycle = done;
    plan.end_cycle = seg_end;
    plan.period_s = stride;
    plan.rate_hz = rate;
    std::optional<std::uint64_t> stop_at;
    if (o.stop_after_cycles) stop_at = done0 + *o.stop_after_cycles;
    SegmentFilter filter(protocol, plan, log, stop_at);
    EngineTrialSpec seg = spec;
    // The ramp-in cycles, then the segment's cycles; one sample more so that the last cycle is seen whole.
    seg.trial.duration_s = static_cast<double>(protocol.ramp_in_cycles + (seg_end - done)) * stride + 1.0 / rate;
    seg.trial.steady_start_s =
        std::min(seg.trial.duration_s / 2.0, static_cast<double>(protocol.ramp_in_cycles) * stride);
    seg.trial.seed = first_seed + segments_before;
    if (spec.rig != hw::RigKind::SocketCan)
      applyTwinWear(seg, twinWearAfter(spec, done + segments_before * protocol.ramp_in_cycles, stride, rate));
    seg.context.tags.push_back("durability");
    seg.context.notes = (seg.context.notes.empty() ? "" : seg.context.notes + "; ") + "durability run " +
                        std::to_string(run_id) + " (" + protocol.name + "), from cycle " + std::to_string(done);
    const EngineTrialOutcome oc = runEngineTrial(seg, &store, &filter);
    const std::uint64_t now_done = log.cyclesDone(run_id);
    if (DurabilityRecorder* rec = filter.recorder())
      for (const DurabilityNotice& n : rec->notices()) out << "  cycle " << n.cycle << ": " << n.text << "\n";
    out << "segment " << (log.segments(run_id).size() - 1) << " (trial #" << oc.id.value << "): cycles " << done << ".."
        << now_done << ", raw samples of " << (filter.recorder() ? filter.recorder()->rawCyclesKept() : 0)
        << " cycles kept\n";
    if (!filter.error().empty() || oc.recorder.state == RecorderState::Failed) {
      const std::string why = !filter.error().empty() ? filter.error() : oc.recorder.error;
      log.setStatus(run_id, RunStatus::Failed, why);
      log.addNotice(run_id, DurabilityNotice{now_done, {}, NoticeKind::Failure, why, "{}"});
      err << "rrf-trial: durability run " << run_id << " stopped after " << now_done << " cycles: " << why
          << "\n  what was stored stays; resume with: " << resumeHint(workspace, run_id) << "\n";
      return 1;
    }
    if (oc.result.trip) {
      const std::string why = std::string("the supervisor stopped the trial: ") + tripName(oc.result.trip->cause) +
                              " on the " + std::string(jointName(oc.result.trip->joint)) +
                              " at t = " + std::to_string(oc.result.trip->t_s) + " s of trial #" +
                              std::to_string(oc.id.value);
      log.setStatus(run_id, RunStatus::Failed, why);
      log.addNotice(run_id, DurabilityNotice{now_done, {}, NoticeKind::Failure, why, "{}"});
      err << "rrf-trial: durability run " << run_id << " stopped after " << now_done << " cycles: " << why
          << "\n  resume with: " << resumeHint(workspace, run_id) << "\n";
      return 1;
    }
    if (now_done < seg_end) {
      const std::string why = g_stop.load() ? "stopped by the operator (Ctrl-C)" : "stopped after the cycles asked for";
      log.setStatus(run_id, RunStatus::Stopped, why);
      log.addNotice(run_id, DurabilityNotice{now_done, {}, NoticeKind::Stop, why, "{}"});
      out << "durability run " << run_id << " " << why << " at cycle " << now_done << " of " << planned
          << "; resume with: " << resumeHint(workspace, run_id) << "\n";
      return 0;
    }
    if (pause) {
      const std::string prompt = pause->second.empty() ? "planned pause" : pause->second;
      log.setStatus(run_id, RunStatus::Paused, prompt);
      log.addNotice(run_id, DurabilityNotice{now_done, {}, NoticeKind::Pause, prompt, "{}"});
      out << "durability run " << run_id << " paused after " << now_done << " cycles: " << prompt
          << "\n  resume with: " << resumeHint(workspace, run_id) << "\n";
      return 0;
    }
  }
}

int durabilityListCommand(const std::string& workspace, std::ostream& out) {
  TrialStore store = openExistingWorkspace(workspace);
  DurabilityLog log = DurabilityLog::open(workspace);
  const auto runs = log.listRuns();
  if (runs.empty()) {
    out << "no durability runs in " << workspace << "\n";
    return 0;
  }
  for (const DurabilityRun& r : runs) {
    out << r.id << "  " << runStatusName(r.status) << "  " << r.cycles_done << "/" << r.planned_cycles << " cycles  \""
        << r.name << "\"  footwear " << (r.footwear_id.empty() ? "-" : r.footwear_id) << "  started " << r.created_utc;
    if (!r.status_reason.empty()) out << "  (" << r.status_reason << ")";
    out << "\n";
  }
  return 0;
}

int durabilityReportCommand(const DurabilityOptions& o, const std::string& workspace, std::ostream& out) {
  if (o.runs.empty()) throw UsageError("give --run RUN (durability-list shows the runs)");
  if (!o.csv && !o.html) throw UsageError("give --csv OUT and/or --html OUT");
  if (o.csv && o.runs.size() != 1) throw UsageError("--csv writes one run's per-cycle table: give one --run");
  TrialStore store = openExistingWorkspace(workspace);
  DurabilityLog log = DurabilityLog::open(workspace);
  std::vector<DurabilityReportData> data;
  for (std::int64_t r : o.runs) data.push_back(loadDurabilityReport(log, r, &store));
  if (o.csv) {
    writeDurabilityCsvFile(*o.csv, data.front());
    out << "wrote " << *o.csv << " (" << data.front().cycles.size() << " cycles)\n";
  }
  if (o.html) {
    writeDurabilityHtmlFile(*o.html, data);
    out << "wrote " << *o.html << " (" << data.size() << " run(s))\n";
  }
  return 0;
}

}  // namespace rrf::cli
