// Real provider files (../shared/data) through ReadForecast. Every expected number below is the
// provider's data as printed by `ncdump -v` (raw shorts for the packed file, times decoded by
// hand from the file's "units since" text), not output of our code.
#include <cmath>
#include <string>
#include <utility>

#include "gtest/gtest.h"
#include "server/ingest/errors.h"
#include "server/ingest/reader.h"
#include "server/planning/common/time_util.h"

namespace hh {
namespace {

const std::string kData = HH_SHARED_DATA_DIR;
const std::string kRtofs = kData + "/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc";
const std::string kGofs = kData + "/hycom/gofs31_glby008_wa-coast_3h.nc";
const std::string kCmems12 =
    kData + "/cmems/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_20240101_100W-020E_10N-65N.nc";
const std::string kCmems1 =
    kData + "/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc";
const std::string kPacked =
    kData + "/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc";

Forecast Read(const std::string& path) {
  absl::StatusOr<Forecast> f = ReadForecast({path}, ReadOptions{});
  EXPECT_TRUE(f.ok()) << f.status();
  return f.ok() ? std::move(*f) : Forecast{};
}

// The 1/12 deg CMEMS file is ~17 MB decoded: read once per binary.
const Forecast& Cmems12() {
  static const Forecast* const f = new Forecast(Read(kCmems12));
  return *f;
}

float U(const Forecast& f, int k, int j, int i) {
  return f.flow.u_slice(k)[f.flow.grid().index(i, j)];
}
float V(const Forecast& f, int k, int j, int i) {
  return f.flow.v_slice(k)[f.flow.grid().index(i, j)];
}

TEST(IngestReadersTest, RtofsHycom) {
  const Forecast f = Read(kRtofs);
  ASSERT_EQ(f.flow.num_times(), 64);
  EXPECT_EQ(f.source, "hycom");
  EXPECT_EQ(f.product, "hycom");  // the file has no title/source/product attributes
  EXPECT_EQ(FormatRfc3339(f.valid_start_unix_s()), "2024-10-28T03:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.valid_end_unix_s()), "2024-11-05T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.flow.times_unix_s()[1]), "2024-10-28T06:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.issue_unix_s), "2024-10-28T03:00:00Z");  // no reference time
  const LonLatGrid& g = f.flow.grid();
  EXPECT_EQ(g.nlon, 34);
  EXPECT_EQ(g.nlat, 38);
  EXPECT_NEAR(g.lon0_deg, -126.763, 1e-4);  // kept in -180..180 as given
  EXPECT_NEAR(g.lat0_deg, 46.57787, 1e-4);
  EXPECT_NEAR(g.dlon_deg, (-124.0131 + 126.763) / 33, 1e-5);
  EXPECT_FLOAT_EQ(U(f, 0, 0, 0), -0.1615396f);
  EXPECT_FLOAT_EQ(V(f, 0, 0, 0), 0.1739849f);
  EXPECT_FLOAT_EQ(U(f, 5, 10, 7), -0.2099463f);
  EXPECT_FLOAT_EQ(V(f, 5, 10, 7), 0.02890914f);
  // 1.26765e30 (_FillValue = missing_value) is land: 451 of 1292 nodes (counted in ncdump).
  EXPECT_TRUE(f.flow.IsLandNode(0, 37));
  EXPECT_TRUE(f.flow.IsLandNode(33, 19));
  EXPECT_FALSE(f.flow.IsLandNode(0, 0));
  EXPECT_NEAR(f.flow.land_fraction(), 451.0 / 1292.0, 1e-12);
  EXPECT_LT(f.flow.max_speed_mps(), 3.0);
}

TEST(IngestReadersTest, GofsHycomWith999Fill) {
  const Forecast f = Read(kGofs);
  ASSERT_EQ(f.flow.num_times(), 17);
  EXPECT_EQ(f.source, "hycom");
  // "hours since 2023-02-25 12:00:00": 120 h and 168 h.
  EXPECT_EQ(FormatRfc3339(f.valid_start_unix_s()), "2023-03-02T12:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.valid_end_unix_s()), "2023-03-04T12:00:00Z");
  const LonLatGrid& g = f.flow.grid();
  EXPECT_EQ(g.nlon, 26);
  EXPECT_EQ(g.nlat, 52);
  EXPECT_NEAR(g.dlon_deg, 0.08, 1e-6);
  EXPECT_NEAR(g.dlat_deg, 0.04, 1e-6);
  EXPECT_FLOAT_EQ(U(f, 0, 0, 0), 0.281f);
  EXPECT_FLOAT_EQ(V(f, 0, 0, 0), -0.308f);
  EXPECT_FLOAT_EQ(U(f, 16, 51, 0), -0.322f);
  EXPECT_FLOAT_EQ(V(f, 16, 51, 0), 0.255f);
  EXPECT_FLOAT_EQ(U(f, 5, 10, 7), 0.348f);
  EXPECT_FLOAT_EQ(V(f, 5, 10, 7), -0.051f);
  EXPECT_TRUE(f.flow.IsLandNode(25, 26));
  EXPECT_NEAR(f.flow.land_fraction(), 464.0 / 1352.0, 1e-12);
}

TEST(IngestReadersTest, CmemsTwelfthDegree) {
  const Forecast& f = Cmems12();
  ASSERT_EQ(f.flow.num_times(), 1);
  EXPECT_EQ(f.source, "cmems");
  EXPECT_EQ(f.product, "MOI GLO12");                                         // global `source`
  EXPECT_EQ(FormatRfc3339(f.valid_start_unix_s()), "2024-01-01T00:00:00Z");  // int64 time 0
  const LonLatGrid& g = f.flow.grid();
  EXPECT_EQ(g.nlon, 1441);
  EXPECT_EQ(g.nlat, 661);
  EXPECT_NEAR(g.lon0_deg, -100, 1e-4);
  EXPECT_NEAR(g.lat0_deg, 10, 1e-4);
  EXPECT_NEAR(g.lon_max_deg(), 20, 1e-3);
  EXPECT_FLOAT_EQ(U(f, 0, 0, 0), -0.2883596f);
  EXPECT_FLOAT_EQ(V(f, 0, 0, 0), -0.1934215f);
  EXPECT_FLOAT_EQ(U(f, 0, 330, 720), -0.1975691f);
  EXPECT_FLOAT_EQ(V(f, 0, 330, 720), -0.4022045f);
  EXPECT_FLOAT_EQ(U(f, 0, 100, 1000), 0.08118953f);
  EXPECT_FLOAT_EQ(V(f, 0, 400, 500), -0.2519284f);
  EXPECT_TRUE(f.flow.IsLandNode(1440, 660));
  // NaN nodes counted from ncdump: 350568 of 952501 = 36.805 % (the README says 36.7 %).
  EXPECT_NEAR(f.flow.land_fraction(), 350568.0 / 952501.0, 1e-9);
}

TEST(IngestReadersTest, CmemsOneDegreeGlobalDropsPolarRows) {
  const Forecast f = Read(kCmems1);
  ASSERT_EQ(f.flow.num_times(), 6);
  EXPECT_EQ(FormatRfc3339(f.flow.times_unix_s()[0]), "2024-01-03T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.flow.times_unix_s()[1]), "2024-01-08T00:00:00Z");
  EXPECT_EQ(FormatRfc3339(f.valid_end_unix_s()), "2024-01-28T00:00:00Z");
  const LonLatGrid& g = f.flow.grid();
  // Latitudes -79.54..89.46 then 90: rows beyond 89 deg (89.458 and the irregular 90) dropped.
  EXPECT_EQ(g.nlat, 169);
  EXPECT_NEAR(g.lat_max_deg(), 88.45834, 1e-4);
  EXPECT_EQ(g.nlon, 360);
  EXPECT_NEAR(g.lon0_deg, -179.5417, 1e-4);
  EXPECT_FLOAT_EQ(U(f, 0, 80, 0), -0.5720869f);
  EXPECT_FLOAT_EQ(V(f, 0, 80, 0), -0.1081489f);
  EXPECT_FLOAT_EQ(U(f, 5, 80, 359), -1.139847f);
  EXPECT_FLOAT_EQ(V(f, 5, 80, 359), 0.2156364f);
  EXPECT_FLOAT_EQ(U(f, 3, 50, 180), -0.03255484f);
  EXPECT_TRUE(f.flow.IsLandNode(200, 100));
  EXPECT_NEAR(f.flow.land_fraction(), 16282.0 / 60840.0, 1e-12);
}

TEST(IngestReadersTest, PackedShortsSurfaceLevel) {
  const Forecast f = Read(kPacked);
  ASSERT_EQ(f.flow.num_times(), 1);
  EXPECT_EQ(f.source, "cmems");
  EXPECT_EQ(f.product, "GLOBAL_ANALYSIS_FORECAST_PHY_001_024");
  EXPECT_EQ(FormatRfc3339(f.valid_start_unix_s()), "2020-01-16T12:00:00Z");  // 613980 h
  const LonLatGrid& g = f.flow.grid();
  EXPECT_EQ(g.nlon, 61);
  EXPECT_EQ(g.nlat, 61);
  EXPECT_NEAR(g.lon0_deg, -29, 1e-4);
  EXPECT_NEAR(g.lat0_deg, -60, 1e-4);
  // Raw shorts from ncdump (depth level 0) times scale_factor 0.000610370188951492, offset 0.
  const double scale = 0.000610370188951492;
  EXPECT_FLOAT_EQ(U(f, 0, 0, 0), static_cast<float>(29 * scale));
  EXPECT_FLOAT_EQ(V(f, 0, 0, 0), static_cast<float>(-4 * scale));
  EXPECT_FLOAT_EQ(U(f, 0, 30, 30), static_cast<float>(-4 * scale));
  EXPECT_FLOAT_EQ(V(f, 0, 30, 30), static_cast<float>(39 * scale));
  EXPECT_FLOAT_EQ(U(f, 0, 60, 60), static_cast<float>(93 * scale));
  EXPECT_FLOAT_EQ(V(f, 0, 60, 60), static_cast<float>(143 * scale));
  // Level 1 holds 27, -7, 87 at these nodes: the surface (level 0) must be the one read.
  EXPECT_FLOAT_EQ(U(f, 0, 10, 50), static_cast<float>(25 * scale));
  // _FillValue -32767 at the surface: 7 of 3721 nodes.
  EXPECT_NEAR(f.flow.land_fraction(), 7.0 / 3721.0, 1e-12);
}

TEST(IngestReadersTest, SourceOptionAndIssuedOverride) {
  ReadOptions o;
  o.source = "cf";
  o.issued_unix_s = 1.7e9;
  absl::StatusOr<Forecast> f = ReadForecast({kGofs}, o);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->source, "cf");  // generic CF finds water_u/water_v by standard_name
  EXPECT_EQ(f->issue_unix_s, 1.7e9);
  EXPECT_FLOAT_EQ(U(*f, 0, 0, 0), 0.281f);
  o.source = "nonsense";
  EXPECT_EQ(IngestReasonName(ReadForecast({kGofs}, o).status()), "UNSUPPORTED");
  // The RTOFS file has no standard_name: the CMEMS family cannot find uo/vo there.
  o.source = "cmems";
  EXPECT_EQ(IngestReasonName(ReadForecast({kRtofs}, o).status()), "MISSING_VARIABLE");
}

}  // namespace
}  // namespace hh
