// The synthetic ocean's biogeochemistry: plausible surface temperature, nitrate and phosphate
// with nutrient-rich upwelling zones, written in the Copernicus Marine layouts that the ingest
// reader (server/ingest/bgc_reader.h) reads, so that growth planning runs end to end on synthetic
// data.
//
// Contract:
// - Fields on the grid [lon0, lon1] x [lat0, lat1] every resolution_deg (as synthetic_ocean.h);
//   monthly means (time stamps mid-month, as CMEMS monthly products) or daily means (12Z).
// - Temperature: a zonal profile 2 + 26 cos^2(1.1 lat) deg C (28 at the equator, ~6 at 60 N/S),
//   a seasonal cycle of +-2.5 deg C (warmest mid-August in the north, mid-February in the south,
//   fading to 0 at the equator), minus up to 3.5 deg C inside the upwelling zones, plus smooth
//   noise of about 0.3 deg C.
// - Nutrients: the growth model's zonal climatology (server/planning/growth/climatology.h) plus
//   upwelling zones: Gaussian blobs of radius 60-200 km, seeded positions inside the box, adding
//   6-14 mmol m-3 of nitrate at their centre and phosphate in the Redfield ratio (NO3:PO4 = 16),
//   scaled by a season factor from 0.5 (January) to 1 (July); smooth multiplicative noise of about
//   10 %.
// - Land (land_mask, 1 = land, on the same grid) is fill (NaN) in every field.
// - Files (WriteCmemsBgcFiles): a physics file with `thetao` packed as short (scale_factor
//   7.32444e-4, add_offset 21, _FillValue -32767, as the GLO PHY monthly product) and a
//   biogeochemistry file with `no3` and `po4` as float with NaN fill, units mmol m-3 and the CF
//   standard names (as GLOBAL_ANALYSISFORECAST_BGC_001_028); both NetCDF-4, dims (time, depth = 1,
//   latitude, longitude), time double "hours since 1950-01-01".
// - Pure function of the options: the same options give identical fields and files.
#ifndef HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_BGC_H_
#define HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_BGC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/flow/scalar_field.h"

namespace hh {

struct SynthBgcOptions {
  double lon0_deg = -90, lat0_deg = 22, lon1_deg = -85, lat1_deg = 26;
  double resolution_deg = 0.25;
  double start_unix_s = 1704067200;  // 2024-01-01T00:00:00Z
  int steps = 3;                     // months (monthly) or days
  bool monthly = true;
  uint64_t seed = 1;
  int upwelling_zones = 3;
  std::vector<uint8_t> land_mask;  // optional, on the grid
};

struct UpwellingZone {
  double lon_deg = 0, lat_deg = 0, radius_km = 0;
  double nitrate_mmolpm3 = 0;  // added at the centre
};

struct SynthBgc {
  ScalarField temperature_c;
  ScalarField nitrate_mmolpm3;
  ScalarField phosphate_mmolpm3;
  std::vector<UpwellingZone> zones;
};

absl::StatusOr<SynthBgc> SynthesizeBgc(const SynthBgcOptions& options);

// The two files of one period: `phy_path` (thetao) and `bgc_path` (no3, po4).
absl::Status WriteCmemsBgcFiles(const SynthBgc& bgc, const std::string& phy_path,
                                const std::string& bgc_path, const std::string& title);

// SynthesizeBgc, then one physics and one biogeochemistry file per time step under out_dir/bgc/:
// cmems_synth_phy_<YYYYMM>.nc and cmems_synth_bgc_<YYYYMM>.nc (monthly) or ..._<YYYYMMDD>.nc
// (daily). Returns the paths relative to out_dir in time order, each step's phy file first.
absl::StatusOr<std::vector<std::string>> WriteSyntheticBgc(const SynthBgcOptions& options,
                                                           const std::string& out_dir);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_SIM_SYNTH_SYNTH_BGC_H_
