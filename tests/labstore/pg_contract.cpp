// The store contract (tests/core/trial/store/contract/) on the PostgreSQL lab store: a fresh database
// on the test cluster per test, set up as a lab store, used as its superuser.
#include "contract/store_contract.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"

namespace rrf::test {
namespace {

class PgContractStore final : public ContractStore {
 public:
  explicit PgContractStore(const LabTestCluster& cluster) : db_(cluster) { initLabStore(db_.conninfo()); }
  std::string location() override { return db_.conninfo(); }
  std::string value(const std::string& sql) override { return db_.queryValue(sql).value_or(""); }
  std::vector<std::string> column(const std::string& sql) override {
    std::vector<std::string> out;
    for (const SqlRow& row : db_.query(sql)) out.push_back(row.empty() ? "" : row[0].value_or(""));
    return out;
  }

 private:
  LabTestDatabase db_;
};

std::unique_ptr<ContractStore> makePgStore(std::string& why_not, bool& required) {
  const LabTestCluster cluster = LabTestCluster::fromEnvironment();
  required = cluster.required;
  if (cluster.conninfo.empty()) {
    why_not =
        "no PostgreSQL server for the lab store tests (RRF_TEST_LAB_STORE is not set); " + LabTestCluster::howToStart();
    return nullptr;
  }
  return std::make_unique<PgContractStore>(cluster);
}

INSTANTIATE_TEST_SUITE_P(, StoreContract, ::testing::Values(ContractBackend{"Postgres", makePgStore}),
                         contractBackendName);

}  // namespace
}  // namespace rrf::test
