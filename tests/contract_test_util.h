// The shared frame of the contract tests (storage_catalog_contract_test,
// serving_registry_contract_test, serving_job_queue_contract_test): each is a typed gtest
// instantiated for every implementation of one interface, an implementation being a struct with
// a kName (the instantiation's name) and an opener.
#ifndef HITCHHIKE_TESTS_CONTRACT_TEST_UTIL_H_
#define HITCHHIKE_TESTS_CONTRACT_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>

#include "absl/status/statusor.h"
#include "tests/temp_dir.h"

namespace hh::test {

// Names each instantiation of a typed test after its implementation: Impl::kName.
struct ImplName {
  template <typename Impl>
  static std::string GetName(int) {
    return Impl::kName;
  }
};

// The fixture of a store's contract: Open() opens the `Interface` store of dir_ (fresh for each
// test) through Impl::Open(dir), and the same store again on a later call (after the first one
// was closed); nullptr, with a test failure, if it cannot.
template <typename Interface, typename Impl>
class StoreContract : public ::testing::Test {
 protected:
  std::unique_ptr<Interface> Open() {
    absl::StatusOr<std::unique_ptr<Interface>> store = Impl::Open(dir_);
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? *std::move(store) : nullptr;
  }
  const std::string dir_ = FreshTestDir("store");
};

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_CONTRACT_TEST_UTIL_H_
