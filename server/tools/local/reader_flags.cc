#include "server/tools/local/reader_flags.h"

#include <CLI/CLI.hpp>
#include <filesystem>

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
  app->add_option("--v-file", f->v_file,
                  scope + "NEMO C-grid: the file holding v (grid_V) beside the U file given");
  app->add_option("--mesh", f->mesh,
                  scope + "NEMO C-grid: mesh_mask or coordinates file (glamt/gphit, tmask, ...)");
  app->add_option("--mask", f->mask,
                  scope + "land/sea mask FILE[:VAR] (1 = water), or VAR in the forecast file");
  app->add_flag("--roms-barotropic", f->roms_barotropic,
                scope + "ROMS/CROCO: read the depth means ubar/vbar instead of the surface u/v");
}

absl::StatusOr<ReadOptions> ToReadOptions(const ReaderFlags& f) {
  ReadOptions o;
  o.u_var = f.u_var;
  o.v_var = f.v_var;
  o.zero_is_water = f.zero_is_water;
  o.vector_frame = f.vector_frame;
  o.v_file = f.v_file;
  o.mesh_file = f.mesh;
  if (f.roms_barotropic) {
    if (!f.u_var.empty() || !f.v_var.empty()) {
      return absl::InvalidArgumentError(
          "--roms-barotropic names ubar/vbar itself: leave out --u-var/--v-var");
    }
    o.u_var = "ubar";
    o.v_var = "vbar";
  }
  if (!f.mask.empty()) {
    // FILE:VAR, FILE, or VAR of the forecast file (no colon, no file of that name, no '/' and no
    // ".nc": a missing FILE is then reported as missing).
    const size_t colon = f.mask.rfind(':');
    std::string file = colon == std::string::npos ? f.mask : f.mask.substr(0, colon);
    std::string var = colon == std::string::npos ? "" : f.mask.substr(colon + 1);
    const bool looks_like_file = file.find('/') != std::string::npos || file.ends_with(".nc");
    if (colon == std::string::npos && !looks_like_file && !std::filesystem::exists(file)) {
      var = file;
      file.clear();
    }
    if (colon != std::string::npos && var.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("--mask ", f.mask, ": no variable after ':'"));
    }
    o.mask_file = file;
    o.mask_var = var;
  }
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
