// GeoJSON (RFC 7946) text for tracks: the one LineString writer, used by the eval report
// (tracks.geojson) and the what-if runs (WhatIfRun.track_geojson).
//
// Contract: a position is "[lon,lat]" in decimal degrees with `decimals` digits after the point
// (printf %.*f, so -0 prints as "-0.000..."). LineStringFeature writes
//   {"type":"Feature","geometry":{"type":"LineString","coordinates":[P,P,...]},"properties":J}
// with no whitespace, where J is `properties_json` as given (a JSON object, braces included; the
// caller writes it). A LineString needs two positions: a single one is written twice. lon_deg
// and lat_deg have the same, non-zero length.
#ifndef HITCHHIKE_SERVER_PLANNING_GEO_GEOJSON_H_
#define HITCHHIKE_SERVER_PLANNING_GEO_GEOJSON_H_

#include <string>

#include "absl/types/span.h"

namespace hh {

std::string GeoJsonPosition(double lon_deg, double lat_deg, int decimals);

std::string LineStringFeature(absl::Span<const double> lon_deg, absl::Span<const double> lat_deg,
                              int decimals, const std::string& properties_json);

}  // namespace hh

#endif  // HITCHHIKE_SERVER_PLANNING_GEO_GEOJSON_H_
