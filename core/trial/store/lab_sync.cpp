#include "trial/store/lab_sync.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <thread>

#include "trial/store/annotation_merge.hpp"
#include "trial/store/sqlite_db.hpp"
#include "trial/trial_comparison.hpp"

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

// A trial's copy in the lab store, verified (equal content hashes) and marked in the workspace.
struct Verified {
  SyncMark mark;
  bool copied = false;  // by this call (false: the lab store held it already)
};

// Pushes the trial unless the lab store holds it already, hashes both copies and, when they are
// equal, marks it synced in the workspace. nullopt, with the problem reported, when they differ.
std::optional<Verified> pushAndVerify(TrialStore& local, TrialStore& lab, const TrialSummary& t,
                                      const std::string& store_uid, LabSyncReport& report,
                                      const std::optional<SyncMark>& previous) {
  // The notes and tags the copy starts from, read before copying: an edit made while it is copied is
  // then found by the merge that follows rather than taken as agreed.
  const TrialMeta before = local.meta(t.id);
  const std::string local_hash = local.contentHash(t.id);
  std::optional<TrialId> remote = lab.findTrial(t.trial_uid);
  const bool existed = remote.has_value();
  if (!remote) remote = lab.copyTrialFrom(local, t.id);
  const std::string lab_hash = lab.contentHash(*remote);
  if (lab_hash != local_hash) {
    report.problems.push_back(trialName(t) + ": the lab store's copy (trial " + std::to_string(remote->value) +
                              ") hashes to " + lab_hash + ", the workspace's to " + local_hash +
                              ": not marked synced; compare the two copies");
    return std::nullopt;
  }
  SyncMark m{store_uid, report.store_name, remote->value, local_hash, store_detail::utcNow(), {}, {}};
  if (previous && previous->remote_id == remote->value) {
    m.notes_sha256 = previous->notes_sha256;
    m.tags_sha256 = previous->tags_sha256;
  } else if (existed) {
    // In the lab store but not marked here (a sync stopped between its push and its mark): what the
    // lab store holds is what was pushed.
    const TrialMeta there = lab.meta(*remote);
    m.notes_sha256 = notesDigest(there.notes);
    m.tags_sha256 = tagsDigest(there.tags);
  } else {
    m.notes_sha256 = notesDigest(before.notes);
    m.tags_sha256 = tagsDigest(before.tags);
  }
  local.recordSync(t.id, m);
  return Verified{m, !existed};
}

// How a conflict shows each side's value: tags as a list without 'golden' (which is not merged), notes
// quoted on one line and cut after 60 characters.
std::string tagList(const std::vector<std::string>& tags) {
  std::string s;
  for (const std::string& t : tags)
    if (t != kGoldenTag) s += (s.empty() ? "" : ", ") + t;
  return "[" + s + "]";
}
std::string quotedNotes(std::string notes) {
  constexpr std::size_t kShown = 60;
  std::replace(notes.begin(), notes.end(), '\n', ' ');
  if (notes.size() > kShown) notes = notes.substr(0, kShown) + "...";
  return "\"" + notes + "\"";
}

// Merges the notes and the tags of a synced trial three ways (annotation_merge.hpp) and remembers
// what both sides agree on after each field, so that an update cut off midway is found done by the
// next run. A refused update or a conflict is reported and stops nothing else; a lost connection is
// thrown (the caller reconnects and runs this again). `pushed` is set when a field was updated in the
// lab store (and stays set across the caller's retries). Returns false, with the problem reported, when
// the lab store no longer holds the copy the mark names.
bool keepAnnotationsInStep(TrialStore& local, TrialStore& lab, const TrialSummary& t, SyncMark& mark,
                           LabSyncReport& report, bool& pushed) {
  const TrialId remote{mark.remote_id};
  TrialMeta there;
  try {
    there = lab.meta(remote);
  } catch (const TrialStoreError& e) {
    if (e.kind() != Kind::NotFound) throw;
  }
  if (there.trial_uid != t.trial_uid) {
    report.problems.push_back(trialName(t) + ": the lab store no longer holds its copy (trial " +
                              std::to_string(remote.value) +
                              " there; an admin may have deleted it): `rrf-trial sync --recheck` pushes it again");
    return false;
  }
  const TrialMeta here = local.meta(t.id);
  const std::string here_notes = notesDigest(here.notes);
  const std::string here_tags = tagsDigest(here.tags);
  const AnnotationMerge notes = mergeAnnotation(mark.notes_sha256, here_notes, notesDigest(there.notes));
  const AnnotationMerge tags = mergeAnnotation(mark.tags_sha256, here_tags, tagsDigest(there.tags));
  const auto remember = [&](std::string SyncMark::*field, const std::string& digest) {
    if (mark.*field == digest) return;
    SyncMark next = mark;
    next.*field = digest;
    local.recordSync(t.id, next);
    mark = next;
  };
  try {
    if (notes == AnnotationMerge::PushWorkspace) {
      lab.setNotes(remote, here.notes);
      pushed = true;
    }
    if (notes == AnnotationMerge::PushWorkspace || notes == AnnotationMerge::RecordAgreement)
      remember(&SyncMark::notes_sha256, here_notes);
    if (tags == AnnotationMerge::PushWorkspace) {
      lab.setTagsExcept(remote, here.tags, kGoldenTag);  // the analysts' baseline stays as it is
      pushed = true;
    }
    if (tags == AnnotationMerge::PushWorkspace || tags == AnnotationMerge::RecordAgreement)
      remember(&SyncMark::tags_sha256, here_tags);
  } catch (const TrialStoreError& e) {
    if (e.kind() != Kind::PermissionDenied) throw;
    ++report.annotations_not_pushed;
    report.problems.push_back(trialName(t) +
                              ": its notes or tags were edited in the workspace since the last sync, but the lab "
                              "store refused the update: " +
                              e.what());
    return true;
  }
  if (notes == AnnotationMerge::Conflict || tags == AnnotationMerge::Conflict) {
    ++report.annotations_not_pushed;
    const bool n = notes == AnnotationMerge::Conflict;
    const bool g = tags == AnnotationMerge::Conflict;
    const auto side = [&](const char* where, const TrialMeta& m) {
      return std::string(where) + ": " + (n ? "notes " + quotedNotes(m.notes) : "") + (n && g ? ", " : "") +
             (g ? "tags " + tagList(m.tags) : "");
    };
    report.problems.push_back(trialName(t) + ": its " +
                              (n && g ? "notes and tags"
                               : n    ? "notes"
                                      : "tags") +
                              " were edited both in the workspace and in the lab store since the last sync; neither "
                              "side was overwritten (" +
                              side("in the workspace", here) + "; " + side("in the lab store", there) +
                              "): make them the same on both sides and sync again");
  }
  return true;
}

}  // namespace

std::string LabSyncReport::summary() const {
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f s", seconds);
  std::string s = std::to_string(total) + (total == 1 ? " finished trial: " : " finished trials: ") +
                  std::to_string(pushed) + " pushed, " + std::to_string(already) + " already in " +
                  (store_name.empty() ? std::string("the lab store") : store_name) + ", " + std::to_string(failed) +
                  " failed";
  if (annotations_pushed > 0)
    s += ", " + std::to_string(annotations_pushed) + " with notes or tags updated in the lab store";
  if (annotations_not_pushed > 0)
    s += ", " + std::to_string(annotations_not_pushed) + " with notes or tags not updated";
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
    std::optional<SyncMark> mark;
    for (const SyncMark& m : local.syncMarks(t.id))
      if (m.store_uid == store_uid) mark = m;
    // What this trial adds to the report, counted once it is dealt with (a lost connection redoes it).
    enum class Content { None, Already, Pushed, Failed } content = mark ? Content::Already : Content::None;
    // Once the copy is known to be complete (marked before, or pushed and hashed now), what fails
    // afterwards is keeping its notes and tags in step, not the trial's sync.
    bool verified = mark.has_value() && !options.recheck;
    bool annotations_pushed = false;
    for (;;) {
      try {
        if (!verified) {
          const std::optional<Verified> v = pushAndVerify(local, lab.store(), t, store_uid, report, mark);
          if (!v) {
            content = Content::Failed;
            break;
          }
          if (content != Content::Pushed) content = v->copied ? Content::Pushed : Content::Already;
          mark = v->mark;
          verified = true;
        }
        if (!keepAnnotationsInStep(local, lab.store(), t, *mark, report, annotations_pushed))
          content = Content::Failed;  // the lab store lost the copy the mark names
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
        if (verified)
          ++report.annotations_not_pushed;
        else
          content = Content::Failed;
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
    if (annotations_pushed) ++report.annotations_pushed;
    switch (content) {
      case Content::None:
        break;
      case Content::Already:
        ++report.already;
        break;
      case Content::Pushed:
        ++report.pushed;
        report.samples_pushed += t.sample_count;
        break;
      case Content::Failed:
        ++report.failed;
        break;
    }
  }
  report.seconds = secondsSince(t0);
  return report;
}

}  // namespace rrf
