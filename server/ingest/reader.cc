#include "server/ingest/reader.h"

#include <netcdf.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <limits>
#include <new>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/cgrid.h"
#include "server/ingest/errors.h"
#include "server/ingest/file_check.h"
#include "server/ingest/grid_reader.h"
#include "server/ingest/land_mask.h"
#include "server/ingest/limits.h"
#include "server/ingest/netcdf/netcdf_util.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();

absl::StatusOr<const ForecastReader*> PickReader(int ncid, const std::string& path,
                                                 const std::string& source) {
  const ForecastReader* const all[] = {&HycomReader(), &CmemsReader(), &CfReader()};
  for (const ForecastReader* r : all) {
    if (source == "auto" ? r->Recognises(ncid) : source == r->name()) return r;
  }
  return IngestError(IngestReason::kUnsupported, absl::StrCat(path, ": unknown source '", source,
                                                              "' (need hycom, cmems, cf or auto)"));
}

// *fill_land: the file declares its land as fill only (ingest::DeclaresFillLand).
absl::StatusOr<Forecast> ReadOne(const std::string& path, const ReadOptions& options,
                                 bool* fill_land) {
  absl::StatusOr<int> ncid = ingest::OpenChecked(path);
  if (!ncid.ok()) return ncid.status();
  netcdf_util::NcCloser closer(*ncid);
  *fill_land = ingest::DeclaresFillLand(*ncid);
  absl::StatusOr<const ForecastReader*> reader = PickReader(*ncid, path, options.source);
  if (!reader.ok()) return reader.status();
  return (*reader)->Read(*ncid, path, options);
}

std::string GridText(const LonLatGrid& g) {
  return absl::StrFormat("%d x %d nodes, lon %g..%g, lat %g..%g", g.nlon, g.nlat, g.lon0_deg,
                         g.lon_max_deg(), g.lat0_deg, g.lat_max_deg());
}

// Merges single-file forecasts of one cycle along time.
absl::StatusOr<Forecast> Merge(std::vector<Forecast> parts) {
  std::sort(parts.begin(), parts.end(), [](const Forecast& a, const Forecast& b) {
    return a.valid_start_unix_s() < b.valid_start_unix_s();
  });
  const LonLatGrid& grid = parts[0].flow.grid();
  struct Step {
    double t;
    size_t part;
    int k;
  };
  std::vector<Step> steps;
  for (size_t p = 0; p < parts.size(); ++p) {
    const LonLatGrid& g = parts[p].flow.grid();
    if (!g.SameNodes(grid, 1e-4 * std::min(grid.dlon_deg, grid.dlat_deg))) {
      return IngestError(IngestReason::kGridMismatch,
                         absl::StrCat(parts[p].files[0], ": grid (", GridText(g), ") differs from ",
                                      parts[0].files[0], " (", GridText(grid), ")"));
    }
    for (int k = 0; k < parts[p].flow.num_times(); ++k) {
      steps.push_back({parts[p].flow.times_unix_s()[k], p, k});
    }
  }
  std::stable_sort(steps.begin(), steps.end(),
                   [](const Step& a, const Step& b) { return a.t < b.t; });
  const size_t n = grid.size();
  std::vector<double> times;
  std::vector<float> u, v;
  u.reserve(steps.size() * n);
  v.reserve(steps.size() * n);
  for (size_t s = 0; s < steps.size(); ++s) {
    const Step& st = steps[s];
    if (s > 0 && st.t == steps[s - 1].t) {
      return IngestError(IngestReason::kDuplicateTime,
                         absl::StrCat(parts[st.part].files[0], ": time ", FormatRfc3339(st.t),
                                      " is also in ", parts[steps[s - 1].part].files[0]));
    }
    times.push_back(st.t);
    const FlowField& f = parts[st.part].flow;
    const std::vector<uint8_t>& land = f.land_mask();
    for (size_t q = 0; q < n; ++q) {
      u.push_back(land[q] ? kNanF : f.u_slice(st.k)[q]);
      v.push_back(land[q] ? kNanF : f.v_slice(st.k)[q]);
    }
  }
  Forecast out;
  for (const Forecast& p : parts) {  // counts of exact-zero land add up; the rest is per grid
    for (const auto& entry : p.ingest_meta) {
      // Not a structured binding: clang 14 (Debian 12) cannot capture one in the lambda below.
      const std::string& k = entry.first;
      const std::string& val = entry.second;
      if (k == "ingest.zero_land_nodes") {
        ingest::NoteZeroLand(std::strtoull(val.c_str(), nullptr, 10), &out.ingest_meta);
      } else if (k != "ingest.zero_land_rule" &&
                 std::none_of(out.ingest_meta.begin(), out.ingest_meta.end(),
                              [&k](const auto& kv) { return kv.first == k; })) {
        out.ingest_meta.emplace_back(k, val);
      }
    }
  }
  out.source = parts[0].source;
  out.product = parts[0].product;
  out.issue_unix_s = parts[0].issue_unix_s;
  for (const Forecast& p : parts) {
    out.files.push_back(p.files[0]);
    out.issue_unix_s = std::min(out.issue_unix_s, p.issue_unix_s);
  }
  std::vector<std::string> ids;
  for (const Forecast& p : parts) ids.push_back(p.flow.source_id());
  absl::StatusOr<FlowField> flow = FlowField::Create(grid, std::move(times), std::move(u),
                                                     std::move(v), absl::StrJoin(ids, ","));
  if (!flow.ok())
    return IngestError(IngestReason::kUnsupported, std::string(flow.status().message()));
  if (flow->land_fraction() >= 1.0) {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(absl::StrJoin(out.files, ", "), ": no ocean node"));
  }
  out.flow = std::move(*flow);
  return out;
}

// Land stored as exact zeros (reader.h), over the whole merged cycle.
absl::Status ApplyZeroLand(Forecast* f, const ReadOptions& options) {
  if (options.zero_is_water) return absl::OkStatus();
  const FlowField& flow = f->flow;
  const size_t n = flow.grid().size(), nt = flow.num_times();
  const std::vector<uint8_t>& land = flow.land_mask();
  std::vector<uint8_t> zero(land.size());
  bool any = false;
  for (size_t q = 0; q < n; ++q) zero[q] = !land[q];
  for (size_t k = 0; k < nt; ++k) {
    const float* u = flow.u_slice(k);
    const float* v = flow.v_slice(k);
    for (size_t q = 0; q < n; ++q) {
      if (u[q] != 0 || v[q] != 0) zero[q] = 0;
    }
  }
  for (size_t q = 0; q < n && !any; ++q) any = zero[q] != 0;
  if (!any) return absl::OkStatus();
  std::vector<float> u(nt * n), v(nt * n);
  size_t count = 0;
  for (size_t q = 0; q < n; ++q) count += zero[q];
  for (size_t k = 0; k < nt; ++k) {
    for (size_t q = 0; q < n; ++q) {
      const bool dry = land[q] || zero[q];
      u[k * n + q] = dry ? kNanF : flow.u_slice(k)[q];
      v[k * n + q] = dry ? kNanF : flow.v_slice(k)[q];
    }
  }
  absl::StatusOr<FlowField> out = FlowField::Create(flow.grid(), flow.times_unix_s(), std::move(u),
                                                    std::move(v), flow.source_id());
  if (!out.ok()) {
    return IngestError(IngestReason::kUnsupported, std::string(out.status().message()));
  }
  if (out->land_fraction() >= 1.0) {
    return IngestError(IngestReason::kAllLand,
                       absl::StrCat(absl::StrJoin(f->files, ", "),
                                    ": every ocean node has u = v = 0 at every time step, which is "
                                    "read as land; if the water is calm, pass --zero-is-water"));
  }
  f->flow = std::move(*out);
  ingest::NoteZeroLand(count, &f->ingest_meta);
  return absl::OkStatus();
}

absl::StatusOr<Forecast> ReadForecastImpl(const std::vector<std::string>& paths,
                                          const ReadOptions& options) {
  if (paths.empty()) return IngestError(IngestReason::kNotFound, "no forecast files given");
  if (ingest::WantsNemoCGrid(options)) {  // U, V and mesh in their own files (cgrid.h)
    absl::StatusOr<Forecast> f = ingest::ReadNemoCGrid(paths, options);
    if (!f.ok()) return f.status();
    if (absl::Status s = ingest::ApplyGridMask(&*f, paths[0], options); !s.ok()) return s;
    return f;
  }
  std::vector<Forecast> parts;
  bool all_fill_land = true;
  uint64_t total_steps = 0;  // of the cycle so far: the merge holds them all once more
  for (const std::string& path : paths) {
    if (absl::Status s = ingest::CheckDeadline(options.deadline, path, options.now); !s.ok()) {
      return s;
    }
    bool fill_land = false;
    absl::StatusOr<Forecast> f = ReadOne(path, options, &fill_land);
    if (!f.ok()) return f.status();
    all_fill_land = all_fill_land && fill_land;
    const LonLatGrid& g = f->flow.grid();
    total_steps += f->flow.num_times();
    if (paths.size() > 1) {
      if (absl::Status s =
              ingest::CheckDecodedSize(absl::StrJoin(paths, ", "), "the merged cycle", total_steps,
                                       g.nlat, g.nlon, options.max_decoded_bytes);
          !s.ok()) {
        return s;
      }
    }
    parts.push_back(std::move(*f));
  }
  absl::StatusOr<Forecast> f =
      parts.size() == 1 ? absl::StatusOr<Forecast>(std::move(parts[0])) : Merge(std::move(parts));
  if (!f.ok()) return f.status();
  if (absl::Status s = ingest::ApplyGridMask(&*f, paths[0], options); !s.ok()) return s;
  if (!all_fill_land) {
    if (absl::Status s = ApplyZeroLand(&*f, options); !s.ok()) return s;
  }
  return f;
}

}  // namespace

absl::StatusOr<Forecast> ReadForecast(const std::vector<std::string>& paths,
                                      const ReadOptions& options) {
  const std::string what = absl::StrJoin(paths, ", ");
  ReadOptions o = options;
  if (o.max_decoded_bytes == 0) o.max_decoded_bytes = ingest::DefaultDecodeBudgetBytes();
  try {
    return ReadForecastImpl(paths, o);
  } catch (const std::bad_alloc&) {
    return IngestError(IngestReason::kUnsupported, absl::StrCat(what, ": out of memory"));
  } catch (const std::exception& e) {
    return IngestError(IngestReason::kUnsupported, absl::StrCat(what, ": ", e.what()));
  } catch (...) {
    return IngestError(IngestReason::kUnsupported, absl::StrCat(what, ": unknown error"));
  }
}

absl::StatusOr<FlowField> ReadCurrents(const std::vector<std::string>& paths,
                                       const ReadOptions& options) {
  absl::StatusOr<Forecast> fc = ReadForecast(paths, options);
  if (!fc.ok()) return fc.status();
  return std::move(fc->flow);
}

}  // namespace hh
