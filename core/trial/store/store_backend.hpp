#pragma once
// Internal to the trial store: what a storage backend does for TrialStore. TrialStore
// (trial_store.hpp) keeps what is the same everywhere - buffering samples into batches, encoding and
// checksumming them, checking them on every read, verify's bookkeeping, the content hash - and a
// backend stores and reads rows: the SQLite workspace (sqlite_backend.cpp) or the PostgreSQL lab
// store (pg_backend.cpp). Every method may throw TrialStoreError naming the store (location()).
//
// A backend is used by one thread at a time (TrialStore's mutex); it is not real-time safe.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "trial/store/trial_store.hpp"

namespace rrf::store_detail {

// One row of sample_batches: a batch as encoded by sample_batch_codec.hpp with its CRC-32C.
struct BatchRecord {
  std::int64_t seq = 0;  // 0, 1, ... in append order
  std::uint64_t first_cycle = 0, last_cycle = 0;
  double first_t_s = 0.0, last_t_s = 0.0;  // a NaN is stored as NULL and reads back as NaN
  std::int64_t sample_count = 0;
  std::int64_t crc32c = 0;             // 0 .. 2^32 - 1
  std::span<const std::uint8_t> data;  // the BLOB; valid only during the call that hands it over
};

// A whole trial as a sync copies it from one store to another (owning its batches' bytes).
struct TrialCopy {
  TrialMeta meta;  // every field as stored, trial_uid, rig, status, ended_utc and end included
  std::vector<EngineEvent> events;
  std::vector<BatchRecord> batches;  // data points into batch_data[i]
  std::vector<std::vector<std::uint8_t>> batch_data;
};

class StoreBackend {
 public:
  virtual ~StoreBackend() = default;

  // "trial store /path/ws.rrfw" or "lab store host:5432/rrf": how messages name the store.
  virtual std::string describe() const = 0;
  // Throws TrialStoreError(kind, describe() + ": " + what).
  [[noreturn]] virtual void fail(TrialStoreError::Kind kind, std::string_view what) const = 0;

  // --- recording ---
  // Inserts the trial with status 'recording' and its tags (sorted, unique) in one transaction. Every
  // field of meta is final (TrialStore filled trial_uid, started_utc, software_version, rig).
  virtual TrialId insertTrial(const TrialMeta& meta) = 0;
  // One batch, in its own transaction.
  virtual void insertBatch(TrialId id, const BatchRecord& batch) = 0;
  // All of them in one transaction.
  virtual void insertEvents(TrialId id, std::span<const EngineEvent> events) = 0;
  // Sets status, ended_utc and the end. With only_if_recording, touches the row only while it reads
  // 'recording' (closing a store with unfinished trials). NotFound for an unknown id otherwise.
  virtual void setEnd(TrialId id, TrialStatus status, std::string_view ended_utc, const TrialEnd& end,
                      bool only_if_recording) = 0;

  // --- editing ---
  // Deletes the trial with its batches, events, tags (and sync marks) in one transaction; refuses
  // (InvalidArgument) a trial marked 'recording'; NotFound for an unknown id.
  virtual void deleteTrial(TrialId id) = 0;
  virtual void setNotes(TrialId id, std::string_view notes) = 0;  // NotFound for an unknown id
  // Every tag but `untouched` (empty: none) becomes sorted_unique_tags; `untouched` stays as it is.
  virtual void setTags(TrialId id, const std::vector<std::string>& sorted_unique_tags, std::string_view untouched) = 0;

  // --- reading ---
  virtual std::vector<TrialSummary> listTrials() const = 0;  // by id
  virtual TrialMeta meta(TrialId id) const = 0;              // NotFound for an unknown id
  // Committed samples of the trial (0 for an unknown id): to reserve before reading.
  virtual std::uint64_t sampleCount(TrialId id) const = 0;
  // Every batch of the trial in seq order; NotFound for an unknown id.
  virtual void forEachBatch(TrialId id, const std::function<void(const BatchRecord&)>& visit) const = 0;
  virtual std::vector<EngineEvent> loadEvents(TrialId id) const = 0;  // in append order; NotFound

  // --- checking ---
  // The database's own consistency findings (SQLite: PRAGMA integrity_check; none: empty).
  virtual std::vector<std::string> integrityFindings() const = 0;
  // "3 sample batches of trial 9, which does not exist", for batches whose trial row is missing.
  virtual std::vector<std::string> orphanFindings() const = 0;

  // --- sync ---
  // The store's identity, made when it was created; the same however it is reached.
  virtual std::string storeUid() const = 0;
  virtual std::optional<TrialId> findTrial(std::string_view trial_uid) const = 0;
  // Stores a whole trial in one transaction (all or nothing), keeping every field of copy.meta
  // (status, end, uid, rig, times). When a trial of that uid exists already (another process pushed
  // it first) nothing is written and its id is returned. content_sha256: the hash the sender computed,
  // kept beside the trial where the backend keeps one (the lab store), else ignored.
  virtual TrialId importTrial(const TrialCopy& copy, std::string_view content_sha256) = 0;
  // The hash recorded by importTrial ("" when none).
  virtual std::string importedContentHash(TrialId id) const = 0;
  // Local sync bookkeeping (the SQLite workspace). A lab store throws InvalidArgument for recordSync
  // and returns no marks.
  virtual void recordSync(TrialId id, const SyncMark& mark) = 0;
  virtual std::vector<SyncMark> syncMarks(TrialId id) const = 0;
};

// The backends. Both throw TrialStoreError when the store cannot be opened or is not a trial store.
std::unique_ptr<StoreBackend> openSqliteBackend(const std::filesystem::path& file, const TrialStoreOptions& options);
std::unique_ptr<StoreBackend> openPgBackend(const std::string& location, const TrialStoreOptions& options);

}  // namespace rrf::store_detail
