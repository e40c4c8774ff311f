#pragma once
// Pushing a rig's finished trials from its workspace file to the lab store (a PostgreSQL TrialStore).
//
// The rig always records into its local workspace; a sync copies what is finished. Each trial goes in
// one transaction of the lab store (TrialStore::copyTrialFrom), named by its globally unique
// trial_uid, so that pushing twice stores it once and a push cut off midway (a dropped connection, a
// killed process, a server crash) leaves nothing behind and is redone by the next sync. After a push
// both sides hash the trial (TrialStore::contentHash: the lab store's from its own rows) and only
// equal hashes mark it synced in the workspace (TrialStore::recordSync); the next sync does not push
// or hash it again (unless asked to recheck).
//
// Notes and tags of trials already synced are kept in step afterwards (annotation_merge.hpp): every
// sync reads each synced trial's row in the lab store; an edit made in the workspace since the last
// sync is pushed, one made in the lab store is left there, and an edit on both sides is reported as a
// conflict with neither overwritten. A synced copy the lab store no longer holds is reported as failed.
//
// A lost connection is retried: the sync reconnects every retry_every until retry_for has passed,
// then goes on with the trial it was pushing. A full lab disk, a refused push or a damaged local batch
// stop that trial (disk and refused push: the whole sync) with a message naming it; a refused update of
// notes or tags stops only that update. The workspace is only read, apart from the sync marks of
// trials whose copies were verified.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trial/store/trial_store.hpp"

namespace rrf {

struct LabSyncOptions {
  std::chrono::milliseconds retry_for{std::chrono::seconds(120)};  // 0: give up at the first lost connection
  std::chrono::milliseconds retry_every{std::chrono::milliseconds(500)};
  // Also hash the trials marked synced on both sides again (and push any the lab store lost).
  bool recheck = false;
  TrialStoreOptions lab_options;
};

struct LabSyncProgress {
  std::size_t done = 0;   // trials dealt with so far
  std::size_t total = 0;  // finished trials in the workspace
  TrialId trial;          // the one now being dealt with
  std::string text;       // "pushing trial 12 (tr-...)", "lab store unreachable: retrying (3 s of 120 s)"
};

struct LabSyncReport {
  std::string store_name;           // the lab store as TrialStore::describe names it (no password)
  std::size_t total = 0;            // finished trials in the workspace
  std::size_t pushed = 0;           // copied by this sync, hashes equal on both sides
  std::size_t already = 0;          // marked synced before, or already in the lab store (then verified)
  std::size_t still_recording = 0;  // not pushed: still recording
  std::size_t failed = 0;           // not synced (problems says why)
  std::size_t reconnects = 0;
  std::uint64_t samples_pushed = 0;  // engine samples of the trials pushed
  // Trials synced before whose notes or tags were edited in the workspace since: updated in the lab
  // store by this sync.
  std::size_t annotations_pushed = 0;
  // ... not updated: edited on both sides since the last sync, or the lab store refused the update
  // (problems says which and why).
  std::size_t annotations_not_pushed = 0;
  double seconds = 0.0;
  bool stopped = false;  // cancelled by the caller, or a failure that stops every trial
  std::vector<std::string> problems;
  bool ok() const noexcept { return failed == 0 && annotations_not_pushed == 0 && !stopped; }
  // "12 finished trials: 10 pushed, 2 already in lab store u@h:5432/rrf, 0 failed, 1 with notes or
  // tags updated (3.2 s)".
  std::string summary() const;
};

// progress is called before every trial and while retrying; returning false stops the sync after the
// trial in hand. Throws TrialStoreError when the lab store cannot be opened at all (after retrying a
// lost connection for retry_for).
LabSyncReport syncToLabStore(TrialStore& local, const std::string& lab_location, const LabSyncOptions& options = {},
                             const std::function<bool(const LabSyncProgress&)>& progress = {});

}  // namespace rrf
