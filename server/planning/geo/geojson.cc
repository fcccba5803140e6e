#include "server/planning/geo/geojson.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hh {

std::string GeoJsonPosition(double lon_deg, double lat_deg, int decimals) {
  return absl::StrFormat("[%.*f,%.*f]", decimals, lon_deg, decimals, lat_deg);
}

std::string LineStringFeature(absl::Span<const double> lon_deg, absl::Span<const double> lat_deg,
                              int decimals, const std::string& properties_json) {
  std::string coords;
  for (size_t k = 0; k < lon_deg.size(); ++k) {
    absl::StrAppend(&coords, k ? "," : "", GeoJsonPosition(lon_deg[k], lat_deg[k], decimals));
  }
  if (lon_deg.size() == 1) {
    absl::StrAppend(&coords, ",", GeoJsonPosition(lon_deg[0], lat_deg[0], decimals));
  }
  return absl::StrCat(R"({"type":"Feature","geometry":{"type":"LineString","coordinates":[)",
                      coords, R"(]},"properties":)", properties_json, "}");
}

}  // namespace hh
