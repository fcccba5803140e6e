// Generic CF files: u / v found by standard_name (east/north, then grid-relative x/y), else by
// well-known names, else by the user's --u-var / --v-var.
#include "server/ingest/grid_reader.h"
#include "server/ingest/reader.h"

namespace hh {
namespace {

class CfReaderImpl : public ForecastReader {
 public:
  std::string name() const override { return "cf"; }
  bool Recognises(int) const override { return true; }
  absl::StatusOr<Forecast> Read(int ncid, const std::string& path,
                                const ReadOptions& options) const override {
    ingest::VelocityLookup u{
        .standard_names = {"eastward_sea_water_velocity", "surface_eastward_sea_water_velocity",
                           "eastward_sea_water_velocity_assuming_no_tide",
                           "surface_geostrophic_eastward_sea_water_velocity",
                           // grid-relative: rotated to east/north by the reader (reader.h)
                           "sea_water_x_velocity", "x_sea_water_velocity",
                           "surface_sea_water_x_velocity"},
        .standard_name_words = {{"eastward", "current"}},
        .names = {"u", "water_u", "uo", "utotal", "ugos", "u_current", "ucur", "uvel"},
        .direction = "eastward"};
    ingest::VelocityLookup v{
        .standard_names = {"northward_sea_water_velocity", "surface_northward_sea_water_velocity",
                           "northward_sea_water_velocity_assuming_no_tide",
                           "surface_geostrophic_northward_sea_water_velocity",
                           "sea_water_y_velocity", "y_sea_water_velocity",
                           "surface_sea_water_y_velocity"},
        .standard_name_words = {{"northward", "current"}},
        .names = {"v", "water_v", "vo", "vtotal", "vgos", "v_current", "vcur", "vvel"},
        .direction = "northward"};
    return ingest::ReadWithLookups(ncid, path, u, v, name(), options);
  }
};

}  // namespace

const ForecastReader& CfReader() {
  static const CfReaderImpl* const kReader = new CfReaderImpl();
  return *kReader;
}

}  // namespace hh
