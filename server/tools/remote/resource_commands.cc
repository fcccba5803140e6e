#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/time/time.h"
#include "client/client.h"
#include "google/rpc/status.pb.h"
#include "server/tools/common/cli_errors.h"
#include "server/tools/remote/commands_internal.h"
#include "server/tools/remote/rpc_output.h"

namespace hh::cli {
namespace v1 = ::hitchhike::v1;
using google::protobuf::Timestamp;

int RunMissionsCreate(const ClientCommandsState& st) {
  v1::CreateMissionRequest req;
  if (st.operator_id.empty() || st.mission_id.empty()) {
    return FailMsg("missions create needs --operator and --id");
  }
  req.set_parent(OperatorParent(st.operator_id));
  req.set_mission_id(st.mission_id);
  if (absl::Status s = ParseLonLat("--target", st.target, req.mutable_target()); !s.ok()) {
    return Fail(s);
  }
  if (!(st.target_radius_m > 0) || !std::isfinite(st.target_radius_m)) {
    return FailMsg("--target-radius-m must be > 0");
  }
  if (!(st.u_max_mps > 0) || !std::isfinite(st.u_max_mps)) return FailMsg("--u-max must be > 0");
  req.set_target_radius_m(st.target_radius_m);
  req.set_u_max_mps(st.u_max_mps);
  // Range checks are the server's (INVALID_ARGUMENT); only a non-number is caught here.
  if (!std::isnan(st.min_depth_m)) req.set_min_depth_m(st.min_depth_m);
  if (!std::isfinite(st.safety_margin_km)) return FailMsg("--safety-margin-km must be a number");
  req.set_safety_margin_km(st.safety_margin_km);
  for (const std::string& z : st.zones) req.add_zones(z);
  if (st.objective == "navigation") {
    req.set_objective(v1::Mission::NAVIGATION);
  } else if (st.objective == "growth") {
    req.set_objective(v1::Mission::GROWTH);
  } else {
    return FailMsg("--objective must be navigation or growth");
  }
  if (!st.start_window_start.empty()) {
    if (absl::Status s = ParseTime("--start-window-start", st.start_window_start,
                                   req.mutable_start_window_start());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!st.start_window_end.empty()) {
    if (absl::Status s =
            ParseTime("--start-window-end", st.start_window_end, req.mutable_start_window_end());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (st.wait && !(st.timeout_s > 0)) return FailMsg("--timeout-s must be > 0");
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Mission> m = c.CreateMission(req);
    if (!m.ok()) return FailRpc(m.status());
    if (st.wait) {
      m = c.WaitMission(m->name(), st.timeout_s, st.poll_interval_s);
      if (!m.ok()) return FailRpc(m.status());
    }
    const int rc = st.json ? PrintJson(*m) : (PrintMissionLine(*m), 0);
    if (rc != 0) return rc;
    if (st.wait && m->value_state() == v1::Mission::FAILED) {
      return FailRpc(absl::InternalError(
          absl::StrCat("the value-function solve of ", m->name(), " failed: ", m->value_error())));
    }
    return 0;
  });
}

int RunMissionsList(const ClientCommandsState& st) {
  if (st.operator_id.empty()) return FailMsg("missions list needs --operator");
  v1::ListMissionsRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListMissionsResponse> r = c.ListMissions(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    for (const v1::Mission& m : r->missions()) PrintMissionLine(m);
    if (r->missions().empty()) std::printf("no missions in %s\n", req.parent().c_str());
    return 0;
  });
}

int RunMissionsGet(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Mission> m = c.GetMission(st.name);
    if (!m.ok()) return FailRpc(m.status());
    if (st.json) return PrintJson(*m);
    PrintMissionLine(*m);
    if (!m->obstacles().empty()) std::printf("obstacles: %s\n", m->obstacles().c_str());
    if (m->has_value_provenance())
      std::printf("%s\n", ProvenanceText(m->value_provenance()).c_str());
    return 0;
  });
}

int RunMissionsDelete(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    if (absl::Status s = c.DeleteMission(st.name); !s.ok()) return FailRpc(s);
    if (st.json) return PrintJson(google::protobuf::Empty());
    std::printf("deleted %s\n", st.name.c_str());
    return 0;
  });
}

int RunVesselsRegister(const ClientCommandsState& st) {
  if (st.operator_id.empty() || st.vessel_id.empty() || st.vessel_mission.empty()) {
    return FailMsg("vessels register needs --operator, --id and --mission");
  }
  if (!(st.vessel_u_max_mps >= 0)) return FailMsg("--u-max must be >= 0");
  v1::RegisterVesselRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  req.set_vessel_id(st.vessel_id);
  req.set_mission(st.vessel_mission);
  req.set_u_max_mps(st.vessel_u_max_mps);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Vessel> v = c.RegisterVessel(req);
    if (!v.ok()) return FailRpc(v.status());
    if (st.json) return PrintJson(*v);
    PrintVesselLine(*v);
    return 0;
  });
}

int RunVesselsReport(const ClientCommandsState& st) {
  v1::ReportPositionRequest req;
  if (!st.sbd_file.empty()) {
    if (!st.report_vessel.empty() || !std::isnan(st.report_lon_deg) ||
        !std::isnan(st.report_lat_deg) || !st.report_time.empty()) {
      return FailMsg("vessels report takes either --sbd-file or --vessel/--lon/--lat/--time");
    }
    if (st.operator_id.empty()) return FailMsg("vessels report --sbd-file needs --operator");
    absl::StatusOr<std::string> bytes = ReadFile(st.sbd_file);
    if (!bytes.ok()) return Fail(bytes.status());
    req.set_sbd_message(*bytes);
    req.set_parent(OperatorParent(st.operator_id));
  } else {
    if (st.report_vessel.empty()) return FailMsg("vessels report needs --vessel or --sbd-file");
    req.set_name(st.report_vessel);
    PointArgs p{"", st.report_lon_deg, st.report_lat_deg, st.report_time};
    if (absl::Status s = FillPoint(p, "vessels report", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
    if (!std::isnan(st.sog_mps)) req.set_sog_mps(st.sog_mps);
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ReportPositionResponse> r = c.ReportPosition(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    std::printf("%d fix(es) accepted%s\n", r->fixes_accepted(),
                r->duplicate() ? " (duplicate, nothing stored)" : "");
    PrintVesselLine(r->vessel());
    return 0;
  });
}

int RunVesselsList(const ClientCommandsState& st) {
  if (st.operator_id.empty()) return FailMsg("vessels list needs --operator");
  v1::ListVesselsRequest req;
  req.set_parent(OperatorParent(st.operator_id));
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListVesselsResponse> r = c.ListVessels(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    for (const v1::Vessel& v : r->vessels()) PrintVesselLine(v);
    if (r->vessels().empty()) std::printf("no vessels in %s\n", req.parent().c_str());
    return 0;
  });
}

int RunVesselsGet(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Vessel> v = c.GetVessel(st.name);
    if (!v.ok()) return FailRpc(v.status());
    if (st.json) return PrintJson(*v);
    PrintVesselLine(*v);
    return 0;
  });
}

int RunVesselsDelete(const ClientCommandsState& st) {
  return WithClient(st, [&](client::Client& c) {
    if (absl::Status s = c.DeleteVessel(st.name); !s.ok()) return FailRpc(s);
    if (st.json) return PrintJson(google::protobuf::Empty());
    std::printf("deleted %s\n", st.name.c_str());
    return 0;
  });
}

int RunVesselsRetract(const ClientCommandsState& st) {
  google::protobuf::Timestamp t;
  if (absl::Status s = ParseTime("--time", st.retract_time, &t); !s.ok()) return Fail(s);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Vessel> v = c.RetractFix(st.name, t);
    if (!v.ok()) return FailRpc(v.status());
    if (st.json) return PrintJson(*v);
    PrintVesselLine(*v);
    return 0;
  });
}

int RunRemoteForecastsList(const ClientCommandsState& st, bool json) {
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ListForecastsResponse> r = c.ListForecasts(v1::ListForecastsRequest());
    if (!r.ok()) return FailRpc(r.status());
    if (json) return PrintJson(*r);
    for (const v1::Forecast& f : r->forecasts()) PrintForecastLine(f);
    if (r->forecasts().empty()) std::printf("no forecasts on %s\n", c.options().server.c_str());
    return 0;
  });
}

int RunForecastsImport(const ClientCommandsState& st, const ForecastsArgs& fca) {
  v1::ImportForecastRequest req;
  const std::string file = st.import_file.empty() ? fca.id : st.import_file;
  if (file.empty() == st.import_inbox_file.empty()) {
    return FailMsg("forecasts import needs exactly one of --file FILE or --inbox-file NAME");
  }
  if (!file.empty()) {
    absl::StatusOr<std::string> bytes = ReadFile(file);
    if (!bytes.ok()) return Fail(bytes.status());
    req.set_content(*std::move(bytes));
    // The server keeps upload names to 1-255 bytes of [A-Za-z0-9._+-], not starting with '.'
    // (docs/api.md): send the file's own name made to fit.
    std::string name = std::filesystem::path(file).filename().string();
    for (char& ch : name) {
      if (!absl::ascii_isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' &&
          ch != '-' && ch != '+') {
        ch = '_';
      }
    }
    while (!name.empty() && name.front() == '.') name.erase(0, 1);
    if (name.size() > 255) name.erase(0, name.size() - 255);  // keep the extension
    req.set_filename(name.empty() ? "upload.nc" : name);
  } else {
    req.set_inbox_file(st.import_inbox_file);
  }
  for (const std::string& kv : st.import_options) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      return FailMsg("--option " + kv + ": give NAME=VALUE (e.g. vector-frame=grid)");
    }
    const std::string name = kv.substr(0, eq);
    std::string value = kv.substr(eq + 1);
    const bool file_option = name == "v-file" || name == "mesh" || name == "mask";
    if (file_option && !file.empty()) {
      // A local file (mask: the FILE of FILE:VAR) goes up with the import, named by its base name.
      const size_t colon = name == "mask" ? value.rfind(':') : std::string::npos;
      const std::string path = colon == std::string::npos ? value : value.substr(0, colon);
      if (std::filesystem::is_regular_file(path)) {
        const std::string base = std::filesystem::path(path).filename().string();
        bool have = false;
        for (const v1::ImportFile& f : req.extra_files()) have = have || f.filename() == base;
        if (!have) {
          absl::StatusOr<std::string> bytes = ReadFile(path);
          if (!bytes.ok()) return Fail(bytes.status());
          v1::ImportFile* f = req.add_extra_files();
          f->set_filename(base);
          f->set_content(*std::move(bytes));
        }
        value = colon == std::string::npos ? base : base + value.substr(colon);
      }
    }
    if (req.reader_options().contains(name)) return FailMsg("--option " + name + " given twice");
    (*req.mutable_reader_options())[name] = value;
  }
  req.set_source(st.import_source);
  req.set_u_var(st.import_u_var);
  req.set_v_var(st.import_v_var);
  if (st.import_wait && !(st.import_timeout_s > 0)) return FailMsg("--timeout-s must be > 0");
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::Operation> op = c.ImportForecast(req);
    if (!op.ok()) return FailRpc(op.status());
    if (!st.import_wait) {
      if (fca.json) return PrintJson(*op);
      std::printf("import %s: %s\n", op->done() ? "done" : "started", op->name().c_str());
      return 0;
    }
    if (!op->done()) {
      op = c.WaitOperation(op->name(), st.import_timeout_s, st.poll_interval_s);
      if (!op.ok()) return FailRpc(op.status());
    }
    if (op->has_error()) {
      return FailRpc(
          absl::Status(static_cast<absl::StatusCode>(op->error().code()), op->error().message()));
    }
    v1::ImportForecastResponse r;
    if (!op->response().UnpackTo(&r)) {
      return FailRpc(absl::InternalError(
          absl::StrCat("operation ", op->name(), " has no ImportForecastResponse")));
    }
    if (fca.json) return PrintJson(r);
    PrintForecastLine(r.forecast());
    if (r.already_present()) std::printf("(already catalogued; nothing new stored)\n");
    return 0;
  });
}

}  // namespace hh::cli
