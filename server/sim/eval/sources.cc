#include "server/sim/eval/sources.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"
#include "server/sim/listed_source.h"
#include "storage/blob.h"
#include "storage/catalog.h"
#include "storage/forecast_blob.h"

namespace hh::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kDayS = 86400.0;
constexpr char kManifest[] = "manifest.json";
constexpr char kCatalogDb[] = "catalog.sqlite";

// NetCDF-C (and HDF5 under it) is not thread-safe: every file read here holds this lock.
std::mutex& NetcdfMutex() {
  static std::mutex* mu = new std::mutex;
  return *mu;
}

absl::StatusOr<FlowField> ReadFiles(const std::vector<std::string>& paths) {
  std::lock_guard<std::mutex> lock(NetcdfMutex());
  return ReadCurrents(paths);
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// ---------------------------------------------------------------------------------------------
// Synthetic-ocean directories.

struct SynthCycle {
  double issue_unix_s = 0;
  std::vector<std::string> paths;  // absolute (dir-joined)
};

struct SynthDir {
  double start_unix_s = 0;
  int days = 0;
  std::vector<std::string> truth_paths;  // one per day, in time order
  std::vector<SynthCycle> cycles;        // sorted by issue
};

absl::StatusOr<SynthDir> ReadSynthDir(const std::string& dir) {
  const fs::path path = fs::path(dir) / kManifest;
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path.string()));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto bad = [&](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat(path.string(), ": ", why));
  };
  google::protobuf::Struct doc;
  if (auto st = google::protobuf::util::JsonStringToMessage(text, &doc); !st.ok()) {
    const std::string why(st.message());
    return bad(absl::StrCat("not JSON: ", why.substr(0, why.find('\n'))));
  }
  using google::protobuf::Value;
  auto field = [&](const google::protobuf::Struct& o, const char* key,
                   Value::KindCase kind) -> const Value* {
    auto it = o.fields().find(key);
    return it != o.fields().end() && it->second.kind_case() == kind ? &it->second : nullptr;
  };
  const Value* start = field(doc, "start", Value::kStringValue);
  const Value* days = field(doc, "days", Value::kNumberValue);
  const Value* truth = field(doc, "truth", Value::kListValue);
  const Value* forecasts = field(doc, "forecasts", Value::kListValue);
  if (!start || !days || !truth || !forecasts) {
    return bad("not a synthetic-ocean manifest (needs start, days, truth and forecasts)");
  }
  SynthDir out;
  absl::StatusOr<double> t0 = ParseRfc3339(start->string_value());
  if (!t0.ok()) return bad(absl::StrCat("bad start: ", std::string(t0.status().message())));
  out.start_unix_s = *t0;
  out.days = static_cast<int>(days->number_value());
  for (const Value& f : truth->list_value().values()) {
    if (f.kind_case() != Value::kStringValue) return bad("truth entries must be file names");
    out.truth_paths.push_back((fs::path(dir) / f.string_value()).string());
  }
  if (static_cast<int>(out.truth_paths.size()) != out.days) {
    return bad(absl::StrFormat("%d truth files for %d days", out.truth_paths.size(), out.days));
  }
  for (const Value& f : forecasts->list_value().values()) {
    const Value* issue =
        f.has_struct_value() ? field(f.struct_value(), "issue", Value::kStringValue) : nullptr;
    const Value* files =
        f.has_struct_value() ? field(f.struct_value(), "files", Value::kListValue) : nullptr;
    if (!issue || !files || files->list_value().values().empty()) {
      return bad("forecast entries need an issue time and files");
    }
    SynthCycle c;
    absl::StatusOr<double> t = ParseRfc3339(issue->string_value());
    if (!t.ok()) return bad(absl::StrCat("bad issue time: ", std::string(t.status().message())));
    c.issue_unix_s = *t;
    for (const Value& p : files->list_value().values()) {
      if (p.kind_case() != Value::kStringValue) return bad("forecast files must be file names");
      c.paths.push_back((fs::path(dir) / p.string_value()).string());
    }
    out.cycles.push_back(std::move(c));
  }
  std::sort(out.cycles.begin(), out.cycles.end(), [](const SynthCycle& a, const SynthCycle& b) {
    return a.issue_unix_s < b.issue_unix_s;
  });
  for (size_t k = 1; k < out.cycles.size(); ++k) {
    if (out.cycles[k].issue_unix_s == out.cycles[k - 1].issue_unix_s) {
      return bad(
          absl::StrCat("two forecasts issued at ", FormatRfc3339(out.cycles[k].issue_unix_s)));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Catalogues.

bool ValidSourceName(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// The catalogue's entries, read under the writer lock which is released again on return.
absl::StatusOr<std::vector<storage::ForecastEntry>> CatalogEntries(const std::string& dir) {
  absl::StatusOr<std::unique_ptr<storage::Catalog>> cat = storage::Catalog::Open(dir);
  if (!cat.ok()) {
    if (cat.status().code() == absl::StatusCode::kFailedPrecondition) {
      return absl::FailedPreconditionError(
          absl::StrCat(std::string(cat.status().message()),
                       " (is a server running on it? evaluate on a copy or stop it)"));
    }
    return cat.status();
  }
  return (*cat)->snapshot()->entries();
}

// The source's cycles, one per issue time (the last ingested wins), oldest first.
absl::StatusOr<std::vector<storage::ForecastEntry>> SourceCycles(const SourceSpec& spec) {
  absl::StatusOr<std::vector<storage::ForecastEntry>> all = CatalogEntries(spec.dir);
  if (!all.ok()) return all.status();
  std::map<double, storage::ForecastEntry> by_issue;
  for (storage::ForecastEntry& e : *all) {
    if (e.source != spec.source) continue;
    auto it = by_issue.find(e.issue_unix_s);
    if (it == by_issue.end() || e.ingested_unix_s > it->second.ingested_unix_s ||
        (e.ingested_unix_s == it->second.ingested_unix_s && e.id > it->second.id)) {
      by_issue[e.issue_unix_s] = std::move(e);
    }
  }
  if (by_issue.empty()) {
    return absl::NotFoundError(
        absl::StrCat("the catalogue in ", spec.dir, " holds no forecast of source ", spec.source));
  }
  std::vector<storage::ForecastEntry> out;
  for (auto& [issue, e] : by_issue) out.push_back(std::move(e));
  return out;
}

absl::StatusOr<FlowField> LoadBlobFlow(const storage::ForecastEntry& e) {
  absl::StatusOr<std::shared_ptr<const storage::MappedBlob>> blob =
      storage::MappedBlob::Open(e.blob_path);
  if (!blob.ok()) {
    return absl::Status(blob.status().code(), absl::StrCat("forecast ", e.id, ": ",
                                                           std::string(blob.status().message())));
  }
  absl::StatusOr<Forecast> fc = storage::ForecastFromBlob(**blob);
  if (!fc.ok()) return fc.status();
  return std::move(fc->flow);
}

// ---------------------------------------------------------------------------------------------
// Truths.

absl::Status CheckCovers(const FlowField& f, double t0, double t1, const std::string& what) {
  if (f.num_times() == 0 || !f.CoversTime(t0) || !f.CoversTime(t1)) {
    return absl::OutOfRangeError(absl::StrCat(
        what, " covers ",
        f.num_times() == 0 ? std::string("nothing")
                           : absl::StrCat(FormatRfc3339(f.times_unix_s().front()), " .. ",
                                          FormatRfc3339(f.times_unix_s().back())),
        ", not ", FormatRfc3339(t0), " .. ", FormatRfc3339(t1)));
  }
  return absl::OkStatus();
}

absl::StatusOr<FlowField> SynthTruth(const SourceSpec& spec, double t0, double t1) {
  absl::StatusOr<SynthDir> sd = ReadSynthDir(spec.dir);
  if (!sd.ok()) return sd.status();
  // Day d holds [start + d, start + d + 1 day); keep a day either side for interpolation.
  std::vector<std::string> paths;
  for (int d = 0; d < sd->days; ++d) {
    const double lo = sd->start_unix_s + d * kDayS, hi = lo + kDayS;
    if (hi > t0 - kDayS && lo <= t1 + kDayS) paths.push_back(sd->truth_paths[d]);
  }
  const std::string what = absl::StrCat("the truth of ", spec.dir);
  if (paths.empty()) {
    return absl::OutOfRangeError(
        absl::StrCat(what, " covers ", FormatRfc3339(sd->start_unix_s), " .. ",
                     FormatRfc3339(sd->start_unix_s + sd->days * kDayS), ", not ",
                     FormatRfc3339(t0), " .. ", FormatRfc3339(t1)));
  }
  absl::StatusOr<FlowField> f = ReadFiles(paths);
  if (!f.ok()) return f.status();
  if (absl::Status s = CheckCovers(*f, t0, t1, what); !s.ok()) return s;
  return f;
}

absl::StatusOr<FlowField> CatalogHindcast(const SourceSpec& spec, double t0, double t1) {
  absl::StatusOr<std::vector<storage::ForecastEntry>> cycles = SourceCycles(spec);
  if (!cycles.ok()) return cycles.status();
  const std::string what = absl::StrCat("the ", spec.source, " hindcast of ", spec.dir);
  // Which cycle gives each time: cycle i covers [issue_i, issue_{i+1}). Loads every cycle that
  // may contribute (valid range overlapping its window) and picks the slices.
  struct Pick {
    double t;
    size_t cycle;
    int k;
  };
  std::vector<Pick> picks;
  const size_t n = cycles->size();
  // One cycle of one time step (a daily or monthly mean): a steady truth, valid at every time.
  if (n == 1 && (*cycles)[0].steady()) return LoadBlobFlow((*cycles)[0]);
  std::vector<std::unique_ptr<FlowField>> flows(n);
  // Cycles that may contribute: from the newest issued at or before t0 to the one after the
  // newest issued at or before t1 (its first slice may be the first one at or after t1).
  size_t first = 0, last = 0;
  for (size_t i = 0; i < n; ++i) {
    if ((*cycles)[i].issue_unix_s <= t0) first = i;
    if ((*cycles)[i].issue_unix_s <= t1) last = i;
  }
  last = std::min(n - 1, last + 1);
  for (size_t i = first; i <= last; ++i) {
    const storage::ForecastEntry& e = (*cycles)[i];
    const double lo = e.issue_unix_s;
    const double hi =
        i + 1 < n ? (*cycles)[i + 1].issue_unix_s : std::numeric_limits<double>::infinity();
    absl::StatusOr<FlowField> f = LoadBlobFlow(e);
    if (!f.ok()) return f.status();
    for (int k = 0; k < f->num_times(); ++k) {
      const double t = f->times_unix_s()[k];
      if (t >= lo && t < hi) picks.push_back({t, i, k});
    }
    flows[i] = std::make_unique<FlowField>(*std::move(f));
  }
  std::sort(picks.begin(), picks.end(), [](const Pick& a, const Pick& b) { return a.t < b.t; });
  // Trim to [last <= t0, first >= t1].
  size_t a = 0, b = picks.size();
  for (size_t k = 0; k < picks.size(); ++k) {
    if (picks[k].t <= t0) a = k;
  }
  for (size_t k = picks.size(); k-- > 0;) {
    if (picks[k].t >= t1) b = k + 1;
  }
  if (picks.empty() || picks[a].t > t0 || picks[b - 1].t < t1) {
    const double first = picks.empty() ? (*cycles).front().issue_unix_s : picks.front().t;
    const double last = picks.empty() ? (*cycles).back().valid_end_unix_s : picks.back().t;
    return absl::OutOfRangeError(absl::StrCat(what, " covers ", FormatRfc3339(first), " .. ",
                                              FormatRfc3339(last), ", not ", FormatRfc3339(t0),
                                              " .. ", FormatRfc3339(t1)));
  }
  const FlowField* ref = flows[picks[a].cycle].get();
  const LonLatGrid& grid = ref->grid();
  const size_t m = grid.size();
  std::vector<double> times;
  std::vector<float> u, v;
  times.reserve(b - a);
  u.reserve((b - a) * m);
  v.reserve((b - a) * m);
  std::set<size_t> used;
  for (size_t p = a; p < b; ++p) {
    const FlowField& f = *flows[picks[p].cycle];
    if (!f.grid().SameNodes(grid, 1e-6)) {
      return absl::FailedPreconditionError(
          absl::StrFormat("%s: forecasts %s (%dx%d) and %s (%dx%d) have different grids", what,
                          (*cycles)[picks[a].cycle].id, grid.nlon, grid.nlat,
                          (*cycles)[picks[p].cycle].id, f.grid().nlon, f.grid().nlat));
    }
    used.insert(picks[p].cycle);
    times.push_back(picks[p].t);
    const float* fu = f.u_slice(picks[p].k);
    const float* fv = f.v_slice(picks[p].k);
    const std::vector<uint8_t>& land = f.land_mask();
    for (size_t q = 0; q < m; ++q) {
      // Land stays land (NaN marks it for the whole field, whichever cycle says so).
      u.push_back(land[q] ? std::numeric_limits<float>::quiet_NaN() : fu[q]);
      v.push_back(land[q] ? std::numeric_limits<float>::quiet_NaN() : fv[q]);
    }
  }
  std::vector<std::string> ids;
  for (size_t i : used) ids.push_back((*cycles)[i].id);
  return FlowField::Create(grid, std::move(times), std::move(u), std::move(v),
                           absl::StrCat("hindcast(", absl::StrJoin(ids, ","), ")"));
}

// ---------------------------------------------------------------------------------------------
// Forecast sources.

// One cycle, loaded at most once.
absl::StatusOr<std::shared_ptr<const FlowField>> Shared(absl::StatusOr<FlowField> f) {
  if (!f.ok()) return f.status();
  return std::make_shared<const FlowField>(*std::move(f));
}

// Persistence forecasts, one per asked issue time, computed once each.
class CachedPersistence : public sim::ForecastSource {
 public:
  CachedPersistence(std::shared_ptr<const FlowField> truth, double horizon_s)
      : inner_(std::move(truth), horizon_s) {}

  absl::StatusOr<sim::ForecastCycle> CycleIssuedAt(double issue_unix_s) override {
    CycleSlot* slot;
    {
      std::lock_guard<std::mutex> lock(mu_);
      std::unique_ptr<CycleSlot>& s = slots_[issue_unix_s];
      if (s == nullptr) s = std::make_unique<CycleSlot>();
      slot = s.get();
    }
    std::lock_guard<std::mutex> lock(slot->mu);
    if (!slot->done) {
      slot->cycle = inner_.CycleIssuedAt(issue_unix_s);
      slot->done = true;
    }
    return slot->cycle;
  }

 private:
  struct CycleSlot {
    std::mutex mu;
    bool done = false;
    absl::StatusOr<sim::ForecastCycle> cycle = absl::UnknownError("not computed");
  };
  sim::PersistenceSource inner_;  // stateless: CycleIssuedAt may run on several threads
  std::mutex mu_;                 // guards slots_ (not the slots' contents)
  std::map<double, std::unique_ptr<CycleSlot>> slots_;
};

}  // namespace

absl::StatusOr<SourceSpec> ParseSourceSpec(std::string_view text_view) {
  const std::string text(text_view);
  SourceSpec spec;
  spec.text = text;
  if (text.empty())
    return absl::InvalidArgumentError("empty source (use persistence, DIR or DIR:SOURCE)");
  if (text == "persistence") {
    spec.kind = SourceSpec::Kind::kPersistence;
    return spec;
  }
  std::string dir = text, source;
  if (!IsDir(dir)) {
    const size_t colon = text.rfind(':');
    if (colon != std::string::npos && colon > 0 && IsDir(text.substr(0, colon))) {
      dir = text.substr(0, colon);
      source = text.substr(colon + 1);
    } else {
      return absl::NotFoundError(absl::StrCat(
          "source '", text, "': no such directory (use persistence, DIR or DIR:SOURCE)"));
    }
  }
  spec.dir = dir;
  if (IsFile(fs::path(dir) / kManifest)) {
    if (!source.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "source '", text, "': ", dir, " is a synthetic-ocean directory; it takes no :SOURCE"));
    }
    spec.kind = SourceSpec::Kind::kSynthDir;
    return spec;
  }
  if (!IsFile(fs::path(dir) / kCatalogDb)) {
    return absl::NotFoundError(absl::StrCat("source '", text, "': ", dir, " has neither ",
                                            kManifest, " (a synthetic ocean) nor ", kCatalogDb,
                                            " (a data directory)"));
  }
  spec.kind = SourceSpec::Kind::kCatalog;
  if (!source.empty() && !ValidSourceName(source)) {
    return absl::InvalidArgumentError(absl::StrCat("source '", text,
                                                   "': bad catalogue source name '", source,
                                                   "' (lower-case letters, digits and _)"));
  }
  absl::StatusOr<std::vector<storage::ForecastEntry>> entries = CatalogEntries(dir);
  if (!entries.ok()) return entries.status();
  std::set<std::string> sources;
  for (const storage::ForecastEntry& e : *entries) sources.insert(e.source);
  if (sources.empty()) {
    return absl::NotFoundError(
        absl::StrCat("source '", text, "': the catalogue in ", dir, " holds no forecasts"));
  }
  const std::string list = absl::StrJoin(sources, ", ");
  if (source.empty()) {
    if (sources.size() > 1) {
      return absl::InvalidArgumentError(absl::StrCat("source '", text,
                                                     "': the catalogue holds several sources (",
                                                     list, "); name one as ", dir, ":SOURCE"));
    }
    source = *sources.begin();
  } else if (sources.count(source) == 0) {
    return absl::NotFoundError(absl::StrCat("source '", text, "': the catalogue in ", dir,
                                            " holds no forecast of ", source, " (it has ", list,
                                            ")"));
  }
  spec.source = source;
  return spec;
}

absl::StatusOr<std::shared_ptr<const FlowField>> LoadTruth(const SourceSpec& spec, double t0_unix_s,
                                                           double t1_unix_s) {
  if (!std::isfinite(t0_unix_s) || !std::isfinite(t1_unix_s) || t1_unix_s < t0_unix_s) {
    return absl::InvalidArgumentError("the truth's time range must be finite with t0 <= t1");
  }
  absl::StatusOr<FlowField> f;
  switch (spec.kind) {
    case SourceSpec::Kind::kPersistence:
      return absl::InvalidArgumentError("persistence is a forecast, not a truth");
    case SourceSpec::Kind::kSynthDir:
      f = SynthTruth(spec, t0_unix_s, t1_unix_s);
      break;
    case SourceSpec::Kind::kCatalog:
      if (spec.source.empty()) {
        return absl::InvalidArgumentError("a catalogue source spec needs its source resolved");
      }
      f = CatalogHindcast(spec, t0_unix_s, t1_unix_s);
      break;
  }
  if (!f.ok()) return f.status();
  return std::make_shared<const FlowField>(*std::move(f));
}

absl::StatusOr<std::unique_ptr<sim::ForecastSource>> OpenForecastSource(
    const SourceSpec& spec, std::shared_ptr<const FlowField> truth, double horizon_s) {
  switch (spec.kind) {
    case SourceSpec::Kind::kPersistence: {
      if (truth == nullptr) return absl::InvalidArgumentError("persistence needs a truth");
      if (!(horizon_s > 0)) return absl::InvalidArgumentError("the horizon must be > 0");
      return std::make_unique<CachedPersistence>(std::move(truth), horizon_s);
    }
    case SourceSpec::Kind::kSynthDir: {
      absl::StatusOr<SynthDir> sd = ReadSynthDir(spec.dir);
      if (!sd.ok()) return sd.status();
      std::vector<sim::ListedCycle> listed;
      auto cycles = std::make_shared<std::vector<SynthCycle>>(std::move(sd->cycles));
      for (const SynthCycle& c : *cycles) {
        listed.push_back({absl::StrCat("synth-", FormatRfc3339(c.issue_unix_s)), c.issue_unix_s});
      }
      return std::make_unique<sim::ListedSource>(
          absl::StrCat("the synthetic ocean in ", spec.dir), std::move(listed),
          [cycles](size_t k) { return Shared(ReadFiles((*cycles)[k].paths)); });
    }
    case SourceSpec::Kind::kCatalog: {
      if (spec.source.empty()) {
        return absl::InvalidArgumentError("a catalogue source spec needs its source resolved");
      }
      absl::StatusOr<std::vector<storage::ForecastEntry>> cycles = SourceCycles(spec);
      if (!cycles.ok()) return cycles.status();
      std::vector<sim::ListedCycle> listed;
      for (const storage::ForecastEntry& e : *cycles) listed.push_back({e.id, e.issue_unix_s});
      auto entries = std::make_shared<std::vector<storage::ForecastEntry>>(*std::move(cycles));
      return std::make_unique<sim::ListedSource>(
          absl::StrCat("the ", spec.source, " catalogue of ", spec.dir), std::move(listed),
          [entries](size_t k) { return Shared(LoadBlobFlow((*entries)[k])); });
    }
  }
  return absl::InternalError("unknown source kind");
}

}  // namespace hh::eval
