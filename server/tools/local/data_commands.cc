#include "server/tools/local/data_commands.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/bathy/bathymetry.h"
#include "server/ingest/bathy/coarsen.h"
#include "server/ingest/bathy/data_dir_obstacles.h"
#include "server/ingest/errors.h"
#include "server/ingest/inbox.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/tools/common/cli_errors.h"
#include "storage/blob.h"
#include "storage/catalog.h"
#include "storage/hash.h"

namespace hh::cli {
namespace {

namespace fs = std::filesystem;

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += absl::StrFormat("\\u%04x", c);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string EntryJson(const storage::ForecastEntry& e) {
  std::vector<std::string> files;
  for (const std::string& f : e.files) files.push_back(JsonString(f));
  return absl::StrFormat(
      "{\"id\": %s, \"source\": %s, \"product\": %s, \"issue_time\": \"%s\", \"start_time\": "
      "\"%s\", \"end_time\": \"%s\", \"lon_min_deg\": %.6f, \"lon_max_deg\": %.6f, "
      "\"lat_min_deg\": %.6f, \"lat_max_deg\": %.6f, \"nlon\": %d, \"nlat\": %d, \"num_times\": "
      "%d, \"content_hash\": %s, \"blob_bytes\": %d, \"pinned\": %s, \"files\": [%s]}",
      JsonString(e.id), JsonString(e.source), JsonString(e.product), FormatRfc3339(e.issue_unix_s),
      FormatRfc3339(e.valid_start_unix_s), FormatRfc3339(e.valid_end_unix_s), e.lon_min_deg,
      e.lon_max_deg, e.lat_min_deg, e.lat_max_deg, e.nlon, e.nlat, e.num_times,
      JsonString(e.content_hash), e.blob_bytes, e.pinned ? "true" : "false",
      absl::StrJoin(files, ", "));
}

void PrintEntryLine(const storage::ForecastEntry& e) {
  std::printf("%s  %-6s issued %s  valid %s .. %s  %dx%dx%d  %.1f MB%s\n", e.id.c_str(),
              e.source.c_str(), FormatRfc3339(e.issue_unix_s).c_str(),
              FormatRfc3339(e.valid_start_unix_s).c_str(),
              FormatRfc3339(e.valid_end_unix_s).c_str(), e.nlon, e.nlat, e.num_times,
              e.blob_bytes / 1e6, e.pinned ? "  pinned" : "");
}

absl::StatusOr<std::unique_ptr<storage::Catalog>> OpenCatalog(const std::string& data_dir) {
  if (data_dir.empty()) return absl::InvalidArgumentError("--data-dir is required");
  return storage::Catalog::Open(data_dir);
}

}  // namespace

int RunIngest(const IngestArgs& a) {
  absl::StatusOr<ReadOptions> ro = ToReadOptions(a.reader);
  if (!ro.ok()) return Fail(ro.status());
  const ReadOptions opt = *std::move(ro);
  auto catalog = OpenCatalog(a.data_dir);
  if (!catalog.ok()) return Fail(catalog.status());
  auto read = ingest::MakeForecastReader(opt)(a.files);
  if (!read.ok()) return Fail(read.status());
  for (const auto& [k, val] : read->first.ingest_meta) {
    std::fprintf(stderr, "note: %s = %s\n", k.c_str(), val.c_str());
  }
  auto result = (*catalog)->Ingest(read->first, read->second);
  if (!result.ok()) return Fail(result.status());
  if (a.json) {
    std::printf("{\"id\": %s, \"already_present\": %s}\n", JsonString(result->id).c_str(),
                result->already_present ? "true" : "false");
  } else {
    std::printf("%s %s\n", result->id.c_str(),
                result->already_present ? "(already catalogued: nothing written)" : "ingested");
  }
  return 0;
}

int RunForecasts(const ForecastsArgs& a) {
  auto catalog = OpenCatalog(a.data_dir);
  if (!catalog.ok()) return Fail(catalog.status());
  const auto snap = (*catalog)->snapshot();
  if (a.action == "list") {
    if (a.json) {
      std::vector<std::string> rows;
      for (const auto& e : snap->entries()) rows.push_back(EntryJson(e));
      std::printf("{\"forecasts\": [%s]}\n", absl::StrJoin(rows, ", ").c_str());
    } else {
      for (const auto& e : snap->entries()) PrintEntryLine(e);
      if (snap->entries().empty()) std::printf("no forecasts in %s\n", a.data_dir.c_str());
    }
    return 0;
  }
  if (a.id.empty())
    return Fail(absl::InvalidArgumentError("forecasts " + a.action + " needs an ID"));
  const storage::ForecastEntry* e = snap->Get(a.id);
  if (e == nullptr) return Fail(absl::NotFoundError("no forecast with id '" + a.id + "'"));
  if (a.action == "show") {
    // The readers' decisions (land from zeros, rotation, destaggering, ...), kept in the blob.
    auto blob = storage::MappedBlob::Open(e->blob_path);
    if (!blob.ok()) return Fail(blob.status());
    std::vector<std::pair<std::string, std::string>> ingest;
    for (const auto& [k, val] : (*blob)->meta()) {
      if (k.starts_with("ingest.")) ingest.emplace_back(k, val);
    }
    if (a.json) {
      std::vector<std::string> kv;
      for (const auto& [k, val] : ingest) kv.push_back(JsonString(k) + ": " + JsonString(val));
      std::string entry = EntryJson(*e);
      entry.pop_back();  // the closing brace
      std::printf("%s, \"steady\": %s, \"ingest\": {%s}}\n", entry.c_str(),
                  e->steady() ? "true" : "false", absl::StrJoin(kv, ", ").c_str());
    } else {
      PrintEntryLine(*e);
      std::printf("product %s, grid [%g, %g] x [%g, %g], hash %s\nfiles: %s\n", e->product.c_str(),
                  e->lon_min_deg, e->lon_max_deg, e->lat_min_deg, e->lat_max_deg,
                  e->content_hash.c_str(), absl::StrJoin(e->files, ", ").c_str());
      if (e->steady()) std::printf("one time step: held steady wherever it is used\n");
      for (const auto& [k, val] : ingest) std::printf("%s = %s\n", k.c_str(), val.c_str());
    }
    return 0;
  }
  if (a.action == "delete") {
    if (absl::Status s = (*catalog)->Delete(a.id); !s.ok()) return Fail(s);
    std::printf("deleted %s\n", a.id.c_str());
    return 0;
  }
  return Fail(absl::InvalidArgumentError("forecasts action must be list, show or delete"));
}

int RunBathymetryImport(const BathymetryImportArgs& a) {
  if (a.data_dir.empty()) return Fail(absl::InvalidArgumentError("--data-dir is required"));
  if (!(a.min_depth_m >= 0) || !std::isfinite(a.min_depth_m)) {
    return Fail(absl::InvalidArgumentError("--min-depth-m must be >= 0"));
  }
  auto bathy = ReadBathymetry(a.file);
  if (!bathy.ok()) return Fail(bathy.status());
  const fs::path dir = BathymetryDir(a.data_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Fail(absl::PermissionDeniedError("cannot create " + dir.string()));
  // Copy, then rename: a failed import leaves the previous bathymetry in place.
  const fs::path tmp = dir / "bathymetry.nc.tmp", dst = dir / "bathymetry.nc";
  fs::copy_file(a.file, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) {
    std::ofstream settings(dir / "settings.tmp");
    settings << "min_depth_m " << a.min_depth_m << "\nsource " << a.file << "\n";
    settings.close();
    if (!settings) ec = std::make_error_code(std::errc::io_error);
  }
  if (!ec) fs::rename(tmp, dst, ec);
  if (!ec) fs::rename(dir / "settings.tmp", dir / "settings", ec);
  if (ec) {
    fs::remove(tmp, ec);
    return Fail(absl::InternalError("cannot store the bathymetry in " + dir.string()));
  }
  size_t ocean = 0;
  for (float z : bathy->elevation_m) ocean += z < 0;
  std::printf("imported %s (%d x %d, %.1f%% below sea level; %s); obstacles shallower than %g m\n",
              a.file.c_str(), bathy->grid.nlon, bathy->grid.nlat,
              100.0 * ocean / std::max<size_t>(1, bathy->elevation_m.size()),
              bathy->sign_convention_note.c_str(), a.min_depth_m);
  return 0;
}

int RunInbox(const InboxArgs& a) {
  auto catalog = OpenCatalog(a.data_dir);
  if (!catalog.ok()) return Fail(catalog.status());
  const ingest::InboxReader reader = [](const std::vector<std::string>& paths,
                                        const ReadOptions& entry) {
    return ingest::MakeForecastReader(entry)(paths);  // NAME.options.json, else the defaults
  };
  auto items =
      ingest::ProcessInbox(a.data_dir, **catalog, reader, ingest::InboxOptions{a.min_age_s});
  if (!items.ok()) return Fail(items.status());
  std::vector<std::string> rows;
  for (const ingest::InboxItem& it : *items) {
    const char* outcome = it.outcome == ingest::InboxOutcome::kIngested    ? "ingested"
                          : it.outcome == ingest::InboxOutcome::kDuplicate ? "duplicate"
                          : it.outcome == ingest::InboxOutcome::kRejected  ? "rejected"
                                                                           : "deferred";
    const std::string reason = IngestReasonName(it.status);
    if (a.json) {
      rows.push_back(absl::StrFormat(
          "{\"name\": %s, \"outcome\": \"%s\", \"forecast_id\": %s, \"reason\": %s, "
          "\"message\": %s, \"moved_to\": %s}",
          JsonString(it.name), outcome, JsonString(it.forecast_id), JsonString(reason),
          JsonString(std::string(it.status.message())), JsonString(it.moved_to)));
    } else {
      std::printf("%-9s %s%s%s\n", outcome, it.name.c_str(),
                  it.forecast_id.empty() ? "" : (" -> " + it.forecast_id).c_str(),
                  it.status.ok() ? ""
                                 : (" (" + (reason.empty() ? "" : reason + ": ") +
                                    std::string(it.status.message()) + ")")
                                       .c_str());
    }
  }
  if (a.json) std::printf("{\"items\": [%s]}\n", absl::StrJoin(rows, ", ").c_str());
  return 0;
}

absl::StatusOr<Forecast> LoadPlanningForecast(const std::string& data_dir,
                                              const std::string& forecast, double lon, double lat,
                                              double start_unix_s, double obstacles_min_depth_m,
                                              std::string* forecast_id) {
  auto catalog = OpenCatalog(data_dir);
  if (!catalog.ok()) return catalog.status();
  const auto snap = (*catalog)->snapshot();
  std::string id = forecast;
  if (forecast.empty() || forecast == "latest") {
    const storage::ForecastEntry* e =
        snap->LatestCovering(storage::Region{lon, lon, lat, lat}, start_unix_s);
    if (e == nullptr) {
      return absl::NotFoundError(absl::StrFormat("no catalogued forecast covers (%g, %g) at %s",
                                                 lon, lat, FormatRfc3339(start_unix_s)));
    }
    id = e->id;
  }
  auto fc = (*catalog)->LoadForecast(id);
  if (!fc.ok()) return fc.status();
  *forecast_id = id;
  // Bathymetry obstacles: the flag wins; otherwise the imported setting, if any.
  if (absl::Status s = ApplyDataDirObstacles(data_dir, obstacles_min_depth_m, &fc->flow); !s.ok()) {
    return s;
  }
  return fc;
}

}  // namespace hh::cli
