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

int RunHeading(const ClientCommandsState& st) {
  v1::ComputeHeadingRequest req;
  const PointArgs& p = st.heading_point;
  if (p.mission.empty() == st.heading_vessel.empty()) {
    return FailMsg("heading needs exactly one of --mission or --vessel");
  }
  if (!p.mission.empty()) {
    req.set_mission(p.mission);
    if (absl::Status s =
            FillPoint(p, "heading --mission", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
  } else {
    if (!std::isnan(p.lon_deg) || !std::isnan(p.lat_deg)) {
      return FailMsg("heading --vessel takes no --lon/--lat (it uses the last reported fix)");
    }
    req.set_vessel(st.heading_vessel);
    if (!p.time.empty()) {
      if (absl::Status s = ParseTime("--time", p.time, req.mutable_time()); !s.ok()) {
        return Fail(s);
      }
    }
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::HeadingAnswer> a = c.ComputeHeading(req);
    if (!a.ok()) return FailRpc(a.status());
    if (st.json) return PrintJson(*a);
    std::printf("%s\n%s\n", AnswerText(*a).c_str(), ProvenanceText(a->provenance()).c_str());
    return 0;
  });
}

int RunTtr(const ClientCommandsState& st) {
  v1::TimeToReachRequest req;
  const PointArgs& p = st.ttr_point;
  if (p.mission.empty()) return FailMsg("ttr needs --mission");
  req.set_mission(p.mission);
  if (absl::Status s = FillPoint(p, "ttr", req.mutable_position(), req.mutable_time()); !s.ok()) {
    return Fail(s);
  }
  if (!st.window_start.empty()) {
    if (absl::Status s = ParseTime("--window-start", st.window_start, req.mutable_window_start());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!st.window_end.empty()) {
    if (absl::Status s = ParseTime("--window-end", st.window_end, req.mutable_window_end());
        !s.ok()) {
      return Fail(s);
    }
  }
  if (!(st.window_step_s >= 0)) return FailMsg("--window-step-s must be >= 0");
  req.set_window_step_s(st.window_step_s);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::TimeToReachResponse> r = c.GetTimeToReach(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    std::printf("%s\n%s\n", AnswerText(r->answer()).c_str(),
                ProvenanceText(r->provenance()).c_str());
    if (r->window_size() > 0) std::printf("%-24s %10s  %s\n", "start", "ttr_h", "arrival");
    for (const v1::TtrSample& w : r->window()) {
      std::printf("%-24s %10s  %s\n", TimeText(w.start_time()).c_str(),
                  w.reachable() ? absl::StrFormat("%.2f", w.ttr_s() / 3600).c_str() : "-",
                  w.reachable() ? TimeText(w.arrival_time()).c_str() : "unreachable");
    }
    return 0;
  });
}

int RunRisk(const ClientCommandsState& st) {
  v1::StrandingRiskRequest req;
  const PointArgs& p = st.risk_point;
  if (p.mission.empty() == st.risk_vessel.empty()) {
    return FailMsg("risk needs exactly one of --vessel or --mission");
  }
  if (!p.mission.empty()) {
    req.set_mission(p.mission);
    if (absl::Status s = FillPoint(p, "risk --mission", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
  } else {
    req.set_vessel(st.risk_vessel);
    if (!p.time.empty()) {
      if (absl::Status s = ParseTime("--time", p.time, req.mutable_time()); !s.ok()) {
        return Fail(s);
      }
    }
  }
  if (st.risk_policy == "floating") {
    req.set_policy(v1::StrandingRiskRequest::FLOATING);
  } else if (st.risk_policy == "closed-loop") {
    req.set_policy(v1::StrandingRiskRequest::CLOSED_LOOP);
  } else {
    return FailMsg("--policy must be closed-loop or floating");
  }
  if (!(st.risk_horizon_hours >= 0) || st.risk_members < 0) {
    return FailMsg("--horizon-hours and --members must be >= 0");
  }
  req.set_horizon_hours(st.risk_horizon_hours);
  req.set_members(st.risk_members);
  if (st.risk_source == "ensemble") {
    req.set_source(v1::StrandingRiskRequest::ENSEMBLE);
  } else if (st.risk_source == "map") {
    req.set_source(v1::StrandingRiskRequest::REGIONAL_MAP);
  } else if (st.risk_source != "auto") {
    return FailMsg("--source must be auto, ensemble or map");
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::StrandingRisk> r = c.GetStrandingRisk(req);
    if (!r.ok()) return FailRpc(r.status());
    if (st.json) return PrintJson(*r);
    auto hours = [](bool has, double s) {
      return has ? absl::StrFormat("%.1f h", s / 3600) : std::string("beyond the horizon");
    };
    if (r->already_stranded()) std::printf("already stranded\n");
    std::printf("risk %s%s\n", v1::StrandingRisk::Level_Name(r->risk_level()).c_str(),
                r->cached() ? " (cached)" : "");
    std::printf("P(strand within %.0f h, %s): %.1f %% (95 %% %.1f-%.1f %%), %d of %d members\n",
                r->horizon_hours(), r->policy().c_str(), 100 * r->probability(),
                100 * r->probability_low(), 100 * r->probability_high(), r->stranded_members(),
                r->members());
    std::printf("forecast track strands: %s\n",
                hours(r->has_forecast_time_to_strand_s(), r->forecast_time_to_strand_s()).c_str());
    std::printf("time to strand p10 / p50 / p90: %s / %s / %s\n",
                hours(r->has_time_to_strand_p10_s(), r->time_to_strand_p10_s()).c_str(),
                hours(r->has_time_to_strand_p50_s(), r->time_to_strand_p50_s()).c_str(),
                hours(r->has_time_to_strand_p90_s(), r->time_to_strand_p90_s()).c_str());
    if (r->has_nearest_obstacle_km()) {
      std::printf("nearest obstacle: %.1f km at %.0f deg\n", r->nearest_obstacle_km(),
                  r->nearest_obstacle_bearing_deg());
    }
    if (r->source() == "regional-map") {
      std::printf("from the regional risk map (cell %.3f, %.3f; start %s)\n",
                  r->risk_map_cell().lon_deg(), r->risk_map_cell().lat_deg(),
                  TimeText(r->risk_map_start()).c_str());
    }
    std::printf("errors: %s\n%s\n", r->error_model().c_str(),
                ProvenanceText(r->provenance()).c_str());
    return 0;
  });
}

int RunSchedule(const ClientCommandsState& st) {
  v1::HeadingScheduleRequest req;
  const PointArgs& p = st.schedule_point;
  if (p.mission.empty() == st.schedule_vessel.empty()) {
    return FailMsg("schedule needs exactly one of --vessel or --mission");
  }
  if (!p.mission.empty()) {
    req.set_mission(p.mission);
    if (absl::Status s =
            FillPoint(p, "schedule --mission", req.mutable_position(), req.mutable_time());
        !s.ok()) {
      return Fail(s);
    }
  } else {
    req.set_vessel(st.schedule_vessel);
    if (!p.time.empty()) {
      if (absl::Status s = ParseTime("--time", p.time, req.mutable_time()); !s.ok()) {
        return Fail(s);
      }
    }
  }
  if (!(st.horizon_hours >= 0) || !(st.step_s >= 0)) {
    return FailMsg("--horizon-hours and --step-s must be >= 0");
  }
  req.set_horizon_s(st.horizon_hours * 3600);
  req.set_step_s(st.step_s);
  if (st.fallback == "hold") {
    req.set_fallback(v1::HeadingScheduleRequest::HOLD_HEADING);
  } else if (st.fallback == "drift") {
    req.set_fallback(v1::HeadingScheduleRequest::DRIFT);
  } else if (!st.fallback.empty()) {
    return FailMsg("--fallback must be hold or drift");
  }
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::HeadingSchedule> r = c.GetHeadingSchedule(req);
    if (!r.ok()) return FailRpc(r.status());
    if (!st.sbd_out.empty()) {
      if (absl::Status s = WriteFile(st.sbd_out, r->sbd_message()); !s.ok()) return Fail(s);
    }
    if (st.json) return PrintJson(*r);
    std::printf("%-24s %8s %7s %10s %10s\n", "time", "heading", "thrust", "lon", "lat");
    for (const v1::ScheduleStep& s : r->steps()) {
      std::printf("%-24s %8.1f %7.2f %10.4f %10.4f\n", TimeText(s.time()).c_str(), s.heading_deg(),
                  s.thrust_fraction(), s.predicted_position().lon_deg(),
                  s.predicted_position().lat_deg());
    }
    std::printf("expires %s, then %s; %s; sequence %u\n%s\n", TimeText(r->expiry_time()).c_str(),
                v1::HeadingScheduleRequest::Fallback_Name(r->fallback()).c_str(),
                r->reachable() ? ("ttr " + HoursText(r->ttr_s())).c_str() : "unreachable",
                r->sequence(), ProvenanceText(r->provenance()).c_str());
    if (r->has_risk()) {
      std::printf("stranding risk %s: %.1f %% within %.0f h\n",
                  v1::StrandingRisk::Level_Name(r->risk().risk_level()).c_str(),
                  100 * r->risk().probability(), r->risk().horizon_hours());
    }
    if (!st.sbd_out.empty()) {
      std::printf("wrote %zu SBD bytes to %s\n", r->sbd_message().size(), st.sbd_out.c_str());
    }
    return 0;
  });
}

int RunExport(const ClientCommandsState& st) {
  v1::ExportValueRequest req;
  if (st.export_mission.empty() || st.export_out.empty()) {
    return FailMsg("export needs --mission and --out");
  }
  req.set_mission(st.export_mission);
  if (st.export_format == "netcdf") {
    req.set_format(v1::ExportValueRequest::NETCDF);
  } else if (st.export_format == "geojson") {
    req.set_format(v1::ExportValueRequest::GEOJSON);
  } else {
    return FailMsg("--format must be netcdf or geojson");
  }
  if (!st.export_time.empty()) {
    if (absl::Status s = ParseTime("--time", st.export_time, req.mutable_time()); !s.ok()) {
      return Fail(s);
    }
  }
  if (!(st.isochrone_hours >= 0)) return FailMsg("--isochrone-hours must be >= 0");
  req.set_isochrone_interval_s(st.isochrone_hours * 3600);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ExportValueResponse> r = c.ExportValue(req);
    if (!r.ok()) return FailRpc(r.status());
    if (absl::Status s = WriteFile(st.export_out, r->data()); !s.ok()) return Fail(s);
    const size_t bytes = r->data().size();
    if (st.json) {
      r->clear_data();  // written to --out; the JSON would carry it base64-encoded
      return PrintJson(*r);
    }
    std::printf("wrote %zu bytes (%s) to %s\n%s\n", bytes, r->content_type().c_str(),
                st.export_out.c_str(), ProvenanceText(r->provenance()).c_str());
    return 0;
  });
}

int RunRiskMap(const ClientCommandsState& st) {
  v1::ExportRiskMapRequest req;
  req.set_mission(st.risk_map_mission);
  if (st.risk_map_format == "netcdf") {
    req.set_format(v1::ExportRiskMapRequest::NETCDF);
  } else if (st.risk_map_format == "geojson") {
    req.set_format(v1::ExportRiskMapRequest::GEOJSON);
  } else {
    return FailMsg("--format must be netcdf or geojson");
  }
  if (!st.risk_map_time.empty()) {
    if (absl::Status s = ParseTime("--time", st.risk_map_time, req.mutable_time()); !s.ok()) {
      return Fail(s);
    }
  }
  if (!(st.risk_map_horizon_hours >= 0)) return FailMsg("--horizon-hours must be >= 0");
  req.set_horizon_hours(st.risk_map_horizon_hours);
  for (double l : st.risk_map_levels) req.add_levels(l);
  return WithClient(st, [&](client::Client& c) {
    absl::StatusOr<v1::ExportRiskMapResponse> r = c.ExportRiskMap(req);
    if (!r.ok()) return FailRpc(r.status());
    if (absl::Status s = WriteFile(st.risk_map_out, r->data()); !s.ok()) return Fail(s);
    const size_t bytes = r->data().size();
    if (st.json) {
      r->clear_data();  // written to --out
      return PrintJson(*r);
    }
    std::printf(
        "wrote %zu bytes (%s) to %s\n%d starts, %d horizons, %d members, %.3g deg cells\n%s\n",
        bytes, r->content_type().c_str(), st.risk_map_out.c_str(), r->map().starts_size(),
        r->map().horizon_hours_size(), r->map().members(), r->map().spacing_deg(),
        ProvenanceText(r->provenance()).c_str());
    return 0;
  });
}

}  // namespace hh::cli
