#include "server/serving/registry.h"

#include "server/serving/sqlite_registry.h"

namespace hh::serving {

absl::StatusOr<std::unique_ptr<Registry>> Registry::Open(const std::string& data_dir) {
  return SqliteRegistry::Open(data_dir);
}

}  // namespace hh::serving
