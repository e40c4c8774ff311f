// The store contract (contract/) on the workspace file.
#include <sqlite3.h>

#include "contract/store_contract.hpp"
#include "store_test_support.hpp"

namespace rrf::test {
namespace {

class SqliteContractStore final : public ContractStore {
 public:
  std::string location() override { return (dir_ / "contract.rrfw").string(); }
  std::string value(const std::string& sql) override {
    RawDb raw(dir_ / "contract.rrfw", SQLITE_OPEN_READONLY);
    return raw.value(sql);
  }
  std::vector<std::string> column(const std::string& sql) override {
    RawDb raw(dir_ / "contract.rrfw", SQLITE_OPEN_READONLY);
    return raw.column(sql);
  }

 private:
  TempDir dir_;
};

INSTANTIATE_TEST_SUITE_P(, StoreContract,
                         ::testing::Values(ContractBackend{"Sqlite",
                                                           [](std::string&, bool&) -> std::unique_ptr<ContractStore> {
                                                             return std::make_unique<SqliteContractStore>();
                                                           }}),
                         contractBackendName);

}  // namespace
}  // namespace rrf::test
