#include "server/ingest/file_check.h"

#include <netcdf.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/ingest/errors.h"
#include "server/ingest/netcdf/netcdf_util.h"

namespace hh::ingest {
namespace {

uint64_t LittleEndian64(const unsigned char* p) {
  uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

// The end-of-file address from an HDF5 superblock at offset 0, or 0 if it cannot be parsed.
uint64_t Hdf5EofAddress(const std::vector<unsigned char>& head) {
  if (head.size() < 48) return 0;
  const int version = head[8];
  size_t at = 0;
  if (version == 0 || version == 1) {
    if (head[13] != 8) return 0;  // size of offsets
    at = (version == 0 ? 24 : 28) + 16;
  } else if (version == 2 || version == 3) {
    if (head[9] != 8) return 0;
    at = 12 + 16;
  } else {
    return 0;
  }
  if (at + 8 > head.size()) return 0;
  return LittleEndian64(head.data() + at);
}

size_t TypeSize(nc_type t) {
  switch (t) {
    case NC_BYTE:
    case NC_UBYTE:
    case NC_CHAR:
      return 1;
    case NC_SHORT:
    case NC_USHORT:
      return 2;
    case NC_INT:
    case NC_UINT:
    case NC_FLOAT:
      return 4;
    default:
      return 8;
  }
}

// A lower bound on the size of a classic file: the sum of its variables' data.
uint64_t ClassicDataBytes(int ncid) {
  int nvars = 0;
  nc_inq_nvars(ncid, &nvars);
  uint64_t total = 0;
  for (int id = 0; id < nvars; ++id) {
    nc_type type = NC_NAT;
    int ndims = 0;
    if (nc_inq_vartype(ncid, id, &type) != NC_NOERR) continue;
    nc_inq_varndims(ncid, id, &ndims);
    std::vector<int> dims(ndims);
    nc_inq_vardimid(ncid, id, dims.data());
    uint64_t n = TypeSize(type);
    for (int d : dims) {
      size_t len = 0;
      nc_inq_dimlen(ncid, d, &len);
      n *= len;
    }
    total += n;
  }
  return total;
}

}  // namespace

absl::StatusOr<int> OpenChecked(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found) {
    return IngestError(IngestReason::kNotFound, absl::StrCat(path, ": no such file"));
  }
  if (!std::filesystem::is_regular_file(st)) {
    return IngestError(IngestReason::kNotNetcdf, absl::StrCat(path, " is not a regular file"));
  }
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    return IngestError(IngestReason::kNotFound,
                       absl::StrCat(path, ": cannot stat: ", ec.message()));
  }
  if (size == 0) return IngestError(IngestReason::kEmptyFile, absl::StrCat(path, " is empty"));
  std::vector<unsigned char> head(64, 0);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      return IngestError(IngestReason::kNotFound, absl::StrCat(path, ": cannot open for reading"));
    }
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(in.gcount()));
  }
  const bool classic = head.size() >= 4 && head[0] == 'C' && head[1] == 'D' && head[2] == 'F' &&
                       (head[3] == 1 || head[3] == 2 || head[3] == 5);
  static const unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  const bool hdf5 = head.size() >= 8 && std::equal(kHdf5, kHdf5 + 8, head.begin());
  if (hdf5) {
    const uint64_t eof = Hdf5EofAddress(head);
    if (eof > size) {
      return IngestError(
          IngestReason::kTruncated,
          absl::StrCat(path, " is truncated (", size, " bytes, HDF5 superblock says ", eof, ")"));
    }
  }
  int ncid = -1;
  netcdf_util::SilenceHdf5Diagnostics();
  const int rc = nc_open(path.c_str(), NC_NOWRITE, &ncid);
  if (rc != NC_NOERR) {
    // Without a signature at offset 0 (e.g. an HDF5 user block) the library still decides.
    const char* what =
        classic || hdf5 ? " cannot be opened as NetCDF: " : " is not a NetCDF file: ";
    return IngestError(classic ? IngestReason::kTruncated : IngestReason::kNotNetcdf,
                       absl::StrCat(path, what, nc_strerror(rc)));
  }
  if (classic) {
    const uint64_t need = ClassicDataBytes(ncid);
    if (size < need) {
      nc_close(ncid);
      return IngestError(
          IngestReason::kTruncated,
          absl::StrCat(path, " is truncated (", size, " bytes, its variables need ", need, ")"));
    }
  }
  return ncid;
}

}  // namespace hh::ingest
