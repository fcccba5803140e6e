// Small shared helpers for the NetCDF readers/writers: closing a C-API id on scope exit, opening
// read-only with one-line statuses, reading text and numeric attributes, defining the CF
// time/lat/lon coordinate variables, and writing through a temporary file that is renamed into
// place. Internal to server/ingest/netcdf.
//
// Contract: the reading helpers use the NetCDF C API and never throw; failures come back as
// absl::Status (naming the path) or as an empty result. The writing helpers use the NetCDF-C++
// API; WriteViaTempFile turns whatever its callback throws into a "cannot write <path>: ..."
// status and never leaves a partial file at `path`.
#ifndef HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_UTIL_H_
#define HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_UTIL_H_

#include <functional>
#include <netcdf>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace hh::netcdf_util {

// Closes a NetCDF id (C API) on scope exit.
class NcCloser {
 public:
  explicit NcCloser(int ncid) : ncid_(ncid) {}
  ~NcCloser();
  NcCloser(const NcCloser&) = delete;
  NcCloser& operator=(const NcCloser&) = delete;

 private:
  int ncid_;
};

// Turns off HDF5's automatic error-stack printing ("HDF5-DIAG: Error detected ...", several lines
// on stderr, which would break a JSON-lines log) for the calling thread: the library is
// thread-safe, so the setting is per thread. Errors still come back as NetCDF status codes.
// OpenForRead, WriteViaTempFile and ingest::OpenChecked call it before every open; cheap after
// the first call on a thread. A no-op when built without HDF5 headers.
void SilenceHdf5Diagnostics();

// Opens `path` read-only, mapping the usual failures to one-line statuses: NotFound (no such
// file), InvalidArgument (a directory, not NetCDF, other open errors), PermissionDenied.
absl::StatusOr<int> OpenForRead(const std::string& path);

// A text attribute (NC_CHAR, trailing NULs dropped, or the first NC_STRING), or nullopt if absent
// or not text. `varid` may be NC_GLOBAL.
std::optional<std::string> TextAtt(int ncid, int varid, const char* name);

// All values of a numeric attribute as doubles; empty if absent, empty or not numeric.
std::vector<double> NumAtt(int ncid, int varid, const char* name);

// The first value of a numeric attribute, or nullopt where NumAtt would be empty.
std::optional<double> FirstNumAtt(int ncid, int varid, const char* name);

// Names of a variable and a dimension, "?" if the id is invalid.
std::string VarName(int ncid, int varid);
std::string DimName(int ncid, int dimid);

// One-line message for a NetCDF-C++ exception (its what() carries source file and line).
std::string NcMessage(const netCDF::exceptions::NcException& e);

// Clear messages for the common unwritable targets (HDF5 reports them all as EACCES): `path` is a
// directory (InvalidArgument) or its parent directory does not exist (NotFound).
absl::Status CheckWritable(const std::string& path);

// "cannot write <path>: <message>", with the status code chosen from the errno-style `code`.
absl::Status WriteError(const std::string& path, int code, const std::string& message);

// Adds the CF coordinate variables time(td) (double, "seconds since 1970-01-01 00:00:00",
// calendar "standard", axis T), lat(yd) (double, degrees_north, axis Y) and lon(xd) (double,
// degrees_east, axis X), in that order, with standard_name and long_name.
void PutCoordVars(netCDF::NcFile& f, const netCDF::NcDim& td, const netCDF::NcDim& yd,
                  const netCDF::NcDim& xd, netCDF::NcVar* tv, netCDF::NcVar* yv, netCDF::NcVar* xv);

// Checks `path` with CheckWritable, calls write(path + ".tmp") and renames the result onto
// `path`. Any exception from `write` (or a failed rename) removes the temporary file and becomes
// a "cannot write <path>: ..." status (ResourceExhausted for out of memory).
absl::Status WriteViaTempFile(const std::string& path,
                              const std::function<void(const std::string& tmp)>& write);

}  // namespace hh::netcdf_util

#endif  // HITCHHIKE_SERVER_INGEST_NETCDF_NETCDF_UTIL_H_
