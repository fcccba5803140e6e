// The provider sample files (HH_SHARED_DATA_DIR) that the ingest tests damage: one of each family
// and layout the readers know, so that a check over all of them covers every reader path.
#ifndef HITCHHIKE_TESTS_SAMPLE_FILES_H_
#define HITCHHIKE_TESTS_SAMPLE_FILES_H_

#include <string>
#include <vector>

namespace hh::test {

// Absolute paths: HYCOM RTOFS and GOFS 3.1 (3-hourly), CMEMS daily 1/12 deg, CMEMS 5-day means
// on the 1 deg global grid, and a packed (scale/offset) CMEMS monthly mean.
inline std::vector<std::string> IngestSamplePaths() {
  const std::string data = HH_SHARED_DATA_DIR;
  return {data + "/hycom/rtofs_global_wa-coast_20241028-20241105_3h.nc",
          data + "/hycom/gofs31_glby008_wa-coast_3h.nc",
          data + "/cmems/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_20240101_100W-020E_10N-65N.nc",
          data + "/cmems/cmems_mod_glo_phy-cur_anfc_1deg_5day-means_202401_global.nc",
          data + "/cmems/cmems_glo_phy_001_024_monthly_202001_south-sandwich_packed.nc"};
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_SAMPLE_FILES_H_
