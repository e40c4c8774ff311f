#pragma once
// rrf-trial's lab store commands: `sync` (push a workspace's finished trials to the lab store),
// `lab-init` and `lab-user` (an admin sets the store up and names its users), and `rig` (this PC's
// rig identity, stored with every trial it records). docs/lab-store.md is the guide.
#include <optional>
#include <ostream>
#include <string>

namespace rrf::cli {

struct LabOptions {
  std::string workspace;                // sync --workspace FILE
  std::string lab;                      // sync --to, lab-init / lab-user --lab: URI or libpq connection string
  std::optional<double> retry_for_s;    // sync --retry-for: how long to reconnect to a lost lab store
  bool recheck = false;                 // sync --recheck
  bool json = false;                    // sync --format json
  std::optional<std::string> add_user;  // lab-user --add NAME
  std::optional<std::string> role;      // lab-user --role operator|analyst|admin
  std::optional<std::string> rig_name;  // rig --name
};

// Runs sync, lab-init, lab-user or rig. Returns the exit code (0; 1 when a sync left trials unsynced).
int labCommand(const std::string& command, const LabOptions& o, std::ostream& out, std::ostream& err);

}  // namespace rrf::cli
