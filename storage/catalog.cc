#include "storage/catalog.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "storage/sqlite_catalog.h"

namespace hh::storage {

bool EntryCoversRegion(const ForecastEntry& e, const Region& r) {
  constexpr double kEps = 1e-9;
  if (r.lat_min_deg < e.lat_min_deg - kEps || r.lat_max_deg > e.lat_max_deg + kEps) return false;
  double lo = std::fmod(r.lon_min_deg - e.lon_min_deg, 360.0);
  if (lo < -kEps) lo += 360.0;
  if (lo > 360.0 - kEps) lo -= 360.0;
  lo += e.lon_min_deg;
  const double hi = lo + (r.lon_max_deg - r.lon_min_deg);
  return hi <= e.lon_max_deg + kEps;
}

CatalogSnapshot::CatalogSnapshot(std::vector<ForecastEntry> entries)
    : entries_(std::move(entries)) {
  std::sort(entries_.begin(), entries_.end(), [](const ForecastEntry& a, const ForecastEntry& b) {
    if (a.issue_unix_s != b.issue_unix_s) return a.issue_unix_s > b.issue_unix_s;
    return a.id < b.id;
  });
  keys_.reserve(entries_.size());
  for (size_t i = 0; i < entries_.size(); ++i) {
    const ForecastEntry& e = entries_[i];
    by_id_.emplace(e.id, i);
    keys_.push_back({e.valid_start_unix_s, e.valid_end_unix_s, e.lon_min_deg, e.lon_max_deg,
                     e.lat_min_deg, e.lat_max_deg});
    total_bytes_ += e.blob_bytes;
  }
}

const ForecastEntry* CatalogSnapshot::Get(const std::string& id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &entries_[it->second];
}

const ForecastEntry* CatalogSnapshot::LatestCovering(const Region& region, double t_unix_s,
                                                     const std::string& source) const {
  constexpr double kTimeEps = 1e-6;
  for (size_t i = 0; i < keys_.size(); ++i) {
    const Key& k = keys_[i];
    const ForecastEntry& e = entries_[i];
    if (!e.steady() && (t_unix_s < k.valid_start - kTimeEps || t_unix_s > k.valid_end + kTimeEps)) {
      continue;
    }
    if (region.lat_min_deg < k.lat_min || region.lat_max_deg > k.lat_max) continue;
    if (!source.empty() && e.source != source) continue;
    if (EntryCoversRegion(e, region)) return &e;
  }
  return nullptr;
}

std::vector<const ForecastEntry*> CatalogSnapshot::List(const std::string& source, double t0_unix_s,
                                                        double t1_unix_s) const {
  std::vector<const ForecastEntry*> out;
  for (const ForecastEntry& e : entries_) {
    if (!source.empty() && e.source != source) continue;
    if (e.issue_unix_s < t0_unix_s || e.issue_unix_s > t1_unix_s) continue;
    out.push_back(&e);
  }
  return out;
}

absl::StatusOr<std::string> MakeForecastId(const std::string& source, double issue_unix_s,
                                           const std::string& content_hash) {
  if (source.empty() || source.size() > 32 ||
      !std::all_of(source.begin(), source.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      })) {
    return absl::InvalidArgumentError(
        absl::StrCat("forecast source \"", source, "\" must be 1-32 characters of [a-z0-9_]"));
  }
  if (content_hash.size() < 8 || !std::all_of(content_hash.begin(), content_hash.end(), [](char c) {
        return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
      })) {
    return absl::InvalidArgumentError(
        absl::StrCat("content hash \"", content_hash, "\" must be lower-case hex (>= 8 digits)"));
  }
  if (!std::isfinite(issue_unix_s)) return absl::InvalidArgumentError("issue time is not finite");
  const absl::Time t = absl::FromUnixSeconds(static_cast<int64_t>(std::floor(issue_unix_s)));
  return absl::StrCat("fc-", source, "-", absl::FormatTime("%Y%m%dT%H%MZ", t, absl::UTCTimeZone()),
                      "-", content_hash.substr(0, 8));
}

absl::StatusOr<std::unique_ptr<Catalog>> Catalog::Open(const std::string& data_dir) {
  return SqliteCatalog::Open(data_dir);
}

}  // namespace hh::storage
