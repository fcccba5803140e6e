#include "server/sim/synth/synth_bgc.h"

#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/time/civil_time.h"
#include "absl/time/time.h"
#include "server/planning/common/time_util.h"
#include "server/planning/geo/lonlat_grid.h"
#include "server/planning/geo/sphere.h"
#include "server/planning/growth/climatology.h"
#include "server/sim/synth/random.h"

namespace hh {
namespace {

#define BGC_TRY(call)                                                                          \
  do {                                                                                         \
    const int rc_ = (call);                                                                    \
    if (rc_ != NC_NOERR) {                                                                     \
      return absl::InternalError(absl::StrCat("cannot write ", path, ": ", nc_strerror(rc_))); \
    }                                                                                          \
  } while (0)

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr double kHours1950 = -631152000;  // 1950-01-01T00:00:00Z in unix seconds

// A smooth random field in [-1, 1]: a few plane waves with wavelengths of 200-800 km.
struct Waves {
  double kx[4], ky[4], ph[4];
};
Waves MakeWaves(synth::Rng& rng) {
  Waves w;
  for (int q = 0; q < 4; ++q) {
    const double lambda_deg = rng.Uniform(2.0, 7.0), dir = rng.Uniform(0, 2 * kPi);
    w.kx[q] = 2 * kPi / lambda_deg * std::cos(dir);
    w.ky[q] = 2 * kPi / lambda_deg * std::sin(dir);
    w.ph[q] = rng.Uniform(0, 2 * kPi);
  }
  return w;
}
double WaveAt(const Waves& w, double lon, double lat, double phase) {
  double s = 0;
  for (int q = 0; q < 4; ++q) s += std::sin(w.kx[q] * lon + w.ky[q] * lat + w.ph[q] + phase);
  return 0.5 * s / 2.0;
}

int PutText(int ncid, int var, const char* name, const std::string& value) {
  return nc_put_att_text(ncid, var, name, value.size(), value.c_str());
}

}  // namespace

absl::StatusOr<SynthBgc> SynthesizeBgc(const SynthBgcOptions& o) {
  if (!(o.resolution_deg > 0) || !(o.lon1_deg > o.lon0_deg) || !(o.lat1_deg > o.lat0_deg)) {
    return absl::InvalidArgumentError("synthetic BGC: empty box or non-positive resolution");
  }
  if (o.steps < 1) return absl::InvalidArgumentError("synthetic BGC: need at least one step");
  if (o.upwelling_zones < 0) return absl::InvalidArgumentError("synthetic BGC: zones < 0");
  const int nlon =
      static_cast<int>(std::floor((o.lon1_deg - o.lon0_deg) / o.resolution_deg + 1e-6)) + 1;
  const int nlat =
      static_cast<int>(std::floor((o.lat1_deg - o.lat0_deg) / o.resolution_deg + 1e-6)) + 1;
  absl::StatusOr<LonLatGrid> grid =
      LonLatGrid::Create(o.lon0_deg, o.lat0_deg, o.resolution_deg, o.resolution_deg, nlon, nlat);
  if (!grid.ok()) return grid.status();
  if (!o.land_mask.empty() && o.land_mask.size() != grid->size()) {
    return absl::InvalidArgumentError("synthetic BGC: the land mask does not match the grid");
  }
  synth::Rng rng(synth::MixSeed(o.seed, 0xB6C));
  SynthBgc out;
  const double w_lon = o.lon1_deg - o.lon0_deg, w_lat = o.lat1_deg - o.lat0_deg;
  for (int z = 0; z < o.upwelling_zones; ++z) {
    UpwellingZone u;
    u.lon_deg = o.lon0_deg + w_lon * rng.Uniform(0.1, 0.9);
    u.lat_deg = o.lat0_deg + w_lat * rng.Uniform(0.1, 0.9);
    u.radius_km = rng.Uniform(60, 200);
    u.nitrate_mmolpm3 = rng.Uniform(6, 14);
    out.zones.push_back(u);
  }
  const Waves tnoise = MakeWaves(rng), nnoise = MakeWaves(rng);
  // Times: mid-month or 12Z.
  std::vector<double> times;
  const absl::CivilSecond start = absl::ToCivilSecond(
      absl::FromUnixSeconds(static_cast<int64_t>(o.start_unix_s)), absl::UTCTimeZone());
  for (int k = 0; k < o.steps; ++k) {
    if (o.monthly) {
      const absl::CivilMonth m = absl::CivilMonth(start) + k;
      const double a = absl::ToUnixSeconds(absl::FromCivil(m, absl::UTCTimeZone()));
      const double b = absl::ToUnixSeconds(absl::FromCivil(m + 1, absl::UTCTimeZone()));
      times.push_back(0.5 * (a + b));
    } else {
      times.push_back(std::floor(o.start_unix_s / 86400.0) * 86400.0 + k * 86400.0 + 43200.0);
    }
  }
  const size_t n = grid->size();
  std::vector<float> temp(n * times.size()), no3(n * times.size()), po4(n * times.size());
  for (size_t k = 0; k < times.size(); ++k) {
    const double doy = std::fmod((times[k] - 1704067200.0) / 86400.0, 365.25);
    const double season = std::sin(2 * kPi * (doy - 137) / 365.25);  // +1 mid-August
    const double upwelling_season = 0.75 + 0.25 * std::cos(2 * kPi * (doy - 180) / 365.25);
    for (int j = 0; j < nlat; ++j) {
      const double lat = grid->lat_deg(j);
      const double c = std::cos(1.1 * lat * kDegToRad);
      const double hemis = std::clamp(lat / 20.0, -1.0, 1.0);
      for (int i = 0; i < nlon; ++i) {
        const size_t q = grid->index(i, j) + k * n;
        if (!o.land_mask.empty() && o.land_mask[grid->index(i, j)]) {
          temp[q] = no3[q] = po4[q] = kNanF;
          continue;
        }
        const double lon = grid->lon_deg(i);
        double up = 0, up_no3 = 0;
        for (const UpwellingZone& z : out.zones) {
          const double d = GreatCircleDistanceM(lon, lat, z.lon_deg, z.lat_deg) / 1e3;
          const double w = std::exp(-(d / z.radius_km) * (d / z.radius_km));
          up = std::max(up, w);
          up_no3 += w * z.nitrate_mmolpm3 * upwelling_season;
        }
        const double t = 2 + 26 * c * c + 2.5 * season * hemis - 3.5 * up * upwelling_season +
                         0.3 * WaveAt(tnoise, lon, lat, 0.3 * k);
        const double noise = 1 + 0.1 * WaveAt(nnoise, lon, lat, 0.2 * k);
        const double n3 = (growth::ClimatologyNitrateMmolPm3(lat) + up_no3) * noise;
        const double p4 = (growth::ClimatologyPhosphateMmolPm3(lat) + up_no3 / 16.0) * noise;
        temp[q] = static_cast<float>(t);
        no3[q] = static_cast<float>(n3);
        po4[q] = static_cast<float>(p4);
      }
    }
  }
  const std::string src = absl::StrFormat("synthetic BGC seed %d", o.seed);
  auto t = ScalarField::Create(*grid, times, std::move(temp), "thetao", "degC", src);
  auto n3 = ScalarField::Create(*grid, times, std::move(no3), "no3", "mmol m-3", src);
  auto p4 = ScalarField::Create(*grid, times, std::move(po4), "po4", "mmol m-3", src);
  if (!t.ok()) return t.status();
  if (!n3.ok()) return n3.status();
  if (!p4.ok()) return p4.status();
  out.temperature_c = std::move(*t);
  out.nitrate_mmolpm3 = std::move(*n3);
  out.phosphate_mmolpm3 = std::move(*p4);
  return out;
}

namespace {

// Common header: dims, coordinates, time. Returns the four dims (time, depth, lat, lon).
absl::Status DefineCoords(int ncid, const LonLatGrid& g, const std::vector<double>& times,
                          const std::string& path, int dims[4], int* v_time, int* v_depth,
                          int* v_lat, int* v_lon) {
  BGC_TRY(nc_def_dim(ncid, "time", times.size(), &dims[0]));
  BGC_TRY(nc_def_dim(ncid, "depth", 1, &dims[1]));
  BGC_TRY(nc_def_dim(ncid, "latitude", g.nlat, &dims[2]));
  BGC_TRY(nc_def_dim(ncid, "longitude", g.nlon, &dims[3]));
  BGC_TRY(nc_def_var(ncid, "time", NC_DOUBLE, 1, &dims[0], v_time));
  BGC_TRY(PutText(ncid, *v_time, "standard_name", "time"));
  BGC_TRY(PutText(ncid, *v_time, "axis", "T"));
  BGC_TRY(PutText(ncid, *v_time, "units", "hours since 1950-01-01"));
  BGC_TRY(PutText(ncid, *v_time, "calendar", "gregorian"));
  BGC_TRY(nc_def_var(ncid, "depth", NC_FLOAT, 1, &dims[1], v_depth));
  BGC_TRY(PutText(ncid, *v_depth, "standard_name", "depth"));
  BGC_TRY(PutText(ncid, *v_depth, "units", "m"));
  BGC_TRY(PutText(ncid, *v_depth, "positive", "down"));
  BGC_TRY(PutText(ncid, *v_depth, "axis", "Z"));
  BGC_TRY(nc_def_var(ncid, "latitude", NC_FLOAT, 1, &dims[2], v_lat));
  BGC_TRY(PutText(ncid, *v_lat, "standard_name", "latitude"));
  BGC_TRY(PutText(ncid, *v_lat, "units", "degrees_north"));
  BGC_TRY(PutText(ncid, *v_lat, "axis", "Y"));
  BGC_TRY(nc_def_var(ncid, "longitude", NC_FLOAT, 1, &dims[3], v_lon));
  BGC_TRY(PutText(ncid, *v_lon, "standard_name", "longitude"));
  BGC_TRY(PutText(ncid, *v_lon, "units", "degrees_east"));
  BGC_TRY(PutText(ncid, *v_lon, "axis", "X"));
  return absl::OkStatus();
}

absl::Status PutCoords(int ncid, const LonLatGrid& g, const std::vector<double>& times,
                       const std::string& path, int v_time, int v_depth, int v_lat, int v_lon) {
  std::vector<double> hours;
  for (double t : times) hours.push_back((t - kHours1950) / 3600.0);
  BGC_TRY(nc_put_var_double(ncid, v_time, hours.data()));
  const float depth = 0.494025f;
  BGC_TRY(nc_put_var_float(ncid, v_depth, &depth));
  std::vector<float> lat(g.nlat), lon(g.nlon);
  for (int j = 0; j < g.nlat; ++j) lat[j] = static_cast<float>(g.lat_deg(j));
  for (int i = 0; i < g.nlon; ++i) lon[i] = static_cast<float>(g.lon_deg(i));
  BGC_TRY(nc_put_var_float(ncid, v_lat, lat.data()));
  BGC_TRY(nc_put_var_float(ncid, v_lon, lon.data()));
  return absl::OkStatus();
}

absl::Status WritePhy(const ScalarField& t, const std::string& path, const std::string& title) {
  const LonLatGrid& g = t.grid();
  int ncid = -1;
  BGC_TRY(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  struct Closer {
    int id;
    ~Closer() { nc_close(id); }
  } closer{ncid};
  int dims[4], v_time, v_depth, v_lat, v_lon, v_t;
  if (absl::Status s =
          DefineCoords(ncid, g, t.times_unix_s(), path, dims, &v_time, &v_depth, &v_lat, &v_lon);
      !s.ok()) {
    return s;
  }
  const short fill = -32767;
  const double scale = 0.000732444226741791, offset = 21.0;
  BGC_TRY(nc_def_var(ncid, "thetao", NC_SHORT, 4, dims, &v_t));
  BGC_TRY(nc_def_var_deflate(ncid, v_t, 1, 1, 1));
  BGC_TRY(nc_def_var_fill(ncid, v_t, 0, &fill));
  BGC_TRY(PutText(ncid, v_t, "long_name", "Temperature"));
  BGC_TRY(PutText(ncid, v_t, "standard_name", "sea_water_potential_temperature"));
  BGC_TRY(PutText(ncid, v_t, "units", "degrees_C"));
  BGC_TRY(PutText(ncid, v_t, "cell_methods", "area: mean"));
  BGC_TRY(nc_put_att_double(ncid, v_t, "add_offset", NC_DOUBLE, 1, &offset));
  BGC_TRY(nc_put_att_double(ncid, v_t, "scale_factor", NC_DOUBLE, 1, &scale));
  BGC_TRY(PutText(ncid, NC_GLOBAL, "title", title));
  BGC_TRY(PutText(ncid, NC_GLOBAL, "source", "Hitchhike synthetic ocean (CMEMS GLO PHY-like)"));
  BGC_TRY(PutText(ncid, NC_GLOBAL, "Conventions", "CF-1.8"));
  BGC_TRY(nc_enddef(ncid));
  if (absl::Status s = PutCoords(ncid, g, t.times_unix_s(), path, v_time, v_depth, v_lat, v_lon);
      !s.ok()) {
    return s;
  }
  std::vector<short> packed(g.size());
  for (int k = 0; k < t.num_times(); ++k) {
    const float* v = t.slice(k);
    for (size_t c = 0; c < g.size(); ++c) {
      packed[c] = std::isfinite(v[c]) ? static_cast<short>(std::clamp<long>(
                                            std::lround((v[c] - offset) / scale), -32766, 32767))
                                      : fill;
    }
    const size_t start[4] = {static_cast<size_t>(k), 0, 0, 0};
    const size_t count[4] = {1, 1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
    BGC_TRY(nc_put_vara_short(ncid, v_t, start, count, packed.data()));
  }
  return absl::OkStatus();
}

absl::Status WriteBgc(const ScalarField& no3, const ScalarField& po4, const std::string& path,
                      const std::string& title) {
  const LonLatGrid& g = no3.grid();
  int ncid = -1;
  BGC_TRY(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid));
  struct Closer {
    int id;
    ~Closer() { nc_close(id); }
  } closer{ncid};
  int dims[4], v_time, v_depth, v_lat, v_lon, ids[2];
  if (absl::Status s =
          DefineCoords(ncid, g, no3.times_unix_s(), path, dims, &v_time, &v_depth, &v_lat, &v_lon);
      !s.ok()) {
    return s;
  }
  const char* names[2] = {"no3", "po4"};
  const char* long_names[2] = {"Mole concentration of Nitrate in sea water",
                               "Mole concentration of Phosphate in sea water"};
  const char* std_names[2] = {"mole_concentration_of_nitrate_in_sea_water",
                              "mole_concentration_of_phosphate_in_sea_water"};
  for (int c = 0; c < 2; ++c) {
    BGC_TRY(nc_def_var(ncid, names[c], NC_FLOAT, 4, dims, &ids[c]));
    BGC_TRY(nc_def_var_deflate(ncid, ids[c], 1, 1, 1));
    BGC_TRY(nc_def_var_fill(ncid, ids[c], 0, &kNanF));
    BGC_TRY(PutText(ncid, ids[c], "long_name", long_names[c]));
    BGC_TRY(PutText(ncid, ids[c], "standard_name", std_names[c]));
    BGC_TRY(PutText(ncid, ids[c], "units", "mmol m-3"));
    BGC_TRY(PutText(ncid, ids[c], "cell_methods", "area: mean"));
  }
  BGC_TRY(PutText(ncid, NC_GLOBAL, "title", title));
  BGC_TRY(PutText(ncid, NC_GLOBAL, "source", "Hitchhike synthetic ocean (CMEMS GLO BGC-like)"));
  BGC_TRY(PutText(ncid, NC_GLOBAL, "Conventions", "CF-1.8"));
  BGC_TRY(nc_enddef(ncid));
  if (absl::Status s = PutCoords(ncid, g, no3.times_unix_s(), path, v_time, v_depth, v_lat, v_lon);
      !s.ok()) {
    return s;
  }
  const ScalarField* fields[2] = {&no3, &po4};
  for (int c = 0; c < 2; ++c) {
    for (int k = 0; k < fields[c]->num_times(); ++k) {
      const size_t start[4] = {static_cast<size_t>(k), 0, 0, 0};
      const size_t count[4] = {1, 1, static_cast<size_t>(g.nlat), static_cast<size_t>(g.nlon)};
      BGC_TRY(nc_put_vara_float(ncid, ids[c], start, count, fields[c]->slice(k)));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteCmemsBgcFiles(const SynthBgc& bgc, const std::string& phy_path,
                                const std::string& bgc_path, const std::string& title) {
  if (!bgc.nitrate_mmolpm3.grid().SameNodes(bgc.phosphate_mmolpm3.grid()) ||
      bgc.nitrate_mmolpm3.times_unix_s() != bgc.phosphate_mmolpm3.times_unix_s()) {
    return absl::InvalidArgumentError("nitrate and phosphate must share grid and times");
  }
  absl::Status s = WritePhy(bgc.temperature_c, phy_path, title);
  if (!s.ok()) {
    std::remove(phy_path.c_str());
    return s;
  }
  s = WriteBgc(bgc.nitrate_mmolpm3, bgc.phosphate_mmolpm3, bgc_path, title);
  if (!s.ok()) std::remove(bgc_path.c_str());
  return s;
}

namespace {

ScalarField Step(const ScalarField& f, int k) {
  std::vector<float> v(f.slice(k), f.slice(k) + f.grid().size());
  return *ScalarField::Create(f.grid(), {f.times_unix_s()[k]}, std::move(v), f.name(), f.units(),
                              f.source_id());
}

}  // namespace

absl::StatusOr<std::vector<std::string>> WriteSyntheticBgc(const SynthBgcOptions& options,
                                                           const std::string& out_dir) {
  namespace fs = std::filesystem;
  absl::StatusOr<SynthBgc> bgc = SynthesizeBgc(options);
  if (!bgc.ok()) return bgc.status();
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "bgc", ec);
  if (ec)
    return absl::InternalError(absl::StrCat("cannot create ", out_dir, "/bgc: ", ec.message()));
  std::vector<std::string> rel;
  for (int k = 0; k < bgc->temperature_c.num_times(); ++k) {
    const double t = bgc->temperature_c.times_unix_s()[k];
    const std::string stamp = FormatRfc3339(t).substr(0, options.monthly ? 7 : 10);
    const std::string tag = absl::StrReplaceAll(stamp, {{"-", ""}});
    SynthBgc one;
    one.temperature_c = Step(bgc->temperature_c, k);
    one.nitrate_mmolpm3 = Step(bgc->nitrate_mmolpm3, k);
    one.phosphate_mmolpm3 = Step(bgc->phosphate_mmolpm3, k);
    const std::string phy = absl::StrCat("bgc/cmems_synth_phy_", tag, ".nc");
    const std::string bio = absl::StrCat("bgc/cmems_synth_bgc_", tag, ".nc");
    const std::string title = absl::StrFormat("Hitchhike synthetic ocean BGC, seed %d, %s",
                                              options.seed, FormatRfc3339(t));
    if (absl::Status s = WriteCmemsBgcFiles(one, (fs::path(out_dir) / phy).string(),
                                            (fs::path(out_dir) / bio).string(), title);
        !s.ok()) {
      return s;
    }
    rel.push_back(phy);
    rel.push_back(bio);
  }
  return rel;
}

}  // namespace hh
