#pragma once
// TrialStore: one SQLite workspace file holding many trials - their metadata, every engine sample
// (all channels of both joints, in compact batches) and every engine event. See
// core/trial/store/README.md for the file format (tables, sample BLOB, versions, durability).
//
// Opening never harms a file that is not ours: a file that is not SQLite, an SQLite file of another
// application, or a workspace of a newer schema than this build knows is rejected with a
// TrialStoreError before anything is written to it. An older workspace is migrated in one transaction.
//
// Durability: samples are buffered and written in batches of at most one second of samples (at the
// trial's rate), each batch its own transaction (WAL, synchronous=NORMAL). A process killed at any
// moment leaves a valid workspace holding every committed batch; on the next open its trial reads
// 'incomplete'. Write failures (disk full, I/O error) throw and leave what was committed intact.
//
// Every finished trial records how it ended (TrialEnd, trial_outcome.hpp): finishTrial takes it,
// abandonTrial and the next open after a crash record 'incomplete'.
//
// Thread safety: all methods may be called from any thread (one mutex inside); none is real-time safe.
// One process at a time should record into a workspace: opening it marks every trial still
// 'recording' as 'incomplete'.
#include <chrono>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/engine_types.hpp"
#include "trial/store/trial_outcome.hpp"

namespace rrf {

class TrialStoreError : public std::runtime_error {
 public:
  enum class Kind {
    NotSqlite,         // the file is not an SQLite database (or is damaged beyond its header)
    ForeignDatabase,   // an SQLite database, but not an RRF workspace
    NewerSchema,       // a workspace written by a newer build
    Corrupt,           // SQLite reports corruption, or a stored value is malformed
    DiskFull,          // SQLITE_FULL: the disk, or the workspace's size limit
    Io,                // SQLITE_IOERR and other failures to read or write the file
    Busy,              // another connection holds the lock
    CannotOpen,        // missing directory, no permission, not a regular file
    NotFound,          // no such trial
    InvalidArgument,   // bad metadata, or the trial is not recording in this store
    Sql,               // any other SQLite error (a bug)
    PermissionDenied,  // the lab store's roles do not allow it (another operator's trial, an analyst inserting)
    Unavailable,       // the lab store's server cannot be reached, or the connection was lost
  };
  TrialStoreError(Kind kind, const std::string& message, int sqlite_code = 0)
      : std::runtime_error(message), kind_(kind), sqlite_code_(sqlite_code) {}
  Kind kind() const noexcept { return kind_; }
  int sqliteCode() const noexcept { return sqlite_code_; }  // extended result code; 0 if not SQLite's
  // The lab store's SQLSTATE ("53100", "42501", ...); empty for the SQLite workspace.
  const std::string& sqlstate() const noexcept { return sqlstate_; }
  TrialStoreError& withSqlstate(std::string state) {
    sqlstate_ = std::move(state);
    return *this;
  }

 private:
  Kind kind_;
  int sqlite_code_;
  std::string sqlstate_;
};

struct TrialId {
  std::int64_t value = 0;
  friend auto operator<=>(const TrialId&, const TrialId&) = default;
};

enum class TrialStatus { Recording, Complete, Incomplete };
std::string_view trialStatusName(TrialStatus s) noexcept;  // "recording" | "complete" | "incomplete"

// What a trial was. beginTrial() stores every field except status, ended_utc and end, which the store
// keeps; it fills started_utc (now) and software_version (this build) when they are empty.
struct TrialMeta {
  std::string started_utc;  // ISO 8601 UTC, "2025-01-31T14:05:09.123Z"
  std::string ended_utc;    // set by finishTrial; empty while recording or when the process died
  TrialStatus status = TrialStatus::Recording;
  std::string controller;   // "pid" | "adaptive" | ...
  std::string mode;         // "position" | "torque" | "hybrid"
  double rate_hz = 1000.0;  // control rate; sets the batch size (one second of samples)
  std::string profile_name;
  std::string profile_hash;      // of the profile file's bytes, as the caller computes it
  std::string twin_params_json;  // digital twin parameters, when run on the twin
  std::string drive_identity;    // drive vendor/serial/firmware, when run on the rig
  std::string software_version;
  std::string operator_name;
  std::string footwear_id;
  std::string notes;
  std::string config_json;        // the engine configuration (gains, limits, references)
  std::vector<std::string> tags;  // sorted, without duplicates, when read back
  TrialEnd end;                   // how it ended (set by finishTrial / abandonTrial / open)
  // Globally unique ("tr-" and 32 hex digits): the trial's name in every store it is synced to.
  // beginTrial makes one when empty.
  std::string trial_uid;
  // The rig PC that recorded it (rig_identity.hpp); beginTrial fills both from this PC's identity
  // when rig_id is empty.
  std::string rig_id;
  std::string rig_name;
  // The lab store's database role that pushed it (the owner its row-level security checks); empty in
  // a workspace file. Set by the lab store, never by the caller.
  std::string recorded_by;
};

// One row of the trial list: what a browser shows without loading samples.
struct TrialSummary {
  TrialId id;
  std::string started_utc;
  std::string ended_utc;
  TrialStatus status = TrialStatus::Recording;
  std::string controller;
  std::string mode;
  double rate_hz = 0.0;
  std::string profile_name;
  std::string operator_name;
  std::string footwear_id;
  std::vector<std::string> tags;
  std::uint64_t sample_count = 0;                              // committed samples (not those still buffered)
  double last_t_s = std::numeric_limits<double>::quiet_NaN();  // trial time of the last committed sample
  std::uint64_t event_count = 0;
  TrialEnd end;  // how it ended; outcome Unknown while recording
  std::string trial_uid;
  std::string rig_id;
  std::string rig_name;
  std::string recorded_by;             // lab store only
  std::vector<std::string> synced_to;  // workspace only: the lab stores it was synced to (SyncMark::store_name)
};

// A trial's copy in a lab store, as the workspace that recorded it remembers it.
struct SyncMark {
  std::string store_uid;   // the lab store's identity (TrialStore::storeUid)
  std::string store_name;  // how it was reached, without any password: "lab store host:5432/rrf"
  std::int64_t remote_id = 0;
  std::string content_sha256;  // the trial's TrialStore::contentHash, equal on both sides when synced
  std::string synced_utc;
  // The notes and tags as both sides last agreed on them (annotation_merge.hpp's notesDigest and
  // tagsDigest): what a later sync merges edits made on either side against.
  std::string notes_sha256;
  std::string tags_sha256;
};

// A sample batch that does not read back as it was written: its checksum does not match its bytes, the
// bytes are not a valid batch, or they hold another sample count than its row says. Its row's time
// range says which part of the trial is lost.
struct DamagedBatch {
  TrialId trial;
  std::int64_t seq = 0;                                         // the batch's place in the trial (0, 1, ...)
  double first_t_s = std::numeric_limits<double>::quiet_NaN();  // as its row says
  double last_t_s = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t sample_count = 0;  // as its row says
  std::string problem;             // "checksum mismatch (stored 0x..., computed 0x...)", a decode error, ...
  // "trial 3, sample batch 7 (t = 7.000-7.999 s): <problem>: the batch is damaged"
  std::string describe() const;
};

// A trial's samples read around its damaged batches: every batch that checks out, in append order
// (samples holds the trial minus the damaged batches' time ranges), and the ones left out.
struct CheckedSamples {
  std::vector<EngineSample> samples;
  std::vector<DamagedBatch> damaged;
  bool intact() const noexcept { return damaged.empty(); }
};

// What TrialStore::verify found. Every finding names its trial (and batch, with its time range).
struct WorkspaceCheck {
  std::size_t trials = 0;
  std::size_t batches = 0;
  std::vector<std::string> integrity;  // PRAGMA integrity_check's findings (none: "ok")
  std::vector<DamagedBatch> damaged;   // batches whose checksum, decoding or sample count fails
  std::vector<std::string> problems;   // missing or misnumbered batches, rows that cannot be read
  bool intact() const noexcept { return integrity.empty() && damaged.empty() && problems.empty(); }
  // "12 trials, 845 batches: all intact" or "12 trials, 845 batches: 1 damaged batch in trial 3".
  std::string summary() const;
};

struct TrialStoreOptions {
  // Samples per batch; 0: one second of samples at the trial's rate_hz. A batch is also closed when
  // it would span more than max_batch_span_s of trial time, or (checked on each append) when its first
  // sample was appended max_batch_age ago.
  std::size_t max_batch_samples = 0;
  double max_batch_span_s = 1.0;
  std::chrono::milliseconds max_batch_age{1000};
  // Upper bound of the workspace file size (PRAGMA max_page_count); 0: none. Beyond it a write fails
  // as on a full disk (TrialStoreError::Kind::DiskFull): a way to keep a disk reserve.
  std::uint64_t max_workspace_bytes = 0;
  // How long to wait for another connection's lock before failing with Kind::Busy.
  std::chrono::milliseconds busy_timeout{2000};
};

class TrialStore {
 public:
  // The workspace schema this build writes (PRAGMA user_version) and the application_id that marks
  // an RRF workspace ("RRFW").
  static constexpr int kSchemaVersion = 4;
  static constexpr std::int32_t kApplicationId = 0x52524657;

  // Opens a store by its location: a workspace file (created when missing or empty), or a PostgreSQL
  // lab store given as a postgresql:// URI or a libpq connection string ("service=rrf-lab",
  // "host=db dbname=rrf"; isLabStoreLocation). A location holding a password is refused: passwords
  // belong in libpq's password or service file. Throws TrialStoreError.
  static TrialStore open(const std::filesystem::path& location, const TrialStoreOptions& options = {});
  // A postgresql:// or postgres:// URI, or a libpq key=value connection string.
  static bool isLabStoreLocation(std::string_view location) noexcept;

  // A moved-from store may only be destroyed or assigned to.
  TrialStore(TrialStore&&) noexcept;
  TrialStore& operator=(TrialStore&&) noexcept;
  // Writes what is still buffered and marks trials not finished 'incomplete' (errors are swallowed:
  // what was committed stays).
  ~TrialStore();

  // The workspace file, or the lab store's location as given (a lab store's location holds no password).
  const std::filesystem::path& file() const noexcept;
  // "trial store /path/ws.rrfw" or "lab store host:5432/rrf": how messages name this store.
  std::string describe() const;
  bool isLabStore() const noexcept;

  // Starts a trial ('recording') and returns its id.
  TrialId beginTrial(const TrialMeta& meta);
  // Buffers the samples and writes every batch that is due, each in its own transaction. On a write
  // failure it throws and keeps the unwritten samples buffered (a later append, flush or finishTrial
  // tries again).
  void appendSamples(TrialId id, const EngineSample* samples, std::size_t n);
  // Written at once, in one transaction.
  void appendEvents(TrialId id, const EngineEvent* events, std::size_t n);
  // Writes the buffered samples now.
  void flush(TrialId id);
  // Writes the buffered samples, sets the status 'complete', ended_utc and how the trial ended (any
  // outcome but Unknown and Incomplete, which abandonTrial records; InvalidArgument otherwise).
  void finishTrial(TrialId id, const TrialEnd& end = TrialEnd{TrialOutcome::Completed, TripCause::None, {}});
  // Ends a trial that cannot go on (the recorder calls it after a failed write): drops the samples still
  // buffered, sets the status 'incomplete', the outcome 'incomplete' (with `why` as its reason) and
  // ended_utc, and ends its recording. Committed batches stay. Throws TrialStoreError when the status
  // cannot be written (the recording has ended all the same; the next open marks the trial 'incomplete').
  void abandonTrial(TrialId id, std::string_view why = {});
  // Deletes the trial with its samples, events and tags, in one transaction (all or nothing). Refuses
  // (InvalidArgument, saying so) a trial recording in this store or marked 'recording' in the file (by
  // another process); NotFound for an unknown id. Other trials and their ids are untouched.
  void deleteTrial(TrialId id);

  std::vector<TrialSummary> listTrials() const;
  TrialMeta meta(TrialId id) const;
  // Committed samples, in append order (bit for bit as appended). Every batch's checksum is verified:
  // a damaged batch throws TrialStoreError (Corrupt) naming the workspace, the trial, the batch and its
  // time range (DamagedBatch::describe).
  std::vector<EngineSample> loadSamples(TrialId id) const;
  // The same, but a damaged batch is left out and reported instead of thrown (NotFound, I/O errors
  // and SQLite's own corruption reports still throw).
  CheckedSamples loadSamplesChecked(TrialId id) const;
  // In append order, bit for bit as appended.
  std::vector<EngineEvent> loadEvents(TrialId id) const;
  void setNotes(TrialId id, std::string_view notes);
  void setTags(TrialId id, const std::vector<std::string>& tags);
  // Sets every tag but `untouched`, which the trial keeps or lacks as it did, in one transaction (the
  // value of `untouched` in `tags` is ignored): a sync updates a lab store copy's tags without touching
  // the 'golden' an analyst may be setting or clearing at the same moment.
  void setTagsExcept(TrialId id, const std::vector<std::string>& tags, std::string_view untouched);

  // --- sync (lab_sync.hpp builds on these) ---
  // The store's identity, made when it was created: the same however the store is reached.
  std::string storeUid() const;
  std::optional<TrialId> findTrial(std::string_view trial_uid) const;
  // SHA-256 (64 hex digits) of what was recorded: the metadata fixed at recording (every field but
  // notes, tags and recorded_by), every event and every sample batch's bytes, in a canonical order.
  // The same on every backend for the same trial. Verifies every batch (a damaged one throws Corrupt).
  std::string contentHash(TrialId id) const;
  // Copies a trial that is not recording from `source` into this store, all in one transaction, and
  // returns its id here. When this store holds a trial of that uid already, nothing is written and its
  // id is returned (pushing twice stores it once). A damaged batch in the source throws Corrupt and
  // writes nothing. The lab store keeps the source's content hash beside the copy.
  TrialId copyTrialFrom(const TrialStore& source, TrialId id);
  // The content hash the lab store kept when the trial was copied in ("" elsewhere).
  std::string importedContentHash(TrialId id) const;
  // The workspace's record of where its trials were synced (a lab store refuses recordSync).
  void recordSync(TrialId id, const SyncMark& mark);
  std::vector<SyncMark> syncMarks(TrialId id) const;

  // PRAGMA integrity_check: "ok", or SQLite's findings.
  std::string checkIntegrity() const;
  // Checks the whole workspace: PRAGMA integrity_check, every batch's checksum, decoding and sample
  // count, and every trial's batches numbered 0..n-1 without gaps. Reports what it finds rather than
  // throwing where it can (a row SQLite cannot read is a problem of its trial, and the check goes on).
  WorkspaceCheck verify() const;

 private:
  struct Impl;
  explicit TrialStore(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rrf
