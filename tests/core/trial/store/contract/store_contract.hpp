#pragma once
// TrialStore's contract, written once and run on every backend: each test in this folder is a TEST_P
// of StoreContract, instantiated for the workspace file in rrf_core_tests (sqlite_contract.cpp, so that
// it also runs under the sanitizers) and for the PostgreSQL lab store in rrf_labstore_tests
// (tests/labstore/pg_contract.cpp, against the test cluster).
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace rrf::test {

// A fresh, empty store for one test, and a look below the API at its rows.
class ContractStore {
 public:
  virtual ~ContractStore() = default;
  // The location TrialStore::open takes; the same store however often it is opened during the test.
  virtual std::string location() = 0;
  // The single value of a query as the store's owner ("SELECT count(*) FROM events WHERE ...").
  virtual std::string value(const std::string& sql) = 0;
  // The first column of every row of a query, in its order.
  virtual std::vector<std::string> column(const std::string& sql) = 0;
};

struct ContractBackend {
  std::string name;  // "Sqlite", "Postgres": the instantiation's suffix
  // A store, or null with why_not set (no server): the test then skips, or fails when required.
  std::function<std::unique_ptr<ContractStore>(std::string& why_not, bool& required)> make;
};

inline std::string contractBackendName(const ::testing::TestParamInfo<ContractBackend>& p) { return p.param.name; }

class StoreContract : public ::testing::TestWithParam<ContractBackend> {
 protected:
  void SetUp() override {
    std::string why_not;
    bool required = false;
    store_ = GetParam().make(why_not, required);
    if (store_) return;
    if (required) FAIL() << why_not;
    GTEST_SKIP() << why_not;
  }
  void TearDown() override { store_.reset(); }

  std::string location() { return store_->location(); }
  std::string value(const std::string& sql) { return store_->value(sql); }
  std::vector<std::string> column(const std::string& sql) { return store_->column(sql); }

 private:
  std::unique_ptr<ContractStore> store_;
};

}  // namespace rrf::test
