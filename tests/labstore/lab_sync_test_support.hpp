#pragma once
// What the sync tests share: a lab store set up in the test's fresh database with an operator and an
// analyst login, and rig workspaces full of synthetic trials (SYNTHETIC samples: store_test_support's
// syntheticSamples, not recorded on any rig).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "../core/trial/store/store_test_support.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/lab_sync.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf::test {

inline TrialMeta rigTrialMeta(const std::string& rig_name, int i) {
  TrialMeta m;
  m.controller = i % 2 == 0 ? "pid" : "adaptive";
  m.mode = "position";
  m.rate_hz = 1000.0;
  m.profile_name = "synthetic";
  m.operator_name = "operator " + std::to_string(i % 3);
  m.footwear_id = "shoe-" + std::to_string(i % 4);
  m.notes = "synthetic trial " + std::to_string(i);
  m.config_json = "{}";
  m.tags = {"sync-test"};
  // A fixed id per rig name (a real rig makes a random one once, rig_identity.hpp).
  const auto h = static_cast<unsigned long long>(std::hash<std::string>{}(rig_name));
  char id[40];
  std::snprintf(id, sizeof id, "rig-%016llx%016llx", h, h ^ 0x9e3779b97f4a7c15ull);
  m.rig_id = id;
  m.rig_name = rig_name;
  return m;
}

class LabSyncTest : public LabTestServer {
 protected:
  void SetUp() override {
    LabTestServer::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    initLabStore(conninfo());
    addLabUser(conninfo(), operatorName(), LabRole::Operator);
    addLabUser(conninfo(), analystName(), LabRole::Analyst);
  }

  static std::string operatorName() { return "rrf_test_operator"; }
  static std::string analystName() { return "rrf_test_analyst"; }
  // As those logins over the cluster's Unix socket (trust authentication in the test cluster).
  std::string operatorLocation(const std::string& user = operatorName()) const {
    return conninfoWith(conninfo(), {{"user", user}});
  }
  std::string analystLocation() const { return conninfoWith(conninfo(), {{"user", analystName()}}); }

  static LabSyncOptions fastRetry() {
    LabSyncOptions o;
    o.retry_for = std::chrono::seconds(20);
    o.retry_every = std::chrono::milliseconds(200);
    return o;
  }

  std::filesystem::path workspacePath(const std::string& name) const { return dir_.path() / name; }

  // A rig's workspace with n finished trials of `samples` synthetic samples each.
  TrialStore makeRigWorkspace(const std::string& name, const std::string& rig_name, int n, std::size_t samples) {
    TrialStore ws = TrialStore::open(workspacePath(name));
    const auto s = syntheticSamples(0, samples);
    for (int i = 0; i < n; ++i) {
      const TrialId id = ws.beginTrial(rigTrialMeta(rig_name, i));
      ws.appendSamples(id, s.data(), s.size());
      EngineEvent e;
      e.kind = EventKind::StateChanged;
      e.a = static_cast<std::uint32_t>(EngineState::Running);
      ws.appendEvents(id, &e, 1);
      ws.finishTrial(id);
    }
    return ws;
  }

  // Flips one byte of a batch's BLOB in a workspace file, below the store.
  void damageLocalBatch(const std::string& name, TrialId id, int seq) {
    damageWorkspaceBatch(workspacePath(name), id, seq);
  }

  TempDir dir_;
};

}  // namespace rrf::test
