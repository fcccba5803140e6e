#include "storage/value_blob.h"

#include <cstdio>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "storage/fs_util.h"

namespace hh::storage {
namespace {

std::string Num(double x) { return absl::StrFormat("%.17g", x); }
double ParseNum(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

}  // namespace

absl::Status WriteValueBlob(const std::string& path, const ValueFunction& vf, const BlobMeta& extra,
                            const WriteFault& fault) {
  if (vf.num_slices() == 0) return absl::InvalidArgumentError("value function has no slices");
  const ValueMeta& m = vf.meta();
  BlobSpec spec;
  spec.kind = BlobKind::kValueFunction;
  spec.grid = vf.grid();
  spec.times_unix_s = vf.times_unix_s();
  spec.fields = {vf.values()};
  spec.mask = vf.obstacle();
  spec.meta = {{"kind", m.kind},
               {"objective", m.objective == Objective::kMaximize ? "maximize" : "minimize"},
               {"target_lon_deg", Num(m.target.lon_deg)},
               {"target_lat_deg", Num(m.target.lat_deg)},
               {"target_radius_m", Num(m.target.radius_m)},
               {"u_max_mps", Num(m.u_max_mps)},
               {"gap_speed_mps", Num(m.gap_speed_mps)},
               {"spatial_scheme", m.spatial_scheme},
               {"time_scheme", m.time_scheme},
               {"cfl", Num(m.cfl)},
               {"forecast_id", m.forecast_id},
               {"created_unix_s", Num(m.created_unix_s)},
               {"discount_tau_s", Num(m.discount_tau_s)},
               {"planning_grid", m.planning_grid}};
  if (m.steady_currents) spec.meta.push_back({"steady_currents", "true"});
  if (!m.obstacles.empty()) spec.meta.push_back({"obstacles", m.obstacles});
  if (m.forecast_box) {
    spec.meta.push_back(
        {"forecast_box_deg",
         absl::StrCat(Num(m.forecast_box->lon_min_deg), ",", Num(m.forecast_box->lon_max_deg), ",",
                      Num(m.forecast_box->lat_min_deg), ",", Num(m.forecast_box->lat_max_deg))});
  }
  spec.meta.insert(spec.meta.end(), extra.begin(), extra.end());
  return WriteBlobFile(path, spec, fault);
}

absl::StatusOr<ValueFunction> ValueFromBlob(std::shared_ptr<const MappedBlob> blob) {
  if (blob->kind() != BlobKind::kValueFunction || blob->num_fields() != 1) {
    return absl::FailedPreconditionError(
        absl::StrFormat("blob %s does not hold a value function", blob->path()));
  }
  ValueMeta m;
  m.kind = blob->MetaValue("kind");
  m.objective =
      blob->MetaValue("objective") == "maximize" ? Objective::kMaximize : Objective::kMinimize;
  m.target.lon_deg = ParseNum(blob->MetaValue("target_lon_deg"));
  m.target.lat_deg = ParseNum(blob->MetaValue("target_lat_deg"));
  m.target.radius_m = ParseNum(blob->MetaValue("target_radius_m"));
  m.u_max_mps = ParseNum(blob->MetaValue("u_max_mps"));
  m.gap_speed_mps = blob->MetaValue("gap_speed_mps").empty()
                        ? m.u_max_mps
                        : ParseNum(blob->MetaValue("gap_speed_mps"));
  m.spatial_scheme = blob->MetaValue("spatial_scheme");
  m.time_scheme = blob->MetaValue("time_scheme");
  m.cfl = ParseNum(blob->MetaValue("cfl"));
  m.forecast_id = blob->MetaValue("forecast_id");
  m.created_unix_s = ParseNum(blob->MetaValue("created_unix_s"));
  m.discount_tau_s = ParseNum(blob->MetaValue("discount_tau_s"));
  m.planning_grid = blob->MetaValue("planning_grid");
  m.steady_currents = blob->MetaValue("steady_currents") == "true";
  m.obstacles = blob->MetaValue("obstacles");
  if (const std::vector<std::string> box = absl::StrSplit(blob->MetaValue("forecast_box_deg"), ',');
      box.size() == 4) {
    m.forecast_box =
        LonLatBox{ParseNum(box[0]), ParseNum(box[1]), ParseNum(box[2]), ParseNum(box[3])};
  }
  const auto times = blob->times_unix_s();
  const auto values = blob->field(0);
  const auto mask = blob->mask();
  const LonLatGrid grid = blob->grid();
  return ValueFunction(grid, std::vector<double>(times.begin(), times.end()), values, mask,
                       std::move(m), std::move(blob));
}

absl::StatusOr<std::string> PublishValueBlob(const std::string& dir, const std::string& file,
                                             const ValueFunction& vf, const BlobMeta& extra,
                                             const WriteFault& fault) {
  return PublishFileDurably(
      dir, file, [&](const std::string& tmp) { return WriteValueBlob(tmp, vf, extra, fault); });
}

absl::StatusOr<ValueFunction> LoadValueBlob(const std::string& path) {
  auto blob = MappedBlob::Open(path);
  if (!blob.ok()) return blob.status();
  return ValueFromBlob(*std::move(blob));
}

}  // namespace hh::storage
