#include "trial/store/rig_identity.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "store_test_support.hpp"

namespace rrf {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using Kind = RigIdentityError::Kind;

constexpr const char* kGoodId = "rig-0123456789abcdef0123456789abcdef";

std::string readAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeAll(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

// The entries of a folder, to show no temporary file is left behind.
std::vector<std::string> entries(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
  return names;
}

// Sets or unsets an environment variable for one test and puts back what was there.
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~EnvVar() {
    if (old_)
      ::setenv(name_.c_str(), old_->c_str(), 1);
    else
      ::unsetenv(name_.c_str());
  }
  EnvVar(const EnvVar&) = delete;
  EnvVar& operator=(const EnvVar&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

TEST(RigIdentity, CreatedOnceWithFoldersAndStableAcrossLoads) {
  TempDir dir;
  const fs::path file = dir.path() / "config" / "rrf-workbench" / "rig.json";
  const RigIdentity first = loadOrCreateRigIdentity(file);
  EXPECT_EQ(rigIdProblem(first.id), "") << first.id;
  EXPECT_EQ(rigNameProblem(first.name), "") << first.name;
  ASSERT_TRUE(fs::is_regular_file(file));
  const std::string bytes = readAll(file);
  EXPECT_NE(bytes.find("\"rig_id\": \"" + first.id + "\""), std::string::npos) << bytes;
  EXPECT_EQ(entries(file.parent_path()), std::vector<std::string>{"rig.json"});

  for (int i = 0; i < 3; ++i) {
    const RigIdentity again = loadOrCreateRigIdentity(file);
    EXPECT_EQ(again.id, first.id);
    EXPECT_EQ(again.name, first.name);
  }
  EXPECT_EQ(readAll(file), bytes);  // loading does not rewrite it
}

TEST(RigIdentity, ProcessesStartingAtOnceAgreeOnOneId) {
  TempDir dir;
  const fs::path file = dir / "rig.json";
  std::vector<std::string> ids(8);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < ids.size(); ++t)
    threads.emplace_back([&, t] { ids[t] = loadOrCreateRigIdentity(file).id; });
  for (std::thread& t : threads) t.join();
  for (const std::string& id : ids) EXPECT_EQ(id, ids[0]);
  EXPECT_EQ(loadOrCreateRigIdentity(file).id, ids[0]);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"rig.json"});
}

TEST(RigIdentity, SetRigNameKeepsTheIdAndOtherKeys) {
  TempDir dir;
  const fs::path file = dir / "rig.json";
  writeAll(file, std::string(R"({"rig_id": ")") + kGoodId + R"(", "rig_name": "old", "site": "Lab 2"})");
  const RigIdentity renamed = setRigName(file, "Rig A (Lab 2)");
  EXPECT_EQ(renamed.id, kGoodId);
  EXPECT_EQ(renamed.name, "Rig A (Lab 2)");
  const RigIdentity loaded = loadOrCreateRigIdentity(file);
  EXPECT_EQ(loaded.id, kGoodId);
  EXPECT_EQ(loaded.name, "Rig A (Lab 2)");
  EXPECT_NE(readAll(file).find("\"site\": \"Lab 2\""), std::string::npos) << readAll(file);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"rig.json"});

  // 64 characters of two bytes each are within the limit: it counts characters, not bytes.
  std::string umlauts;
  for (int i = 0; i < 64; ++i) umlauts += "\xc3\xa4";
  EXPECT_EQ(setRigName(file, umlauts).name, umlauts);
  EXPECT_EQ(loadOrCreateRigIdentity(file).name, umlauts);
  EXPECT_EQ(loadOrCreateRigIdentity(file).id, kGoodId);
}

TEST(RigIdentity, SetRigNameCreatesAMissingFile) {
  TempDir dir;
  const fs::path file = dir / "sub" / "rig.json";
  const RigIdentity made = setRigName(file, "Rig B");
  EXPECT_EQ(rigIdProblem(made.id), "");
  EXPECT_EQ(made.name, "Rig B");
  const RigIdentity loaded = loadOrCreateRigIdentity(file);
  EXPECT_EQ(loaded.id, made.id);
  EXPECT_EQ(loaded.name, "Rig B");
}

TEST(RigIdentity, SetRigNameRefusesABadNameAndWritesNothing) {
  TempDir dir;
  const fs::path file = dir / "rig.json";
  const RigIdentity before = loadOrCreateRigIdentity(file);
  const std::string bytes = readAll(file);
  for (const std::string& bad : {std::string(), std::string(65, 'x'), std::string("Rig\tA"), std::string("Rig\nA"),
                                 std::string("Rig \x7f"), std::string("Rig \xc2\x85"), std::string("Rig \xff")}) {
    try {
      setRigName(file, bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const RigIdentityError& e) {
      EXPECT_EQ(e.kind(), Kind::InvalidName) << e.what();
    }
    EXPECT_EQ(readAll(file), bytes);
  }
  EXPECT_EQ(loadOrCreateRigIdentity(file).id, before.id);
  EXPECT_THROW(setRigName(dir / "missing.json", ""), RigIdentityError);
  EXPECT_FALSE(fs::exists(dir / "missing.json"));  // refused before a missing file is created
}

struct MalformedCase {
  const char* what;
  std::string text;
  const char* key;  // the key the message must name ("" when the file is not an object at all)
  const char* says;
};

std::string withId(const std::string& id_json) { return R"({"rig_id": )" + id_json + R"(, "rig_name": "Rig A"})"; }
std::string withName(const std::string& name_json) {
  return std::string(R"({"rig_id": ")") + kGoodId + R"(", "rig_name": )" + name_json + "}";
}

TEST(RigIdentity, EachMalformedFileIsRefusedNamingFileAndKeyAndNeverOverwritten) {
  const std::vector<MalformedCase> cases = {
      {"not JSON", "rig_id = rig-1", "", "not JSON"},
      {"empty", "", "", "not JSON (empty)"},
      {"cut short", R"({"rig_id": "rig-0123)", "", "not JSON"},
      {"an array", R"(["rig-0123456789abcdef0123456789abcdef", "Rig A"])", "", "top level is an array"},
      {"id missing", R"({"rig_name": "Rig A"})", "rig_id", "missing"},
      {"name missing", std::string(R"({"rig_id": ")") + kGoodId + "\"}", "rig_name", "missing"},
      {"id a number", withId("42"), "rig_id", "is a number, not a string"},
      {"id null", withId("null"), "rig_id", "is null, not a string"},
      {"id without prefix", withId(R"("0123456789abcdef0123456789abcdef")"), "rig_id", "not \"rig-\" followed by"},
      {"id too short", withId(R"("rig-0123")"), "rig_id", "not \"rig-\" followed by"},
      {"id upper case", withId(R"("rig-0123456789ABCDEF0123456789ABCDEF")"), "rig_id", "lower-case hex"},
      {"name a number", withName("7"), "rig_name", "is a number, not a string"},
      {"name empty", withName(R"("")"), "rig_name", "is empty"},
      {"name too long", withName("\"" + std::string(65, 'n') + "\""), "rig_name", "65 characters, more than 64"},
      {"name with a tab", withName(R"("Rig\tA")"), "rig_name", "control character U+0009"},
      {"name with a line break", withName(R"("Rig\nA")"), "rig_name", "control character U+000A"},
  };
  for (const MalformedCase& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir dir;
    const fs::path file = dir / "rig.json";
    writeAll(file, c.text);
    const auto expectRefused = [&](const auto& call) {
      try {
        call();
        ADD_FAILURE() << "accepted";
      } catch (const RigIdentityError& e) {
        const std::string message = e.what();
        EXPECT_EQ(e.kind(), Kind::Malformed) << message;
        EXPECT_NE(message.find(file.string()), std::string::npos) << message;
        if (*c.key != '\0') {
          EXPECT_NE(message.find(std::string("\"") + c.key + "\""), std::string::npos) << message;
        }
        EXPECT_NE(message.find(c.says), std::string::npos) << message;
        EXPECT_NE(message.find("fix the file, or delete it"), std::string::npos) << message;
      }
    };
    expectRefused([&] { loadOrCreateRigIdentity(file); });
    expectRefused([&] { setRigName(file, "Rig B"); });
    CachedRigIdentity cached([&] { return file; });
    expectRefused([&] { cached.get(); });
    expectRefused([&] { cached.get(); });  // every call, not only the first
    EXPECT_EQ(cached.problem(), "");
    EXPECT_EQ(readAll(file), c.text);
    EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"rig.json"});
  }
}

TEST(RigIdentity, AFolderInPlaceOfTheFileIsUnreadable) {
  TempDir dir;
  const fs::path file = dir / "rig.json";
  fs::create_directory(file);
  try {
    loadOrCreateRigIdentity(file);
    ADD_FAILURE() << "accepted a folder";
  } catch (const RigIdentityError& e) {
    EXPECT_EQ(e.kind(), Kind::Unreadable) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  CachedRigIdentity cached([&] { return file; });
  EXPECT_THROW(cached.get(), RigIdentityError);  // not replaced by an in-memory identity
}

// A file that cannot be created (here its folder would have to be made inside a regular file, which
// fails even for root, unlike a read-only folder).
TEST(RigIdentity, AFileThatCannotBeCreatedGivesAnInMemoryIdentityWithItsReason) {
  TempDir dir;
  writeAll(dir / "home", "a file, not a folder");
  const fs::path file = dir / "home" / ".config" / "rrf-workbench" / "rig.json";
  try {
    loadOrCreateRigIdentity(file);
    ADD_FAILURE() << "created";
  } catch (const RigIdentityError& e) {
    EXPECT_EQ(e.kind(), Kind::Unwritable) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }

  CachedRigIdentity cached([&] { return file; });
  const RigIdentity& rig = cached.get();
  EXPECT_EQ(rigIdProblem(rig.id), "") << rig.id;
  EXPECT_EQ(rigNameProblem(rig.name), "") << rig.name;
  EXPECT_NE(rig.name.find("(temporary id)"), std::string::npos) << rig.name;
  EXPECT_NE(cached.problem().find(file.string()), std::string::npos) << cached.problem();
  EXPECT_NE(cached.problem().find(rig.id), std::string::npos) << cached.problem();
  EXPECT_EQ(&cached.get(), &rig);  // one identity for the object's life
  EXPECT_EQ(cached.get().id, rig.id);

  CachedRigIdentity nowhere(
      []() -> fs::path { throw RigIdentityError(Kind::NoLocation, "no place for the rig identity file"); });
  EXPECT_EQ(rigIdProblem(nowhere.get().id), "");
  EXPECT_NE(nowhere.problem().find("no place"), std::string::npos) << nowhere.problem();
}

TEST(RigIdentity, CachedIdentityIsTheFilesOnceItIsFixedThenKept) {
  TempDir dir;
  const fs::path file = dir / "rig.json";
  writeAll(file, withName(R"("")"));
  CachedRigIdentity cached([&] { return file; });
  EXPECT_THROW(cached.get(), RigIdentityError);
  writeAll(file, withName(R"x("Rig A (Lab 2)")x"));  // the operator fixes it
  const RigIdentity& rig = cached.get();
  EXPECT_EQ(rig.id, kGoodId);
  EXPECT_EQ(rig.name, "Rig A (Lab 2)");
  EXPECT_EQ(cached.problem(), "");
  fs::remove(file);  // loaded once: later changes to the file do not reach this object
  EXPECT_EQ(cached.get().id, kGoodId);
  EXPECT_FALSE(fs::exists(file));
}

TEST(RigIdentity, FileLocationFollowsTheEnvironment) {
  const EnvVar rig_file("RRF_RIG_FILE", "/srv/rigs/this-rig.json");
  const EnvVar xdg("XDG_CONFIG_HOME", "/home/op/.xdg");
  const EnvVar home("HOME", "/home/op");
  EXPECT_EQ(rigIdentityFile(), fs::path("/srv/rigs/this-rig.json"));
  {
    const EnvVar unset("RRF_RIG_FILE", nullptr);
    EXPECT_EQ(rigIdentityFile(), fs::path("/home/op/.xdg/rrf-workbench/rig.json"));
    {
      const EnvVar unset_xdg("XDG_CONFIG_HOME", nullptr);
      EXPECT_EQ(rigIdentityFile(), fs::path("/home/op/.config/rrf-workbench/rig.json"));
    }
    {
      const EnvVar empty_xdg("XDG_CONFIG_HOME", "");
      EXPECT_EQ(rigIdentityFile(), fs::path("/home/op/.config/rrf-workbench/rig.json"));
    }
    {
      const EnvVar relative_xdg("XDG_CONFIG_HOME", "relative/config");  // ignored, as XDG says
      EXPECT_EQ(rigIdentityFile(), fs::path("/home/op/.config/rrf-workbench/rig.json"));
    }
    {
      const EnvVar unset_xdg("XDG_CONFIG_HOME", nullptr);
      const EnvVar unset_home("HOME", nullptr);
      try {
        (void)rigIdentityFile();
        ADD_FAILURE() << "found a place";
      } catch (const RigIdentityError& e) {
        EXPECT_EQ(e.kind(), Kind::NoLocation) << e.what();
      }
    }
  }
  {
    const EnvVar empty("RRF_RIG_FILE", "");  // empty counts as unset
    EXPECT_EQ(rigIdentityFile(), fs::path("/home/op/.xdg/rrf-workbench/rig.json"));
  }
  EXPECT_EQ(rigIdentityFile(), fs::path("/srv/rigs/this-rig.json"));
}

}  // namespace
}  // namespace rrf
