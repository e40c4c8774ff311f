#include "trial/store/trial_store.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <set>

#include "common/version.hpp"
#include "trial/store/crc32c.hpp"
#include "trial/store/rig_identity.hpp"
#include "trial/store/sample_batch_codec.hpp"
#include "trial/store/sha256.hpp"
#include "trial/store/sqlite_db.hpp"
#include "trial/store/store_backend.hpp"
#include "trial/store/unique_id.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {

using store_detail::BatchRecord;
using store_detail::StoreBackend;
using store_detail::TrialCopy;
using Kind = TrialStoreError::Kind;
using SteadyClock = std::chrono::steady_clock;

std::string_view trialStatusName(TrialStatus s) noexcept {
  switch (s) {
    case TrialStatus::Recording:
      return "recording";
    case TrialStatus::Complete:
      return "complete";
    case TrialStatus::Incomplete:
      return "incomplete";
  }
  return "incomplete";
}

namespace {

std::string trialName(TrialId id) { return "trial " + std::to_string(id.value); }

// Sorted, without duplicates (the order tags read back in).
std::vector<std::string> normalisedTags(const std::vector<std::string>& tags) {
  std::vector<std::string> t = tags;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

std::uint64_t asUint(std::int64_t v) noexcept { return static_cast<std::uint64_t>(v); }

std::string hex32(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%08llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string seconds(double t) {
  if (!std::isfinite(t)) return "?";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", t);
  return buf;
}

// A time column and a sample's time agree: equal, or both unknown (a NaN is stored as NULL).
bool sameTime(double column, double sample) noexcept {
  return column == sample || (std::isnan(column) && std::isnan(sample));
}

using BatchRow = store_detail::BatchRecord;

DamagedBatch damagedBatch(TrialId id, const BatchRow& row, std::string problem) {
  return DamagedBatch{id,
                      row.seq,
                      row.first_t_s,
                      row.last_t_s,
                      asUint(std::max<std::int64_t>(0, row.sample_count)),
                      std::move(problem)};
}

// Appends the batch's samples to out when it reads back as written: its checksum first (it covers
// every byte, so a flipped bit in a double is caught, which the decoder's checks of the codes cannot
// see), then the format, then the row's sample count and range against the samples. Returns what is
// wrong otherwise (out is then left as it was).
std::optional<std::string> checkBatch(const BatchRow& row, std::vector<EngineSample>& out) {
  const std::uint32_t computed = crc32c(row.data);
  if (row.crc32c != static_cast<std::int64_t>(computed))
    return "checksum mismatch (stored " + hex32(asUint(row.crc32c)) + ", computed " + hex32(computed) + ")";
  const std::size_t before = out.size();
  if (auto err = decodeSampleBatch(row.data, out)) return err;
  const std::size_t n = out.size() - before;
  const auto wrong = [&](std::string why) {
    out.resize(before);
    return std::optional<std::string>(std::move(why));
  };
  if (row.sample_count < 0 || n != asUint(row.sample_count))
    return wrong("it holds " + std::to_string(n) + " samples, its row says " + std::to_string(row.sample_count));
  if (n > 0) {
    const EngineSample& a = out[before];
    const EngineSample& b = out.back();
    if (a.cycle != row.first_cycle || b.cycle != row.last_cycle || !sameTime(row.first_t_s, a.t_s) ||
        !sameTime(row.last_t_s, b.t_s))
      return wrong("its samples span cycles " + std::to_string(a.cycle) + "-" + std::to_string(b.cycle) +
                   " (t = " + seconds(a.t_s) + "-" + seconds(b.t_s) + " s), its row says cycles " +
                   std::to_string(row.first_cycle) + "-" + std::to_string(row.last_cycle));
  }
  return std::nullopt;
}

// "3", "3 and 5", "3, 5 and 8".
std::string joinIds(const std::set<std::int64_t>& ids) {
  std::string s;
  std::size_t i = 0;
  for (const std::int64_t id : ids) {
    s += (i == 0 ? "" : i + 1 == ids.size() ? " and " : ", ") + std::to_string(id);
    ++i;
  }
  return s;
}

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The canonical bytes behind TrialStore::contentHash (README.md, "Content hash"): every value as a
// little-endian 64-bit word, every text as its length then its bytes, in a fixed order, so that the
// hash depends on the values only, never on how a backend stores them.
class ContentHasher {
 public:
  ContentHasher() { text("rrf-trial-content-1"); }
  void word(std::uint64_t v) {
    std::uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    sha_.update(std::span<const std::uint8_t>(b, 8));
  }
  void real(double v) { word(std::bit_cast<std::uint64_t>(v)); }
  // A time column: a NaN is kept as NULL by one backend and as a NaN by another; any NaN hashes alike.
  void time(double v) { real(std::isnan(v) ? std::numeric_limits<double>::quiet_NaN() : v); }
  void text(std::string_view s) {
    word(s.size());
    sha_.update(s);
  }
  void bytes(std::span<const std::uint8_t> b) {
    word(b.size());
    sha_.update(b);
  }
  void meta(const TrialMeta& m) {
    for (const std::string* s : {&m.trial_uid, &m.started_utc, &m.ended_utc}) text(*s);
    text(trialStatusName(m.status));
    text(m.controller);
    text(m.mode);
    real(m.rate_hz);
    for (const std::string* s : {&m.profile_name, &m.profile_hash, &m.twin_params_json, &m.drive_identity,
                                 &m.software_version, &m.operator_name, &m.footwear_id, &m.config_json})
      text(*s);
    text(trialOutcomeName(m.end.outcome));
    word(static_cast<std::uint64_t>(m.end.trip_cause));
    text(m.end.reason);
    text(m.rig_id);
    text(m.rig_name);
  }
  void events(const std::vector<EngineEvent>& events) {
    word(events.size());
    for (const EngineEvent& e : events) {
      word(e.cycle);
      real(e.t_s);
      word(static_cast<std::uint64_t>(e.kind));
      word(static_cast<std::uint64_t>(e.joint));
      word(e.a);
      real(e.value);
      word(static_cast<std::uint64_t>(e.trip.cause));
      word(e.trip.cycle);
      real(e.trip.t_s);
      word(static_cast<std::uint64_t>(e.trip.joint));
      real(e.trip.value);
      real(e.trip.limit);
    }
  }
  void batch(const BatchRecord& b) {
    word(asUint(b.seq));
    word(b.first_cycle);
    word(b.last_cycle);
    time(b.first_t_s);
    time(b.last_t_s);
    word(asUint(b.sample_count));
    word(asUint(b.crc32c));
    bytes(b.data);
  }
  std::string finish() { return toHex(sha_.finish()); }

 private:
  Sha256 sha_;
};

}  // namespace

std::string DamagedBatch::describe() const {
  return trialName(trial) + ", sample batch " + std::to_string(seq) + " (t = " + seconds(first_t_s) + "-" +
         seconds(last_t_s) + " s): " + problem + ": the batch is damaged";
}

std::string WorkspaceCheck::summary() const {
  std::string s = counted(trials, "trial", "trials") + ", " + counted(batches, "batch", "batches") + ": ";
  if (intact()) return s + "all intact";
  std::vector<std::string> parts;
  if (!damaged.empty()) {
    std::set<std::int64_t> ids;
    for (const DamagedBatch& d : damaged) ids.insert(d.trial.value);
    parts.push_back(counted(damaged.size(), "damaged batch", "damaged batches") + " in " +
                    (ids.size() == 1 ? "trial " : "trials ") + joinIds(ids));
  }
  if (!problems.empty()) parts.push_back(counted(problems.size(), "other problem", "other problems"));
  if (!integrity.empty()) parts.push_back("integrity_check: " + counted(integrity.size(), "finding", "findings"));
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : "; ") + parts[i];
  return s;
}

struct TrialStore::Impl {
  struct Recording {
    std::vector<EngineSample> buffer;  // appended, not yet written
    std::size_t max_batch = 1000;
    std::int64_t next_seq = 0;
    SteadyClock::time_point first_buffered_at{};
  };

  std::filesystem::path location;
  bool lab = false;
  TrialStoreOptions options;
  std::unique_ptr<StoreBackend> backend;
  std::map<std::int64_t, Recording> recordings;
  std::vector<std::uint8_t> scratch;
  mutable std::mutex mutex;

  ~Impl() {
    if (!backend) return;
    for (auto& [id, rec] : recordings) {
      try {
        pump(TrialId{id}, rec, true);
      } catch (...) {  // what was committed stays; the rest is lost, as after a crash
      }
      try {
        backend->setEnd(
            TrialId{id}, TrialStatus::Incomplete, store_detail::utcNow(),
            TrialEnd{TrialOutcome::Incomplete, TripCause::None, "the workspace was closed while the trial recorded"},
            true);
      } catch (...) {  // the next open marks it
      }
    }
  }

  [[noreturn]] void fail(Kind kind, std::string_view what) const {
    backend->fail(kind, what);
    throw TrialStoreError(kind, std::string(what));  // not reached: the backend's fail throws
  }

  // A trial's committed samples into out. A damaged batch is added to damaged and skipped, or with
  // damaged null thrown (Corrupt, naming the store, trial, batch and time range).
  void readSamples(TrialId id, std::vector<EngineSample>& out, std::vector<DamagedBatch>* damaged) const {
    out.reserve(out.size() + backend->sampleCount(id));
    backend->forEachBatch(id, [&](const BatchRecord& row) {
      if (auto problem = checkBatch(row, out)) {
        DamagedBatch d = damagedBatch(id, row, std::move(*problem));
        if (damaged == nullptr) fail(Kind::Corrupt, d.describe());
        damaged->push_back(std::move(d));
      }
    });
  }

  Recording& recording(TrialId id) {
    const auto it = recordings.find(id.value);
    if (it == recordings.end())
      fail(Kind::InvalidArgument, trialName(id) + " is not recording in this store (finished, incomplete or unknown)");
    return it->second;
  }

  void writeBatch(TrialId id, Recording& rec, const EngineSample* s, std::size_t n) {
    try {
      encodeSampleBatch({s, n}, scratch);
      backend->insertBatch(
          id, BatchRecord{rec.next_seq, s[0].cycle, s[n - 1].cycle, s[0].t_s, s[n - 1].t_s,
                          static_cast<std::int64_t>(n), static_cast<std::int64_t>(crc32c(scratch)), scratch});
      ++rec.next_seq;
    } catch (const TrialStoreError& e) {
      if (e.kind() != Kind::DiskFull && e.kind() != Kind::Io && e.kind() != Kind::Unavailable) throw;
      TrialStoreError again(e.kind(),
                            std::string(e.what()) + "; the batch's " + std::to_string(n) +
                                " samples stay buffered, the batches written before are kept",
                            e.sqliteCode());
      again.withSqlstate(e.sqlstate());
      throw again;
    }
  }

  // Writes every batch that is due: full ones (max_batch samples, or max_batch_span_s of trial time),
  // and with all also the last, partial one. What is written leaves the buffer, even on a failure.
  void pump(TrialId id, Recording& rec, bool all) {
    auto& b = rec.buffer;
    std::size_t head = 0;
    const auto drop_written = [&] {
      if (head == 0) return;
      b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(head));
      rec.first_buffered_at = SteadyClock::now();  // the rest was appended in this call at the latest
    };
    try {
      while (head < b.size()) {
        std::size_t k = std::min(b.size() - head, rec.max_batch);
        bool full = k == rec.max_batch;
        for (std::size_t j = head + 1; j < head + k; ++j) {
          if (b[j].t_s - b[head].t_s >= options.max_batch_span_s) {
            k = j - head;
            full = true;
            break;
          }
        }
        if (!full && !all) break;
        writeBatch(id, rec, b.data() + head, k);
        head += k;
      }
    } catch (...) {
      drop_written();
      throw;
    }
    drop_written();
  }

  // The content hash of a trial as this store holds it; every batch is checked (Corrupt when damaged).
  std::string contentHash(TrialId id) const {
    const TrialMeta m = backend->meta(id);
    ContentHasher h;
    h.meta(m);
    h.events(backend->loadEvents(id));
    std::vector<EngineSample> scratch_samples;
    std::uint64_t n = 0;
    backend->forEachBatch(id, [&](const BatchRecord& row) {
      scratch_samples.clear();
      if (auto problem = checkBatch(row, scratch_samples))
        fail(Kind::Corrupt, damagedBatch(id, row, *problem).describe());
      ++n;
      h.batch(row);
    });
    h.word(n);
    return h.finish();
  }
};

TrialStore::TrialStore(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
TrialStore::TrialStore(TrialStore&&) noexcept = default;
TrialStore& TrialStore::operator=(TrialStore&&) noexcept = default;
TrialStore::~TrialStore() = default;

const std::filesystem::path& TrialStore::file() const noexcept { return impl_->location; }
std::string TrialStore::describe() const { return impl_->backend->describe(); }
bool TrialStore::isLabStore() const noexcept { return impl_->lab; }

bool TrialStore::isLabStoreLocation(std::string_view s) noexcept {
  if (s.starts_with("postgresql://") || s.starts_with("postgres://")) return true;
  // A libpq key=value string starts with one of its keywords (a file name hardly does).
  for (const std::string_view key :
       {"host", "hostaddr", "port", "dbname", "user", "service", "sslmode", "connect_timeout", "options",
        "application_name", "passfile", "sslrootcert", "target_session_attrs"}) {
    if (s.size() > key.size() && s.starts_with(key)) {
      std::size_t i = key.size();
      while (i < s.size() && s[i] == ' ') ++i;
      if (i < s.size() && s[i] == '=') return true;
    }
  }
  return false;
}

TrialStore TrialStore::open(const std::filesystem::path& location, const TrialStoreOptions& options) {
  const std::string name = location.string();
  if (!(options.max_batch_span_s > 0.0) || !std::isfinite(options.max_batch_span_s))
    throw TrialStoreError(Kind::InvalidArgument, "trial store " + name + ": max_batch_span_s must be > 0");
  auto impl = std::make_unique<Impl>();
  impl->location = location;
  impl->options = options;
  impl->lab = isLabStoreLocation(name);
  impl->backend =
      impl->lab ? store_detail::openPgBackend(name, options) : store_detail::openSqliteBackend(location, options);
  return TrialStore(std::move(impl));
}

TrialId TrialStore::beginTrial(const TrialMeta& meta) {
  std::lock_guard lock(impl_->mutex);
  if (!(meta.rate_hz > 0.0) || !std::isfinite(meta.rate_hz))
    impl_->fail(Kind::InvalidArgument, "beginning a trial: rate_hz must be a positive number");
  TrialMeta m = meta;
  m.status = TrialStatus::Recording;
  m.ended_utc.clear();
  m.end = TrialEnd{};
  m.recorded_by.clear();
  if (m.started_utc.empty()) m.started_utc = store_detail::utcNow();
  if (m.software_version.empty()) m.software_version = std::string(kVersion);
  if (m.trial_uid.empty()) m.trial_uid = randomUid("tr-");
  if (m.rig_id.empty()) {
    try {
      const RigIdentity& rig = thisRig();
      m.rig_id = rig.id;
      m.rig_name = rig.name;
    } catch (const RigIdentityError& e) {
      impl_->fail(Kind::InvalidArgument, std::string("beginning a trial: this PC's rig identity: ") + e.what());
    }
  }
  m.tags = normalisedTags(m.tags);
  const TrialId id = impl_->backend->insertTrial(m);

  Impl::Recording rec;
  const double per_batch = std::floor(m.rate_hz * impl_->options.max_batch_span_s + 1e-9);
  rec.max_batch = impl_->options.max_batch_samples > 0
                      ? impl_->options.max_batch_samples
                      : static_cast<std::size_t>(std::clamp(per_batch, 1.0, 1048576.0));
  impl_->recordings.emplace(id.value, std::move(rec));
  return id;
}

void TrialStore::appendSamples(TrialId id, const EngineSample* samples, std::size_t n) {
  std::lock_guard lock(impl_->mutex);
  Impl::Recording& rec = impl_->recording(id);
  if (n == 0) return;
  if (samples == nullptr) impl_->fail(Kind::InvalidArgument, "appending samples: null pointer");
  const auto now = SteadyClock::now();
  const bool aged = !rec.buffer.empty() && now - rec.first_buffered_at >= impl_->options.max_batch_age;
  if (rec.buffer.empty()) rec.first_buffered_at = now;
  rec.buffer.insert(rec.buffer.end(), samples, samples + n);
  impl_->pump(id, rec, aged);
}

void TrialStore::appendEvents(TrialId id, const EngineEvent* events, std::size_t n) {
  std::lock_guard lock(impl_->mutex);
  impl_->recording(id);
  if (n == 0) return;
  if (events == nullptr) impl_->fail(Kind::InvalidArgument, "appending events: null pointer");
  impl_->backend->insertEvents(id, std::span<const EngineEvent>(events, n));
}

void TrialStore::flush(TrialId id) {
  std::lock_guard lock(impl_->mutex);
  impl_->pump(id, impl_->recording(id), true);
}

void TrialStore::finishTrial(TrialId id, const TrialEnd& end) {
  std::lock_guard lock(impl_->mutex);
  Impl::Recording& rec = impl_->recording(id);
  if (end.outcome == TrialOutcome::Unknown || end.outcome == TrialOutcome::Incomplete)
    impl_->fail(Kind::InvalidArgument, "finishing " + trialName(id) +
                                           ": a finished trial needs an outcome (completed, stopped, e-stop, "
                                           "trip or quit; abandonTrial records 'incomplete')");
  impl_->pump(id, rec, true);
  impl_->backend->setEnd(id, TrialStatus::Complete, store_detail::utcNow(), end, false);
  impl_->recordings.erase(id.value);
}

void TrialStore::abandonTrial(TrialId id, std::string_view why) {
  std::lock_guard lock(impl_->mutex);
  impl_->recording(id);
  impl_->recordings.erase(id.value);  // first: the recording ends even when the update below fails
  impl_->backend->setEnd(id, TrialStatus::Incomplete, store_detail::utcNow(),
                         TrialEnd{TrialOutcome::Incomplete, TripCause::None, std::string(why)}, false);
}

void TrialStore::deleteTrial(TrialId id) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->recordings.count(id.value) != 0)
    impl_->fail(Kind::InvalidArgument, "cannot delete " + trialName(id) + ": it is being recorded");
  impl_->backend->deleteTrial(id);
}

std::vector<TrialSummary> TrialStore::listTrials() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->listTrials();
}

TrialMeta TrialStore::meta(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->meta(id);
}

std::vector<EngineSample> TrialStore::loadSamples(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<EngineSample> out;
  impl_->readSamples(id, out, nullptr);
  return out;
}

CheckedSamples TrialStore::loadSamplesChecked(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  CheckedSamples c;
  impl_->readSamples(id, c.samples, &c.damaged);
  return c;
}

std::vector<EngineEvent> TrialStore::loadEvents(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->loadEvents(id);
}

void TrialStore::setNotes(TrialId id, std::string_view notes) {
  std::lock_guard lock(impl_->mutex);
  impl_->backend->setNotes(id, notes);
}

void TrialStore::setTags(TrialId id, const std::vector<std::string>& tags) {
  std::lock_guard lock(impl_->mutex);
  impl_->backend->setTags(id, normalisedTags(tags), {});
}

void TrialStore::setTagsExcept(TrialId id, const std::vector<std::string>& tags, std::string_view untouched) {
  if (untouched.empty()) throw TrialStoreError(TrialStoreError::Kind::InvalidArgument, "setTagsExcept: no tag named");
  std::lock_guard lock(impl_->mutex);
  impl_->backend->setTags(id, normalisedTags(tags), untouched);
}

std::string TrialStore::storeUid() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->storeUid();
}

std::optional<TrialId> TrialStore::findTrial(std::string_view trial_uid) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->findTrial(trial_uid);
}

std::string TrialStore::contentHash(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->contentHash(id);
}

TrialId TrialStore::copyTrialFrom(const TrialStore& source, TrialId id) {
  if (&source == this) impl_->fail(Kind::InvalidArgument, "copying " + trialName(id) + " onto its own store");
  TrialCopy copy;
  std::string hash;
  {
    std::lock_guard lock(source.impl_->mutex);
    const Impl& src = *source.impl_;
    copy.meta = src.backend->meta(id);
    if (copy.meta.status == TrialStatus::Recording)
      src.fail(Kind::InvalidArgument, "cannot copy " + trialName(id) + ": it is still recording");
    copy.events = src.backend->loadEvents(id);
    ContentHasher h;
    h.meta(copy.meta);
    h.events(copy.events);
    std::vector<EngineSample> scratch;
    src.backend->forEachBatch(id, [&](const BatchRecord& row) {
      scratch.clear();
      if (auto problem = checkBatch(row, scratch))
        src.fail(Kind::Corrupt, damagedBatch(id, row, *problem).describe() + ": the trial is not copied");
      h.batch(row);
      copy.batch_data.emplace_back(row.data.begin(), row.data.end());
      copy.batches.push_back(row);
    });
    h.word(copy.batches.size());
    hash = h.finish();
  }
  for (std::size_t i = 0; i < copy.batches.size(); ++i) copy.batches[i].data = copy.batch_data[i];
  // A workspace's golden trial is its own baseline; in the lab store analysts choose the baseline (an
  // operator may not set 'golden' there). Tags are not part of the content hash.
  if (impl_->lab) std::erase(copy.meta.tags, std::string(kGoldenTag));
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->importTrial(copy, hash);
}

std::string TrialStore::importedContentHash(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->importedContentHash(id);
}

void TrialStore::recordSync(TrialId id, const SyncMark& mark) {
  std::lock_guard lock(impl_->mutex);
  impl_->backend->recordSync(id, mark);
}

std::vector<SyncMark> TrialStore::syncMarks(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->backend->syncMarks(id);
}

WorkspaceCheck TrialStore::verify() const {
  std::lock_guard lock(impl_->mutex);
  const StoreBackend& db = *impl_->backend;
  WorkspaceCheck c;
  c.integrity = db.integrityFindings();
  std::vector<TrialId> ids;
  try {
    for (const TrialSummary& t : db.listTrials()) ids.push_back(t.id);
    for (std::string& p : db.orphanFindings()) c.problems.push_back(std::move(p));
  } catch (const TrialStoreError& e) {
    c.problems.push_back(std::string("the trial list cannot be read: ") + e.what());
  }
  c.trials = ids.size();
  std::vector<EngineSample> scratch;
  for (const TrialId id : ids) {
    std::int64_t expected = 0;
    double previous_last_t_s = std::numeric_limits<double>::quiet_NaN();
    bool batches_intact = true;
    try {
      db.forEachBatch(id, [&](const BatchRow& row) {
        ++c.batches;
        if (row.seq != expected) {
          const std::string after =
              expected == 0 ? std::string("at the start") : "after t = " + seconds(previous_last_t_s) + " s";
          c.problems.push_back(trialName(id) + ": " +
                               (row.seq > expected ? (row.seq == expected + 1
                                                          ? "sample batch " + std::to_string(expected) + " is missing"
                                                          : "sample batches " + std::to_string(expected) + "-" +
                                                                std::to_string(row.seq - 1) + " are missing")
                                                   : "sample batch " + std::to_string(row.seq) + " is out of order") +
                               " (" + after + ", before batch " + std::to_string(row.seq) +
                               " at t = " + seconds(row.first_t_s) + " s)");
          batches_intact = false;
        }
        expected = row.seq + 1;
        previous_last_t_s = row.last_t_s;
        scratch.clear();
        if (auto problem = checkBatch(row, scratch)) {
          c.damaged.push_back(damagedBatch(id, row, std::move(*problem)));
          batches_intact = false;
        }
      });
      // A lab store keeps the hash its sender computed: the copy must still hash to it.
      const std::string pushed = db.importedContentHash(id);
      if (batches_intact && !pushed.empty()) {
        const std::string now = impl_->contentHash(id);
        if (now != pushed)
          c.problems.push_back(trialName(id) + ": its content hash is " + now + ", not the " + pushed +
                               " its rig computed when it pushed it: the copy was changed after the push");
      }
    } catch (const TrialStoreError& e) {
      c.problems.push_back(trialName(id) + ": its sample batches cannot be read: " + e.what());
    }
  }
  return c;
}

std::string TrialStore::checkIntegrity() const {
  std::lock_guard lock(impl_->mutex);
  const std::vector<std::string> findings = impl_->backend->integrityFindings();
  if (findings.empty()) return "ok";
  std::string out;
  for (const std::string& f : findings) out += (out.empty() ? "" : "\n") + f;
  return out;
}

}  // namespace rrf
