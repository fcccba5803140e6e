#include "server/serving/registry.h"

#include <utility>

#include "server/serving/sqlite_registry.h"

namespace hh::serving {

absl::StatusOr<std::unique_ptr<Registry>> Registry::Open(const std::string& data_dir) {
  auto r = SqliteRegistry::Open(data_dir);
  if (!r.ok()) return r.status();
  return std::unique_ptr<Registry>(*std::move(r));
}

}  // namespace hh::serving
