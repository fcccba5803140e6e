// Api (api.h): the forecast RPCs (list, get, import) and the operation RPCs.
#include <algorithm>
#include <set>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "server/ingest/inbox.h"
#include "server/planning/common/time_util.h"
#include "server/serving/api.h"
#include "server/serving/api_internal.h"
#include "server/serving/names.h"

namespace hh::serving {

namespace v1 = hitchhike::v1;
using api_internal::Paginate;
using api_internal::PermissionDenied;

namespace {

void FillForecast(const storage::ForecastEntry& e, const std::set<std::string>& in_use,
                  v1::Forecast* f) {
  FillForecastProto(e, in_use.contains(e.id), f);
}

}  // namespace

// ---- Forecasts ----

absl::Status Api::ListForecasts(const Caller&, const v1::ListForecastsRequest& r,
                                v1::ListForecastsResponse* out) {
  auto snap = backend_->snapshot();
  const std::set<std::string> in_use = backend_->ForecastsInUse();
  std::vector<const storage::ForecastEntry*> entries;
  for (const storage::ForecastEntry& e : snap->catalog->entries()) {
    if (r.source().empty() || e.source == r.source()) entries.push_back(&e);
  }
  return Paginate(
      entries, r.page_size(), r.page_token(), limits_.max_page_size, out->mutable_next_page_token(),
      [&](const storage::ForecastEntry* e) { FillForecast(*e, in_use, out->add_forecasts()); });
}

absl::Status Api::GetForecast(const Caller&, const v1::GetForecastRequest& r, v1::Forecast* out) {
  absl::string_view id = r.name();
  if (!absl::ConsumePrefix(&id, "forecasts/") || id.empty()) {
    return absl::InvalidArgumentError("name must look like forecasts/{forecast_id}");
  }
  const storage::ForecastEntry* e = backend_->snapshot()->catalog->Get(std::string(id));
  if (e == nullptr) return absl::NotFoundError(absl::StrCat("forecast ", id, " not found"));
  FillForecast(*e, backend_->ForecastsInUse(), out);
  return absl::OkStatus();
}

absl::Status Api::ImportForecast(const Caller& c, const v1::ImportForecastRequest& r,
                                 v1::Operation* out) {
  if (!c.admin) return absl::PermissionDeniedError("importing forecasts needs an admin key");
  const std::string data_dir = backend_->options().data_dir;
  ImportRequest req;
  req.source = r.source();
  req.u_var = r.u_var();
  req.v_var = r.v_var();
  for (const auto& [name, value] : r.reader_options()) req.reader_options.emplace_back(name, value);
  std::sort(req.reader_options.begin(), req.reader_options.end());  // a map has no order
  int64_t extra_bytes = 0;
  for (const v1::ImportFile& f : r.extra_files()) {
    if (f.content().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("extra file ", ingest::Quoted(f.filename()), " is empty"));
    }
    extra_bytes += static_cast<int64_t>(f.content().size());
    req.extra_files.emplace_back(f.filename(), &f.content());
  }
  if (extra_bytes > limits_.max_import_bytes) {
    return absl::InvalidArgumentError(
        absl::StrFormat("extra_files have %d bytes, more than --max-import-bytes %d", extra_bytes,
                        limits_.max_import_bytes));
  }
  if (r.input_case() == v1::ImportForecastRequest::kContent) {
    if (r.content().empty()) return absl::InvalidArgumentError("content is empty");
    if (static_cast<int64_t>(r.content().size()) + extra_bytes > limits_.max_import_bytes) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "content has %d bytes (and extra_files %d), more than --max-import-bytes %d",
          r.content().size(), extra_bytes, limits_.max_import_bytes));
    }
    req.filename = r.filename().empty() ? "upload.nc" : r.filename();
    if (absl::Status s = ingest::CheckUploadFileName(req.filename); !s.ok()) return s;
    req.content = &r.content();
  } else if (r.input_case() == v1::ImportForecastRequest::kInboxFile) {
    auto p = ingest::ResolveInboxPath(data_dir, r.inbox_file());
    if (!p.ok()) return p.status();
    req.inbox_path = *p;
    req.filename = r.inbox_file();
  } else {
    return absl::InvalidArgumentError("give content or inbox_file");
  }
  auto id = backend_->Import(std::move(req));
  if (!id.ok()) return id.status();
  auto op = backend_->GetOperation(*id);
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

// ---- Operations ----

absl::Status Api::GetOperation(const Caller& c, const v1::GetOperationRequest& r,
                               v1::Operation* out) {
  const std::string mission = backend_->OperationMission(r.name());
  if (mission.empty() ? !c.admin : !absl::StartsWith(mission, "operators/" + c.operator_id + "/")) {
    return PermissionDenied(r.name());
  }
  auto op = backend_->GetOperation(r.name());
  if (!op.ok()) return op.status();
  *out = *std::move(op);
  return absl::OkStatus();
}

absl::Status Api::ListOperations(const Caller& c, const v1::ListOperationsRequest& r,
                                 v1::ListOperationsResponse* out) {
  if (!r.mission().empty()) {
    if (absl::Status s = CheckOwner(c, "mission", r.mission(), "missions"); !s.ok()) return s;
  }
  std::vector<v1::Operation> visible;
  for (v1::Operation& op : backend_->ListOperations(r.mission())) {
    const std::string mission = backend_->OperationMission(op.name());
    const bool mine =
        mission.empty() ? c.admin : absl::StartsWith(mission, "operators/" + c.operator_id + "/");
    if (mine) visible.push_back(std::move(op));
  }
  return Paginate(visible, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(),
                  [&](const v1::Operation& op) { *out->add_operations() = op; });
}

absl::Status Api::CancelOperation(const Caller& c, const v1::CancelOperationRequest& r,
                                  v1::Operation* out) {
  v1::GetOperationRequest g;
  g.set_name(r.name());
  if (absl::Status s = GetOperation(c, g, out); !s.ok()) return s;
  if (absl::Status s = backend_->CancelOperation(r.name()); !s.ok()) return s;
  return GetOperation(c, g, out);
}

}  // namespace hh::serving
