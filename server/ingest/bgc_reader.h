// ReadBgcFields: sea temperature, nitrate and phosphate from CMEMS-style biogeochemistry and
// physics NetCDF files (monthly or daily means, one or more files), as the growth model's inputs
// (server/planning/growth).
//
// Contract:
// - Variables, each optional, found by exact name, then name ignoring case, then standard_name:
//   temperature `thetao` (also votemper, temp, temperature, sst, analysed_sst;
//   sea_water_potential_temperature, sea_water_temperature, sea_water_conservative_temperature,
//   sea_surface_temperature), nitrate `no3` (nitrate; mole_concentration_of_nitrate_in_sea_water),
//   phosphate `po4` (phosphate; mole_concentration_of_phosphate_in_sea_water). Explicit names in
//   the options win (MISSING_VARIABLE if absent).
// - Dimensions (time, [depth,] lat, lon) on a regular lon/lat grid, any order; the level nearest
//   the surface is read. Packed values are decoded (scale_factor/add_offset); _FillValue,
//   missing_value and NaN become NaN (no data). Rows run south to north (flipped if needed).
// - Units: temperature in deg C (degrees_C, degC, celsius, C) or kelvin (K, kelvin, degK:
//   converted); nutrients in mmol m-3 (mmol m-3, mmol/m3, mmol m**-3, umol/l, micromol/l, 1e-3 mol
//   m-3: all the same number) or mol m-3 (times 1000). Missing units are taken as the usual ones
//   and noted; others are UNKNOWN_UNITS. Decoded values outside -5..45 deg C or -1..100 mmol m-3
//   are UNKNOWN_UNITS too (a wrong unit, or unpacked garbage).
// - Several files: a variable's time slices are concatenated in time order; they must be on one
//   grid (GRID_MISMATCH) with distinct times (DUPLICATE_TIME). Different variables may sit on
//   different grids (a 1/12 deg physics file beside a 1/4 deg biogeochemistry file).
// - Fails with MISSING_VARIABLE when no file holds any of the three; otherwise a variable found
//   nowhere is absent from the result and `notes` says so (the growth field then uses its
//   climatology, growth_field.h). Errors carry an IngestReason (errors.h).
#ifndef HITCHHIKE_SERVER_INGEST_BGC_READER_H_
#define HITCHHIKE_SERVER_INGEST_BGC_READER_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/ingest/reader.h"
#include "server/planning/flow/scalar_field.h"

namespace hh::ingest {

struct BgcReadOptions {
  std::string temperature_var = "", nitrate_var = "", phosphate_var = "";
  // Time overrides, limits and deadline as for currents (reader.h); the velocity fields unused.
  ReadOptions read;
};

struct BgcFields {
  std::optional<ScalarField> temperature_c;
  std::optional<ScalarField> nitrate_mmolpm3;
  std::optional<ScalarField> phosphate_mmolpm3;
  std::string product;             // the first file's product name
  std::vector<std::string> notes;  // absent variables, assumed units
};

absl::StatusOr<BgcFields> ReadBgcFields(const std::vector<std::string>& paths,
                                        const BgcReadOptions& options = {});

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_BGC_READER_H_
