#include "server/tools/local/admin_commands.h"

#include <cstdio>
#include <memory>

#include "server/serving/auth/key_store.h"
#include "server/tools/common/cli_errors.h"

namespace hh::cli {

int RunAdminCreateKey(const AdminCreateKeyArgs& a) {
  if (a.data_dir.empty()) return FailMsg("--data-dir is required");
  // Validate before Open so that a typo does not create a data directory.
  if (absl::Status s = auth::ValidateOperatorId(a.operator_id); !s.ok()) return Fail(s);
  absl::StatusOr<std::unique_ptr<auth::KeyStore>> store = auth::KeyStore::Open(a.data_dir);
  if (!store.ok()) return Fail(store.status());
  absl::StatusOr<std::string> key = (*store)->CreateKey(a.operator_id, a.admin);
  if (!key.ok()) return Fail(key.status());
  std::fprintf(stdout, "%s\n", key->c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace hh::cli
