// Api (api.h): the forecast RPCs (list, get, import) and the operation RPCs.
#include <unistd.h>

#include <fstream>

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
using api_internal::StagingPath;

namespace {

void FillForecast(const storage::ForecastEntry& e, v1::Forecast* f) {
  f->set_name("forecasts/" + e.id);
  f->set_forecast_id(e.id);
  f->set_source(e.source);
  f->set_product(e.product);
  *f->mutable_issue_time() = FromUnixSeconds(e.issue_unix_s);
  *f->mutable_start_time() = FromUnixSeconds(e.valid_start_unix_s);
  *f->mutable_end_time() = FromUnixSeconds(e.valid_end_unix_s);
  f->set_lon_min_deg(e.lon_min_deg);
  f->set_lon_max_deg(e.lon_max_deg);
  f->set_lat_min_deg(e.lat_min_deg);
  f->set_lat_max_deg(e.lat_max_deg);
  f->set_nlon(e.nlon);
  f->set_nlat(e.nlat);
  f->set_num_times(e.num_times);
  f->set_blob_bytes(e.blob_bytes);
  f->set_pinned(e.pinned);
  *f->mutable_ingest_time() = FromUnixSeconds(e.ingested_unix_s);
  for (const std::string& file : e.files) f->add_files(file);
}

}  // namespace

// ---- Forecasts ----

absl::Status Api::ListForecasts(const Caller&, const v1::ListForecastsRequest& r,
                                v1::ListForecastsResponse* out) {
  auto snap = backend_->snapshot();
  std::vector<const storage::ForecastEntry*> entries;
  for (const storage::ForecastEntry& e : snap->catalog->entries()) {
    if (r.source().empty() || e.source == r.source()) entries.push_back(&e);
  }
  return Paginate(entries, r.page_size(), r.page_token(), limits_.max_page_size,
                  out->mutable_next_page_token(),
                  [&](const storage::ForecastEntry* e) { FillForecast(*e, out->add_forecasts()); });
}

absl::Status Api::GetForecast(const Caller&, const v1::GetForecastRequest& r, v1::Forecast* out) {
  absl::string_view id = r.name();
  if (!absl::ConsumePrefix(&id, "forecasts/") || id.empty()) {
    return absl::InvalidArgumentError("name must look like forecasts/{forecast_id}");
  }
  const storage::ForecastEntry* e = backend_->snapshot()->catalog->Get(std::string(id));
  if (e == nullptr) return absl::NotFoundError(absl::StrCat("forecast ", id, " not found"));
  FillForecast(*e, out);
  return absl::OkStatus();
}

absl::Status Api::ImportForecast(const Caller& c, const v1::ImportForecastRequest& r,
                                 v1::Operation* out) {
  if (!c.admin) return absl::PermissionDeniedError("importing forecasts needs an admin key");
  const std::string data_dir = backend_->options().data_dir;
  std::string path;
  std::string filename;
  bool remove_after = false;
  if (r.input_case() == v1::ImportForecastRequest::kContent) {
    if (r.content().empty()) return absl::InvalidArgumentError("content is empty");
    if (static_cast<int64_t>(r.content().size()) > limits_.max_import_bytes) {
      return absl::InvalidArgumentError(
          absl::StrFormat("content has %d bytes, more than --max-import-bytes %d",
                          r.content().size(), limits_.max_import_bytes));
    }
    filename = r.filename().empty() ? "upload.nc" : r.filename();
    if (filename.find('/') != std::string::npos || filename.front() == '.') {
      return absl::InvalidArgumentError("filename must be a plain file name");
    }
    // Uploads are staged outside the inbox so the inbox watcher never sees a partial file.
    path = StagingPath(data_dir, filename);
    std::ofstream f(path, std::ios::binary);
    f.write(r.content().data(), static_cast<std::streamsize>(r.content().size()));
    if (!f.good()) return absl::InternalError("cannot stage the upload as " + path);
    remove_after = true;
  } else if (r.input_case() == v1::ImportForecastRequest::kInboxFile) {
    auto p = ingest::ResolveInboxPath(data_dir, r.inbox_file());
    if (!p.ok()) return p.status();
    path = *p;
    filename = r.inbox_file();
  } else {
    return absl::InvalidArgumentError("give content or inbox_file");
  }
  Backend* b = backend_;
  const std::string source = r.source(), u = r.u_var(), v = r.v_var();
  auto id = backend_->SubmitImport(
      filename,
      [b, path, source, u, v, remove_after]() -> absl::StatusOr<v1::ImportForecastResponse> {
        auto res = b->IngestFiles({path}, source, u, v);
        if (remove_after) ::unlink(path.c_str());
        if (!res.ok()) return res.status();
        v1::ImportForecastResponse resp;
        resp.set_already_present(res->already_present);
        if (const storage::ForecastEntry* e = b->snapshot()->catalog->Get(res->id)) {
          FillForecast(*e, resp.mutable_forecast());
        }
        return resp;
      });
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
