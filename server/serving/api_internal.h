// Internal to server/serving: what the files of Api (api.h) share. Api's methods are split by RPC
// family: api.cc (method table, tenancy, deadlines), api_forecasts.cc (forecasts, imports,
// operations), api_fleet.cc (missions, vessels), api_queries.cc (heading, TTR, export,
// schedules), api_zones.cc (forbidden zones), api_whatif.cc (what-ifs) and api_map.cc (map layers).
#ifndef HITCHHIKE_SERVER_SERVING_API_INTERNAL_H_
#define HITCHHIKE_SERVER_SERVING_API_INTERNAL_H_

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "hitchhike/v1/common.pb.h"

namespace hh::serving::api_internal {

inline bool Finite(double x) { return std::isfinite(x); }

// INVALID_ARGUMENT unless lon_deg is in [-180, 360) and lat_deg in [-90, 90].
absl::Status CheckPosition(const char* field, const hitchhike::v1::LonLat& p);

// Page tokens are offsets into a deterministic order: "o<offset>", offset >= 1 in canonical
// decimal; anything else (other spellings of a number included) is INVALID_ARGUMENT.
absl::StatusOr<size_t> PageStart(const std::string& token, size_t total);
// 0 means the default page (100, at most max).
absl::StatusOr<size_t> PageSize(int requested, int max);

// Calls add(all[i]) for the page that `token` and `page_size` select; sets *next when more follow.
template <typename T, typename Add>
absl::Status Paginate(const std::vector<T>& all, int page_size, const std::string& token, int max,
                      std::string* next, Add add) {
  auto start = PageStart(token, all.size());
  if (!start.ok()) return start.status();
  auto size = PageSize(page_size, max);
  if (!size.ok()) return size.status();
  const size_t end = std::min(all.size(), *start + *size);
  for (size_t i = *start; i < end; ++i) add(all[i]);
  if (end < all.size()) *next = absl::StrCat("o", end);
  return absl::OkStatus();
}

// A fresh file name in DATA/uploads/ (created if needed) for staging uploads and exports.
std::string StagingPath(const std::string& data_dir, const std::string& name);

// An export written by a file writer (NetCDF): `write` writes a StagingPath file, whose bytes
// are returned; the file is removed either way.
absl::StatusOr<std::string> ExportViaFile(
    const std::string& data_dir, const std::string& name,
    const std::function<absl::Status(const std::string&)>& write);

// The one PERMISSION_DENIED of a resource of another operator (same whether it exists or not).
absl::Status PermissionDenied(const std::string& name);

}  // namespace hh::serving::api_internal

#endif  // HITCHHIKE_SERVER_SERVING_API_INTERNAL_H_
