#include "server/ingest/netcdf/netcdf_util.h"

#include <netcdf.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

#ifdef HH_HAVE_HDF5
#include <hdf5.h>
#endif

namespace hh::netcdf_util {

NcCloser::~NcCloser() { nc_close(ncid_); }

void SilenceHdf5Diagnostics() {
#ifdef HH_HAVE_HDF5
  thread_local bool silenced = false;
  if (silenced) return;
  silenced = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
#endif
}

absl::StatusOr<int> OpenForRead(const std::string& path) {
  SilenceHdf5Diagnostics();
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  if (std::filesystem::is_directory(st)) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is a directory, not a NetCDF file"));
  }
  int ncid = -1;
  const int rc = nc_open(path.c_str(), NC_NOWRITE, &ncid);
  if (rc == NC_NOERR) return ncid;
  if (rc == NC_ENOTNC || rc == NC_EHDFERR || rc == NC_ENOTBUILT) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is not a NetCDF file"));
  }
  if (rc == ENOENT) return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  if (rc == EACCES) return absl::PermissionDeniedError(absl::StrCat(path, ": permission denied"));
  return absl::InvalidArgumentError(absl::StrCat(path, ": cannot open: ", nc_strerror(rc)));
}

std::optional<std::string> TextAtt(int ncid, int varid, const char* name) {
  nc_type type = NC_NAT;
  size_t len = 0;
  if (nc_inq_att(ncid, varid, name, &type, &len) != NC_NOERR) return std::nullopt;
  if (type == NC_CHAR) {
    std::string s(len, '\0');
    if (len > 0 && nc_get_att_text(ncid, varid, name, s.data()) != NC_NOERR) return std::nullopt;
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
  }
  if (type == NC_STRING && len > 0) {
    std::vector<char*> v(len, nullptr);
    if (nc_get_att_string(ncid, varid, name, v.data()) != NC_NOERR) return std::nullopt;
    std::string s = v[0] ? v[0] : "";
    nc_free_string(len, v.data());
    return s;
  }
  return std::nullopt;
}

std::vector<double> NumAtt(int ncid, int varid, const char* name) {
  nc_type type = NC_NAT;
  size_t len = 0;
  if (nc_inq_att(ncid, varid, name, &type, &len) != NC_NOERR) return {};
  if (type == NC_CHAR || type == NC_STRING || len == 0) return {};
  std::vector<double> v(len);
  if (nc_get_att_double(ncid, varid, name, v.data()) != NC_NOERR) return {};
  return v;
}

std::optional<double> FirstNumAtt(int ncid, int varid, const char* name) {
  const std::vector<double> v = NumAtt(ncid, varid, name);
  if (v.empty()) return std::nullopt;
  return v[0];
}

std::string NcMessage(const netCDF::exceptions::NcException& e) {
  if (e.errorCode() != 0) return nc_strerror(e.errorCode());
  const std::vector<std::string> lines = absl::StrSplit(e.what(), '\n');
  return lines.empty() ? "NetCDF error" : lines[0];
}

absl::Status CheckWritable(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write ", path, ": is a directory"));
  }
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir, ec)) {
    return absl::NotFoundError(
        absl::StrCat("cannot write ", path, ": directory ", dir.string(), " does not exist"));
  }
  return absl::OkStatus();
}

absl::Status WriteError(const std::string& path, int code, const std::string& message) {
  const std::string text = absl::StrCat("cannot write ", path, ": ", message);
  switch (code) {
    case ENOENT:
      return absl::NotFoundError(text);
    case EACCES:
    case EPERM:
    case EROFS:
      return absl::PermissionDeniedError(text);
    case ENOSPC:
      return absl::ResourceExhaustedError(text);
    default:
      return absl::InternalError(text);
  }
}

void PutCoordVars(netCDF::NcFile& f, const netCDF::NcDim& td, const netCDF::NcDim& yd,
                  const netCDF::NcDim& xd, netCDF::NcVar* tv, netCDF::NcVar* yv,
                  netCDF::NcVar* xv) {
  using netCDF::ncDouble;
  *tv = f.addVar("time", ncDouble, td);
  tv->putAtt("standard_name", "time");
  tv->putAtt("long_name", "time");
  tv->putAtt("units", "seconds since 1970-01-01 00:00:00");
  tv->putAtt("calendar", "standard");
  tv->putAtt("axis", "T");
  *yv = f.addVar("lat", ncDouble, yd);
  yv->putAtt("standard_name", "latitude");
  yv->putAtt("long_name", "latitude");
  yv->putAtt("units", "degrees_north");
  yv->putAtt("axis", "Y");
  *xv = f.addVar("lon", ncDouble, xd);
  xv->putAtt("standard_name", "longitude");
  xv->putAtt("long_name", "longitude");
  xv->putAtt("units", "degrees_east");
  xv->putAtt("axis", "X");
}

absl::Status WriteViaTempFile(const std::string& path,
                              const std::function<void(const std::string& tmp)>& write) {
  if (absl::Status s = CheckWritable(path); !s.ok()) return s;
  SilenceHdf5Diagnostics();
  // Written to a temporary name and renamed, so a failed write never leaves a partial file.
  const std::string tmp = path + ".tmp";
  try {
    write(tmp);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      const int err = errno;
      std::remove(tmp.c_str());
      return WriteError(path, err, std::strerror(err));
    }
    return absl::OkStatus();
  } catch (const netCDF::exceptions::NcException& e) {
    std::remove(tmp.c_str());
    return WriteError(path, e.errorCode(), NcMessage(e));
  } catch (const std::bad_alloc&) {
    std::remove(tmp.c_str());
    return absl::ResourceExhaustedError(absl::StrCat("cannot write ", path, ": out of memory"));
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    return absl::InternalError(absl::StrCat("cannot write ", path, ": ", e.what()));
  } catch (...) {
    std::remove(tmp.c_str());
    return absl::InternalError(absl::StrCat("cannot write ", path, ": unknown error"));
  }
}

std::string VarName(int ncid, int varid) {
  char name[NC_MAX_NAME + 1] = {0};
  if (nc_inq_varname(ncid, varid, name) != NC_NOERR) return "?";
  return name;
}

std::string DimName(int ncid, int dimid) {
  char name[NC_MAX_NAME + 1] = {0};
  if (nc_inq_dimname(ncid, dimid, name) != NC_NOERR) return "?";
  return name;
}

}  // namespace hh::netcdf_util
