// NetCDF read-backs for tests, with the C API (independent of the code under test).
#ifndef HITCHHIKE_TESTS_NC_TEST_UTIL_H_
#define HITCHHIKE_TESTS_NC_TEST_UTIL_H_

#include <netcdf.h>

#include <string>

namespace hh::test {

// One text global attribute of the file at `path`; "<open failed>" or "<missing>" otherwise.
inline std::string GlobalText(const std::string& path, const char* name) {
  int ncid = -1;
  if (nc_open(path.c_str(), NC_NOWRITE, &ncid) != NC_NOERR) return "<open failed>";
  size_t len = 0;
  std::string s;
  if (nc_inq_attlen(ncid, NC_GLOBAL, name, &len) == NC_NOERR) {
    s.resize(len);
    nc_get_att_text(ncid, NC_GLOBAL, name, s.data());
  } else {
    s = "<missing>";
  }
  nc_close(ncid);
  return s;
}

}  // namespace hh::test

#endif  // HITCHHIKE_TESTS_NC_TEST_UTIL_H_
