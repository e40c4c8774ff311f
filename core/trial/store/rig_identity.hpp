#pragma once
// Which rig PC recorded a trial. Every PC that records trials has one identity, made the first time
// it is needed and kept in a small JSON file: {"rig_id": "rig-<32 hex digits>", "rig_name": "Rig A
// (Lab 2)"}. The id is what stores compare (it never changes, and no two PCs share one, so trials of
// different rigs stay apart in a lab store even when their names clash); the name is for people and may
// be changed at any time (setRigName). Every trial records both (TrialMeta::rig_id, rig_name).
//
// A file that exists but is not a valid identity is never repaired or replaced: guessing would file
// the trials of this PC under another rig. The operator fixes or deletes it, as the error says.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace rrf {

struct RigIdentity {
  std::string id;    // "rig-" and 32 lower-case hex digits
  std::string name;  // 1..kRigNameMaxChars characters of UTF-8, no control characters
};

inline constexpr std::size_t kRigNameMaxChars = 64;  // Unicode code points, not bytes

class RigIdentityError : public std::runtime_error {
 public:
  enum class Kind {
    Malformed,    // the file exists but is not a valid identity (not JSON, a key missing or wrong)
    Unreadable,   // the file exists but cannot be read (its permissions, a folder of that name, ...)
    Unwritable,   // the file or its folder cannot be created or replaced (a read-only home, ...)
    NoLocation,   // rigIdentityFile(): none of RRF_RIG_FILE, XDG_CONFIG_HOME, HOME is set
    InvalidName,  // setRigName: the name given breaks the rules above
  };
  RigIdentityError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

// "" when the name may be a rig's name, else what is wrong with it ("is empty", "has 70 characters,
// more than 64", "contains the control character U+0009", "is not valid UTF-8").
std::string rigNameProblem(std::string_view name);
// "" when the id has the form "rig-" + 32 lower-case hex digits, else what is wrong with it.
std::string rigIdProblem(std::string_view id);

// Where this PC's identity lives: $RRF_RIG_FILE when set (a test, or a PC whose identity is kept
// elsewhere), else $XDG_CONFIG_HOME/rrf-workbench/rig.json, else $HOME/.config/rrf-workbench/rig.json.
// Empty variables count as unset, and so does a relative XDG_CONFIG_HOME (the XDG base directory
// specification says to ignore it). Throws RigIdentityError NoLocation when none applies.
std::filesystem::path rigIdentityFile();

// The identity in the file. When the file is missing it is created (its folders too) with a new id and
// the host name as the name, written to a temporary file beside it and then linked into place, so that
// nobody ever reads half a file and two processes starting at once agree on one id (the second one
// reads the first one's file). Throws RigIdentityError: Malformed or Unreadable naming the file, the key
// and what is wrong (the file is left as it is), Unwritable when it cannot be created.
RigIdentity loadOrCreateRigIdentity(const std::filesystem::path& file);

// Renames the rig: the file keeps its id (and any other keys) and gets the name, replaced atomically
// (temporary file + rename). A missing file is created with a new id. Throws RigIdentityError:
// InvalidName (nothing written), Malformed or Unreadable as loadOrCreateRigIdentity (nothing written),
// Unwritable. Returns the identity now in the file.
RigIdentity setRigName(const std::filesystem::path& file, std::string_view name);

// An identity loaded on first use and then kept: what thisRig() is, for any file (the tests use their
// own). When the file cannot be created (no location, a read-only home), it makes up an identity in
// memory, used for the life of the object, and problem() says why: the trials still record which
// process made them, but that id is shared with no other process. A malformed or unreadable file makes
// every get() throw, and every get() reads the file again, so that once the operator has fixed it the
// next trial can start without a restart. Thread-safe.
class CachedRigIdentity {
 public:
  // locate: where the file is; called under the lock until an identity is kept, may throw
  // RigIdentityError (NoLocation, which gives an in-memory identity).
  explicit CachedRigIdentity(std::function<std::filesystem::path()> locate) : locate_(std::move(locate)) {}
  CachedRigIdentity(const CachedRigIdentity&) = delete;
  CachedRigIdentity& operator=(const CachedRigIdentity&) = delete;

  // The identity; the reference stays valid, and the same, for the object's life.
  const RigIdentity& get();
  // "" while the identity is the file's (or none is kept yet), else why it is an in-memory one.
  std::string problem() const;

 private:
  mutable std::mutex mutex_;
  std::function<std::filesystem::path()> locate_;
  std::optional<RigIdentity> identity_;
  std::string problem_;
};

// This process's identity, from rigIdentityFile(), as a CachedRigIdentity: loaded once, then the same
// for the process (a setRigName made later shows in the next process). Throws RigIdentityError while
// the file is malformed or unreadable, so that no trial starts under an unknown rig.
const RigIdentity& thisRig();
// "" when thisRig() is the file's identity, else why it is an in-memory one (the file could not be
// created).
std::string thisRigProblem();

}  // namespace rrf
