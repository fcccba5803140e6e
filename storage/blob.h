// Blob files: our versioned, checksummed, memory-mappable container for gridded float32 arrays
// (forecasts: forecast_blob.h; value functions: value_blob.h).
//
// Contract (format version 1, all integers and floats little-endian):
// - A 192-byte header (BlobHeader below): magic "HHBLOB\0\0", format version, kind, dtype (1 =
//   float32), field count F, time count T, grid (nlon, nlat, metric, lon0, lat0, dlon, dlat),
//   section offsets, the file size, XXH64 of header bytes [0, 120) and XXH64 of the payload
//   (every byte after the header). XXH64 is storage/hash.h's (seed 0).
// - Sections, each starting on a 64-byte boundary: times (T float64, unix seconds), fields
//   (F arrays of T*nlat*nlon float32, each laid out (time, lat, lon) like FlowField; field f
//   starts at fields_offset + f*T*nlat*nlon*4), mask (nlat*nlon uint8, 1 = land/obstacle), meta
//   (a list of (key, value) strings, each u32 length + bytes; keys may repeat).
// - Forecasts are kind 1 with F = 2 (u, v in m/s); value functions are kind 2 with F = 1 (J
//   slices) and the obstacle mask; regional risk maps are kind 3 (storage/risk_map_blob.h).
// - MappedBlob::Open maps the file read-only and verifies magic, version, header checksum,
//   section bounds and (unless told not to) the payload checksum. Any mismatch is a DataLoss
//   error naming the file; an unknown version is also DataLoss (never guessed at). The arrays
//   of an open MappedBlob point into the mapping, which lives as long as the object.
// - Blob files are immutable once renamed into place: nothing writes to them again, and
//   deleting one (unlink) leaves existing mappings valid.
#ifndef HITCHHIKE_STORAGE_BLOB_H_
#define HITCHHIKE_STORAGE_BLOB_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/planning/geo/lonlat_grid.h"

namespace hh::storage {

inline constexpr uint32_t kBlobFormatVersion = 1;
inline constexpr size_t kBlobHeaderSize = 192;
inline constexpr size_t kBlobAlignment = 64;

enum class BlobKind : uint32_t { kForecast = 1, kValueFunction = 2, kRiskMap = 3 };
enum class BlobDtype : uint32_t { kFloat32 = 1 };

using BlobMeta = std::vector<std::pair<std::string, std::string>>;

struct BlobHeader {
  char magic[8];
  uint32_t version;
  uint32_t kind;
  uint32_t dtype;
  uint32_t num_fields;
  uint32_t num_times;
  uint32_t nlon;
  uint32_t nlat;
  uint32_t metric;  // 0 sphere, 1 planar
  double lon0_deg;
  double lat0_deg;
  double dlon_deg;
  double dlat_deg;
  uint64_t times_offset;
  uint64_t fields_offset;
  uint64_t mask_offset;
  uint64_t meta_offset;
  uint64_t meta_size;
  uint64_t file_size;
  uint64_t header_checksum;   // XXH64 of bytes [0, 120)
  uint64_t payload_checksum;  // XXH64 of bytes [kBlobHeaderSize, file_size)
  uint8_t reserved[56];
};
static_assert(sizeof(BlobHeader) == kBlobHeaderSize);

// What to write. Spans must stay valid during WriteBlobFile; each field holds T*grid.size().
struct BlobSpec {
  BlobKind kind = BlobKind::kForecast;
  LonLatGrid grid;
  std::span<const double> times_unix_s;
  std::vector<std::span<const float>> fields;
  std::span<const uint8_t> mask;
  BlobMeta meta;
};

// Test hook for I/O faults: called before each write() with the number of bytes written so far;
// a non-zero return is used as the errno of a failed write (e.g. ENOSPC).
using WriteFault = std::function<int(size_t bytes_written)>;

// Creates (or truncates) `path` and writes the blob. Does not fsync. On error the partial file
// is left for the caller to remove. ENOSPC maps to ResourceExhausted, other errors to Internal.
absl::Status WriteBlobFile(const std::string& path, const BlobSpec& spec,
                           const WriteFault& fault = nullptr);

class MappedBlob {
 public:
  static absl::StatusOr<std::shared_ptr<const MappedBlob>> Open(const std::string& path,
                                                                bool verify_payload = true);
  ~MappedBlob();
  MappedBlob(const MappedBlob&) = delete;
  MappedBlob& operator=(const MappedBlob&) = delete;

  const std::string& path() const { return path_; }
  BlobKind kind() const { return static_cast<BlobKind>(header_->kind); }
  const LonLatGrid& grid() const { return grid_; }
  size_t file_size() const { return size_; }
  int num_fields() const { return static_cast<int>(header_->num_fields); }
  std::span<const double> times_unix_s() const { return times_; }
  // Field f: T*nlat*nlon float32, (time, lat, lon).
  std::span<const float> field(int f) const;
  std::span<const uint8_t> mask() const { return mask_; }
  const BlobMeta& meta() const { return meta_; }
  // First value for `key`, or "" when absent.
  std::string MetaValue(const std::string& key) const;

 private:
  MappedBlob() = default;

  std::string path_;
  const uint8_t* base_ = nullptr;
  size_t size_ = 0;
  const BlobHeader* header_ = nullptr;
  LonLatGrid grid_;
  std::span<const double> times_;
  std::span<const uint8_t> mask_;
  BlobMeta meta_;
};

}  // namespace hh::storage

#endif  // HITCHHIKE_STORAGE_BLOB_H_
