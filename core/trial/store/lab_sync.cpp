#include "trial/store/lab_sync.hpp"

#include <cstdio>
#include <optional>
#include <thread>

#include "trial/store/sqlite_db.hpp"

namespace rrf {
namespace {

using Kind = TrialStoreError::Kind;
using Clock = std::chrono::steady_clock;

std::string trialName(const TrialSummary& t) {
  return "trial " + std::to_string(t.id.value) + " (" + t.trial_uid + ")";
}

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Failures that no retry mends and that would fail every other trial too.
bool stopsTheSync(Kind k) noexcept { return k == Kind::DiskFull || k == Kind::PermissionDenied; }

class LabConnection {
 public:
  LabConnection(std::string location, const LabSyncOptions& options,
                const std::function<bool(const LabSyncProgress&)>& progress, LabSyncReport& report)
      : location_(std::move(location)), options_(options), progress_(progress), report_(report) {}

  TrialStore& store() { return *store_; }
  bool open() { return connect(LabSyncProgress{}); }

  // After a lost connection: reconnects until retry_for has passed since the loss, reporting progress
  // as at `where`. Returns false when the caller stopped the sync meanwhile; throws the last error when
  // the time is up.
  bool reconnect(const LabSyncProgress& where) {
    store_.reset();
    ++report_.reconnects;
    return connect(where);
  }

 private:
  bool connect(LabSyncProgress where) {
    const Clock::time_point t0 = Clock::now();
    for (;;) {
      try {
        store_.emplace(TrialStore::open(location_, options_.lab_options));
        return true;
      } catch (const TrialStoreError& e) {
        if (e.kind() != Kind::Unavailable || Clock::now() - t0 >= options_.retry_for) throw;
        if (progress_) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "the lab store cannot be reached: retrying (%.0f s of %.0f s)",
                        secondsSince(t0), std::chrono::duration<double>(options_.retry_for).count());
          where.text = buf;
          if (!progress_(where)) return false;
        }
        std::this_thread::sleep_for(options_.retry_every);
      }
    }
  }

  std::string location_;
  const LabSyncOptions& options_;
  const std::function<bool(const LabSyncProgress&)>& progress_;
  LabSyncReport& report_;
  std::optional<TrialStore> store_;
};

}  // namespace

std::string LabSyncReport::summary() const {
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f s", seconds);
  std::string s = std::to_string(total) + (total == 1 ? " finished trial: " : " finished trials: ") +
                  std::to_string(pushed) + " pushed, " + std::to_string(already) + " already in " +
                  (store_name.empty() ? std::string("the lab store") : store_name) + ", " + std::to_string(failed) +
                  " failed";
  if (still_recording > 0) s += ", " + std::to_string(still_recording) + " still recording (not pushed)";
  if (reconnects > 0) s += ", " + std::to_string(reconnects) + (reconnects == 1 ? " reconnection" : " reconnections");
  s += " (" + std::string(secs) + ")";
  if (stopped) s += "; the sync stopped before the end";
  return s;
}

LabSyncReport syncToLabStore(TrialStore& local, const std::string& lab_location, const LabSyncOptions& options,
                             const std::function<bool(const LabSyncProgress&)>& progress) {
  const Clock::time_point t0 = Clock::now();
  LabSyncReport report;
  if (!TrialStore::isLabStoreLocation(lab_location))
    throw TrialStoreError(Kind::InvalidArgument, "syncing " + local.describe() + ": '" + lab_location +
                                                     "' is not a lab store location (a postgresql:// URI or a libpq "
                                                     "connection string such as 'service=rrf-lab')");
  LabConnection lab(lab_location, options, progress, report);
  if (!lab.open()) {
    report.stopped = true;
    return report;
  }
  std::string store_uid = lab.store().storeUid();
  report.store_name = lab.store().describe();

  std::vector<TrialSummary> trials;
  std::size_t recording = 0;
  for (TrialSummary& t : local.listTrials()) {
    if (t.status == TrialStatus::Recording)
      ++recording;
    else
      trials.push_back(std::move(t));
  }
  report.total = trials.size();
  report.still_recording = recording;

  for (std::size_t i = 0; i < trials.size() && !report.stopped; ++i) {
    const TrialSummary& t = trials[i];
    LabSyncProgress where{i, trials.size(), t.id, "pushing " + trialName(t)};
    if (progress && !progress(where)) {
      report.stopped = true;
      break;
    }
    bool marked = false;
    for (const SyncMark& m : local.syncMarks(t.id)) marked = marked || m.store_uid == store_uid;
    if (marked && !options.recheck) {
      ++report.already;
      continue;
    }
    for (;;) {
      try {
        const std::string local_hash = local.contentHash(t.id);
        std::optional<TrialId> remote = lab.store().findTrial(t.trial_uid);
        const bool existed = remote.has_value();
        if (!remote) remote = lab.store().copyTrialFrom(local, t.id);
        const std::string lab_hash = lab.store().contentHash(*remote);
        if (lab_hash != local_hash) {
          ++report.failed;
          report.problems.push_back(trialName(t) + ": the lab store's copy (trial " + std::to_string(remote->value) +
                                    ") hashes to " + lab_hash + ", the workspace's to " + local_hash +
                                    ": not marked synced; compare the two copies");
          break;
        }
        local.recordSync(t.id,
                         SyncMark{store_uid, report.store_name, remote->value, local_hash, store_detail::utcNow()});
        if (existed) {
          ++report.already;
        } else {
          ++report.pushed;
          report.samples_pushed += t.sample_count;
        }
        break;
      } catch (const TrialStoreError& e) {
        if (e.kind() == Kind::Unavailable) {
          if (!lab.reconnect(where)) {
            report.stopped = true;
            break;
          }
          // The same lab store? A different server behind the same name would get duplicates.
          if (lab.store().storeUid() != store_uid)
            throw TrialStoreError(Kind::InvalidArgument,
                                  "syncing to " + report.store_name + ": after reconnecting it is another lab store");
          continue;  // the trial's transaction rolled back: push it again
        }
        ++report.failed;
        report.problems.push_back(trialName(t) + ": " + e.what());
        if (stopsTheSync(e.kind())) {
          report.problems.push_back(e.kind() == Kind::DiskFull
                                        ? "the lab store is out of disk space: the sync stopped; the workspace is "
                                          "unchanged and the trials not pushed stay in it for the next sync"
                                        : "the lab store refused the push: the sync stopped (is this login an "
                                          "operator of the lab store?)");
          report.stopped = true;
        }
        break;
      }
    }
  }
  report.seconds = secondsSince(t0);
  return report;
}

}  // namespace rrf
