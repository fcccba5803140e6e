// Dimension and coordinate helpers for the forecast readers (NetCDF C API, nothing throws).
//
// Contract: ClassifyDim recognises time/lat/lon dimensions by name (time, t, lat, latitude, lon,
// longitude) or by their coordinate variable's standard_name, axis or units; everything else is
// kOther; so is a coordinate in length units (m, km) or with a projection_/grid_ standard_name
// (projected X/Y or rotated-pole axes beside 2-D lon/lat, read as a curvilinear grid).
// SurfaceLevel is the index of the smallest |coordinate| along a dimension (0 without a readable
// coordinate). Find2dCoord finds a 2-D latitude or longitude variable of a data
// variable (from its `coordinates` attribute, else lat/lon/latitude/longitude/nav_lat/nav_lon).
#ifndef HITCHHIKE_SERVER_INGEST_NC_DIMS_H_
#define HITCHHIKE_SERVER_INGEST_NC_DIMS_H_

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace hh::ingest {

enum class AxisKind { kTime, kLat, kLon, kOther };

// The coordinate variable named like the dimension, or -1.
int CoordVar(int ncid, int dimid);
AxisKind ClassifyDim(int ncid, int dimid);
std::vector<int> VarDims(int ncid, int varid);
// "(time, lat, lon)".
std::string DimList(int ncid, const std::vector<int>& dims);
size_t DimLen(int ncid, int dimid);
// True if a coordinate of u (see Find2dCoord) is 2-D.
bool HasCurvilinearCoords(int ncid, int uid);
// The 1-D coordinate values of a dimension; sets *is_float for float32 coordinates.
absl::StatusOr<std::vector<double>> ReadCoordValues(int ncid, int dimid, const std::string& path,
                                                    bool* is_float);
size_t SurfaceLevel(int ncid, int dimid);
// A 2-D latitude (want_lat) or longitude variable of `uid`, or -1.
int Find2dCoord(int ncid, int uid, bool want_lat);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_NC_DIMS_H_
