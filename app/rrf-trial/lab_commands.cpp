#include "lab_commands.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "trial/store/lab_admin.hpp"
#include "trial/store/lab_sync.hpp"
#include "trial/store/rig_identity.hpp"
#include "trial_options.hpp"

namespace rrf::cli {
namespace {

using json = nlohmann::json;

int syncCommand(const LabOptions& o, std::ostream& out, std::ostream& err) {
  if (TrialStore::isLabStoreLocation(o.workspace))
    throw UsageError("--workspace: the rig's workspace file to push from, not a lab store");
  if (!TrialStore::isLabStoreLocation(o.lab))
    throw UsageError(
        "--to: a lab store location (postgresql://HOST/DB, or a connection string such as "
        "'service=rrf-lab'), got '" +
        o.lab + "'");
  std::error_code ec;
  if (!std::filesystem::exists(o.workspace, ec))
    throw std::runtime_error("workspace " + o.workspace + " does not exist");
  TrialStore local = TrialStore::open(o.workspace);
  LabSyncOptions options;
  if (o.retry_for_s) options.retry_for = std::chrono::milliseconds(static_cast<std::int64_t>(*o.retry_for_s * 1000.0));
  options.recheck = o.recheck;
  // Progress on stderr, one line per trial, so that stdout stays the result.
  const auto progress = [&err](const LabSyncProgress& p) {
    err << "[" << p.done + 1 << "/" << p.total << "] " << p.text << "\n";
    return true;
  };
  const LabSyncReport r = syncToLabStore(local, o.lab, options, progress);
  if (o.json) {
    out << json{{"workspace", o.workspace},
                {"lab_store", r.store_name},
                {"finished_trials", r.total},
                {"pushed", r.pushed},
                {"already_synced", r.already},
                {"still_recording", r.still_recording},
                {"failed", r.failed},
                {"reconnects", r.reconnects},
                {"samples_pushed", r.samples_pushed},
                {"annotations_pushed", r.annotations_pushed},
                {"annotations_not_pushed", r.annotations_not_pushed},
                {"seconds", r.seconds},
                {"stopped", r.stopped},
                {"problems", r.problems},
                {"ok", r.ok()}}
               .dump(2)
        << "\n";
  } else {
    for (const std::string& p : r.problems) out << p << "\n";
    out << o.workspace << " -> " << r.summary() << "\n";
  }
  return r.ok() ? 0 : 1;
}

LabRole parseRole(const std::string& s) {
  if (s == "operator") return LabRole::Operator;
  if (s == "analyst") return LabRole::Analyst;
  if (s == "admin") return LabRole::Admin;
  throw UsageError("--role: expected operator, analyst or admin, got '" + s + "'");
}

int rigCommand(const LabOptions& o, std::ostream& out) {
  const std::filesystem::path file = rigIdentityFile();
  const RigIdentity rig = o.rig_name ? setRigName(file, *o.rig_name) : loadOrCreateRigIdentity(file);
  out << "rig " << rig.name << " (" << rig.id << "), in " << file.string() << "\n";
  return 0;
}

}  // namespace

int labCommand(const std::string& command, const LabOptions& o, std::ostream& out, std::ostream& err) {
  if (command == "sync") return syncCommand(o, out, err);
  if (command == "rig") return rigCommand(o, out);
  if (!TrialStore::isLabStoreLocation(o.lab))
    throw UsageError(
        "--lab: a lab store location (postgresql://HOST/DB, or a connection string such as "
        "'service=rrf-lab'), got '" +
        o.lab + "'");
  if (command == "lab-init") {
    initLabStore(o.lab);
    const TrialStore lab = TrialStore::open(o.lab);
    out << lab.describe() << ": lab store ready (schema " << TrialStore::kSchemaVersion << ", store " << lab.storeUid()
        << "); add its users with rrf-trial lab-user\n";
    return 0;
  }
  if (command == "lab-user") {
    if (!o.add_user || !o.role) throw UsageError("'lab-user' needs --add NAME and --role operator|analyst|admin");
    const LabRole role = parseRole(*o.role);
    addLabUser(o.lab, *o.add_user, role);
    out << *o.add_user << " is a lab store " << labRoleName(role) << "; set the password with psql's \\password "
        << *o.add_user << " and keep it in the user's ~/.pgpass, never on a command line\n";
    return 0;
  }
  throw UsageError("unknown lab command '" + command + "'");
}

}  // namespace rrf::cli
