#include "trial/store/rig_identity.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <system_error>

#include "trial/store/unique_id.hpp"

namespace rrf {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Kind = RigIdentityError::Kind;

constexpr std::string_view kIdKey = "rig_id";
constexpr std::string_view kNameKey = "rig_name";
constexpr std::string_view kIdPrefix = "rig-";
constexpr std::size_t kIdHexDigits = 32;
// A rig file holds two short strings; anything much larger is not one, and is not read into memory.
constexpr std::size_t kMaxFileBytes = 64 * 1024;

std::string errnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

std::string quoted(const fs::path& file) { return "\"" + file.string() + "\""; }

// A value as the message shows it: JSON-quoted (control characters escaped) and cut short.
std::string shown(std::string_view value) {
  constexpr std::size_t kMaxShownBytes = 48;
  const bool cut = value.size() > kMaxShownBytes;
  return json(std::string(value.substr(0, kMaxShownBytes))).dump(-1, ' ', false, json::error_handler_t::replace) +
         (cut ? "..." : "");
}

[[noreturn]] void failMalformed(const fs::path& file, const std::string& what) {
  throw RigIdentityError(Kind::Malformed, "rig identity file " + quoted(file) + ": " + what +
                                              "; fix the file, or delete it to give this PC a new rig id");
}

// The file's bytes, or nullopt when it does not exist (nor, possibly, its folder).
std::optional<std::string> readRigFile(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) return std::nullopt;
    throw RigIdentityError(Kind::Unreadable, "rig identity file " + quoted(file) + " cannot be read: " +
                                                 errnoText(err) + "; make it readable to this user");
  }
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw RigIdentityError(Kind::Unreadable, "rig identity file " + quoted(file) + " cannot be read: " +
                                                   errnoText(err) + "; it must be a file readable to this user");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxFileBytes) {
      ::close(fd);
      failMalformed(file, "more than " + std::to_string(kMaxFileBytes) + " bytes, not a rig identity");
    }
  }
  ::close(fd);
  return text;
}

struct RigFile {
  json object;  // every key, those this build does not know included (setRigName keeps them)
  RigIdentity identity;
};

// "a number", "an array", "null", ...: how a JSON value's type reads in a message.
std::string kindOf(const json& value) {
  const std::string type = value.type_name();
  if (value.is_null()) return type;
  return (type[0] == 'a' || type[0] == 'o' ? "an " : "a ") + type;
}

const std::string& stringKey(const fs::path& file, const json& object, std::string_view key) {
  const auto it = object.find(key);
  if (it == object.end()) failMalformed(file, "key \"" + std::string(key) + "\" is missing");
  if (!it->is_string()) failMalformed(file, "key \"" + std::string(key) + "\" is " + kindOf(*it) + ", not a string");
  return it->get_ref<const std::string&>();
}

RigFile parseRigFile(const fs::path& file, const std::string& text) {
  RigFile parsed;
  try {
    parsed.object = json::parse(text);
  } catch (const json::parse_error& e) {
    failMalformed(file,
                  "not JSON (" + std::string(text.empty() ? "empty" : "error at byte " + std::to_string(e.byte)) + ")");
  }
  if (!parsed.object.is_object())
    failMalformed(file, "the top level is " + kindOf(parsed.object) +
                            ", not an object with the keys \"rig_id\" and \"rig_name\"");
  parsed.identity.id = stringKey(file, parsed.object, kIdKey);
  parsed.identity.name = stringKey(file, parsed.object, kNameKey);
  if (const std::string p = rigIdProblem(parsed.identity.id); !p.empty()) failMalformed(file, "key \"rig_id\" " + p);
  if (const std::string p = rigNameProblem(parsed.identity.name); !p.empty())
    failMalformed(file, "key \"rig_name\" " + p);
  return parsed;
}

std::string render(const json& object) { return object.dump(2) + "\n"; }

json objectOf(const RigIdentity& identity) {
  return json{{std::string(kIdKey), identity.id}, {std::string(kNameKey), identity.name}};
}

void fsyncFolder(const fs::path& folder) noexcept {
  // Makes the new directory entry durable: without it a power cut soon after a first start can leave
  // no file, and the next start would make another id. Best effort: some filesystems refuse.
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// Writes text to the file through a temporary file in its folder, so that the file is only ever seen
// whole. replace: rename over whatever is there. Otherwise the temporary file is linked to the name,
// which fails when the file exists: returns false then (another process made it first) and writes
// nothing.
bool publish(const fs::path& file, const std::string& text, bool replace, std::string_view doing) {
  const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const auto fail = [&](const std::string& what) -> RigIdentityError {
    return RigIdentityError(Kind::Unwritable,
                            "rig identity file " + quoted(file) + " cannot be " + std::string(doing) + ": " + what);
  };
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw fail("cannot create its folder " + quoted(folder) + ": " + ec.message());

  const fs::path temp = folder / ("." + file.filename().string() + ".tmp-" + randomUid(""));
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw fail("cannot create " + quoted(temp) + ": " + errnoText(errno));
  const auto abandon = [&](const std::string& what) {
    ::close(fd);
    ::unlink(temp.c_str());
    return fail(what);
  };
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw abandon("cannot write " + quoted(temp) + ": " + errnoText(errno));
    done += static_cast<std::size_t>(n);
  }
  // The bytes reach the disk before the name does, so that a power cut leaves the old file or the new
  // one, never an empty one.
  if (::fsync(fd) != 0) throw abandon("cannot write " + quoted(temp) + ": " + errnoText(errno));
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    throw fail("cannot write " + quoted(temp) + ": " + errnoText(err));
  }

  bool published = true;
  if (replace) {
    if (::rename(temp.c_str(), file.c_str()) != 0) {
      const int err = errno;
      ::unlink(temp.c_str());
      throw fail("cannot rename " + quoted(temp) + " to it: " + errnoText(err));
    }
  } else if (::link(temp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    if (err == EEXIST) {
      published = false;
    } else if (err == EPERM || err == ENOTSUP || err == EOPNOTSUPP || err == EMLINK) {
      // A filesystem without hard links: rename instead, which could replace a file another process
      // made in the instant since this one looked. Looking again narrows that to almost nothing.
      if (::access(file.c_str(), F_OK) == 0) {
        published = false;
      } else if (::rename(temp.c_str(), file.c_str()) != 0) {
        const int err2 = errno;
        ::unlink(temp.c_str());
        throw fail("cannot rename " + quoted(temp) + " to it: " + errnoText(err2));
      }
    } else {
      ::unlink(temp.c_str());
      throw fail("cannot link " + quoted(temp) + " to it: " + errnoText(err));
    }
  }
  ::unlink(temp.c_str());  // after link (or a lost race); after rename there is nothing left to remove
  if (published) fsyncFolder(folder);
  return published;
}

// The host name, as the name of a new rig until someone gives it a better one. Host names are
// printable ASCII; anything else is dropped so that the name always passes rigNameProblem.
std::string defaultRigName(std::size_t max_chars = kRigNameMaxChars) {
  char host[HOST_NAME_MAX + 1] = {};
  std::string name;
  if (::gethostname(host, sizeof host - 1) == 0)
    for (const char* p = host; *p != '\0' && name.size() < max_chars; ++p)
      if (*p >= 0x20 && *p < 0x7f) name += *p;
  return name.empty() ? std::string("Unnamed rig").substr(0, max_chars) : name;
}

// Decodes one UTF-8 sequence at s[i]; returns its code point and advances i, or returns -1 for an
// ill-formed one (overlong forms, surrogates and values past U+10FFFF included).
std::int32_t nextCodePoint(std::string_view s, std::size_t& i) {
  const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(s[k]); };
  const std::uint8_t b0 = byte(i);
  std::size_t len;
  std::int32_t cp;
  std::int32_t min;
  if (b0 < 0x80) {
    ++i;
    return b0;
  } else if ((b0 & 0xe0u) == 0xc0u) {
    len = 2, cp = b0 & 0x1f, min = 0x80;
  } else if ((b0 & 0xf0u) == 0xe0u) {
    len = 3, cp = b0 & 0x0f, min = 0x800;
  } else if ((b0 & 0xf8u) == 0xf0u) {
    len = 4, cp = b0 & 0x07, min = 0x10000;
  } else {
    return -1;
  }
  if (s.size() - i < len) return -1;
  for (std::size_t k = 1; k < len; ++k) {
    if ((byte(i + k) & 0xc0u) != 0x80u) return -1;
    cp = (cp << 6) | (byte(i + k) & 0x3f);
  }
  if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return -1;
  i += len;
  return cp;
}

}  // namespace

std::string rigNameProblem(std::string_view name) {
  if (name.empty()) return "is empty";
  std::size_t chars = 0;
  for (std::size_t i = 0; i < name.size(); ++chars) {
    const std::int32_t cp = nextCodePoint(name, i);
    if (cp < 0) return "is not valid UTF-8";
    // C0, DEL and C1: a tab, a line break or an escape sequence would garble every list and report
    // that shows the name.
    if (cp < 0x20 || (cp >= 0x7f && cp < 0xa0)) {
      char code[16];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(cp));
      return std::string("contains the control character ") + code;
    }
  }
  if (chars > kRigNameMaxChars)
    return "has " + std::to_string(chars) + " characters, more than " + std::to_string(kRigNameMaxChars);
  return "";
}

std::string rigIdProblem(std::string_view id) {
  bool ok = id.size() == kIdPrefix.size() + kIdHexDigits && id.substr(0, kIdPrefix.size()) == kIdPrefix;
  for (std::size_t i = kIdPrefix.size(); ok && i < id.size(); ++i)
    ok = (id[i] >= '0' && id[i] <= '9') || (id[i] >= 'a' && id[i] <= 'f');
  if (ok) return "";
  return "is " + shown(id) + ", not \"rig-\" followed by 32 lower-case hex digits";
}

fs::path rigIdentityFile() {
  const auto env = [](const char* name) -> std::string_view {
    const char* v = std::getenv(name);
    return v == nullptr ? std::string_view{} : std::string_view(v);
  };
  if (const std::string_view v = env("RRF_RIG_FILE"); !v.empty()) return fs::path(v);
  if (const std::string_view v = env("XDG_CONFIG_HOME"); !v.empty() && fs::path(v).is_absolute())
    return fs::path(v) / "rrf-workbench" / "rig.json";
  if (const std::string_view v = env("HOME"); !v.empty()) return fs::path(v) / ".config" / "rrf-workbench" / "rig.json";
  throw RigIdentityError(Kind::NoLocation,
                         "no place for the rig identity file: none of RRF_RIG_FILE, XDG_CONFIG_HOME (an absolute "
                         "path) and HOME is set");
}

RigIdentity loadOrCreateRigIdentity(const fs::path& file) {
  // Twice at most in practice: a lost race to create the file means another process has just made it.
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (const std::optional<std::string> text = readRigFile(file)) return parseRigFile(file, *text).identity;
    const RigIdentity made{randomUid(kIdPrefix), defaultRigName()};
    if (publish(file, render(objectOf(made)), /*replace=*/false, "created")) return made;
  }
  throw RigIdentityError(Kind::Unwritable, "rig identity file " + quoted(file) +
                                               " cannot be created: it keeps appearing and disappearing");
}

RigIdentity setRigName(const fs::path& file, std::string_view name) {
  if (const std::string p = rigNameProblem(name); !p.empty())
    throw RigIdentityError(Kind::InvalidName, "rig name " + shown(name) + " " + p);
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (const std::optional<std::string> text = readRigFile(file)) {
      RigFile parsed = parseRigFile(file, *text);
      parsed.object[std::string(kNameKey)] = std::string(name);
      publish(file, render(parsed.object), /*replace=*/true, "written");
      return RigIdentity{parsed.identity.id, std::string(name)};
    }
    const RigIdentity made{randomUid(kIdPrefix), std::string(name)};
    if (publish(file, render(objectOf(made)), /*replace=*/false, "created")) return made;
  }
  throw RigIdentityError(Kind::Unwritable, "rig identity file " + quoted(file) +
                                               " cannot be written: it keeps appearing and disappearing");
}

const RigIdentity& CachedRigIdentity::get() {
  const std::lock_guard lock(mutex_);
  if (identity_) return *identity_;
  try {
    identity_ = loadOrCreateRigIdentity(locate_());
  } catch (const RigIdentityError& e) {
    if (e.kind() != Kind::Unwritable && e.kind() != Kind::NoLocation) throw;
    // Recording under a made-up id beats refusing to record at all (the file is missing, so no trial
    // has been filed under this PC's real id yet); the name says so wherever the trial is listed.
    constexpr std::string_view kMark = " (temporary id)";
    identity_ = RigIdentity{randomUid(kIdPrefix), defaultRigName(kRigNameMaxChars - kMark.size()) + std::string(kMark)};
    problem_ = std::string(e.what()) + "; this process records its trials under the temporary rig id " + identity_->id +
               ", which no other process shares";
  }
  return *identity_;
}

std::string CachedRigIdentity::problem() const {
  const std::lock_guard lock(mutex_);
  return problem_;
}

namespace {
CachedRigIdentity& processRig() {
  static CachedRigIdentity rig([] { return rigIdentityFile(); });
  return rig;
}
}  // namespace

const RigIdentity& thisRig() { return processRig().get(); }

std::string thisRigProblem() { return processRig().problem(); }

}  // namespace rrf
