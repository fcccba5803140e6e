#include "server/tools/local/reader_flags.h"

#include <CLI/CLI.hpp>

#include "absl/strings/str_cat.h"
#include "server/planning/common/time_util.h"

namespace hh::cli {

void AddReaderFlags(CLI::App* app, ReaderFlags* f, const std::string& scope) {
  app->add_option("--u-var", f->u_var, "name of the eastward current variable");
  app->add_option("--v-var", f->v_var, "name of the northward current variable");
  app->add_option("--vector-frame", f->vector_frame,
                  scope + "u/v frame: auto (from standard_name), east-north, or grid (rotated)");
  app->add_flag("--zero-is-water", f->zero_is_water,
                scope + "u = v = 0 at every time is calm water (default: land, as NEMO writes it)");
  app->add_option("--time-units", f->time_units,
                  scope + "time units to use instead of the file's, e.g. 'hours since 2024-01-01'");
  app->add_option("--time-origin", f->time_origin,
                  scope + "RFC 3339 date replacing the one in the file's time units");
  app->add_option("--valid-time", f->valid_time,
                  scope + "RFC 3339 time of a file without a time axis (a mean: held steady)");
}

absl::StatusOr<ReadOptions> ToReadOptions(const ReaderFlags& f) {
  ReadOptions o;
  o.u_var = f.u_var;
  o.v_var = f.v_var;
  o.zero_is_water = f.zero_is_water;
  o.vector_frame = f.vector_frame;
  if (!f.time_units.empty()) {
    if (absl::Status s = ParseCfTimeUnits(f.time_units).status(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--time-units: ", s.message()));
    }
    o.time_units = f.time_units;
  }
  if (!f.time_origin.empty()) {
    absl::StatusOr<double> t = ParseRfc3339(f.time_origin);
    if (!t.ok())
      return absl::InvalidArgumentError(absl::StrCat("--time-origin: ", t.status().message()));
    o.time_origin_unix_s = *t;
  }
  if (!f.valid_time.empty()) {
    absl::StatusOr<double> t = ParseRfc3339(f.valid_time);
    if (!t.ok())
      return absl::InvalidArgumentError(absl::StrCat("--valid-time: ", t.status().message()));
    o.valid_time_unix_s = *t;
  }
  return o;
}

}  // namespace hh::cli
