// Resource limits of one ingest, checked on declared sizes before any data is read.
//
// Contract:
// - DecodedBytes(nt, ny, nx) is what reading a pair of velocity variables of nt steps of ny x nx
//   nodes costs at least: both components as float32 (the Forecast) plus one float64 slice
//   buffer; it saturates at INT64_MAX instead of overflowing, whatever the declared lengths.
// - CheckDecodedSize: TOO_LARGE (errors.h, InvalidArgument) when DecodedBytes exceeds
//   limit_bytes, naming the file, the variable, its declared shape, the
//   estimate and the limit (limit_bytes <= 0: no limit). Pure arithmetic: it reads nothing, so a
//   decompression bomb (a small compressed NetCDF-4 file declaring huge variables) is refused
//   before any allocation.
// - MemoryLimitBytes(): the smallest of physical memory, the cgroup (v2 memory.max, v1
//   memory.limit_in_bytes) limit and RLIMIT_AS; 0 when none can be read.
// - DefaultDecodeBudgetBytes(): half of MemoryLimitBytes() (0 when unknown).
// - CheckDeadline: DEADLINE_EXCEEDED (errors.h) once the clock (`now`; empty: absl::Now) is past
//   `deadline`.
// - CheckChunkSize: TOO_LARGE when one chunk of a variable, which the NetCDF-4/HDF5 library
//   decompresses whole to read any part of it, holds more than limit_bytes once decompressed
//   (chunk lengths x element size; limit_bytes <= 0: no limit). Pure arithmetic, like
//   CheckDecodedSize: on an unlimited dimension a chunk may be declared far longer than the data.
#ifndef HITCHHIKE_SERVER_INGEST_LIMITS_H_
#define HITCHHIKE_SERVER_INGEST_LIMITS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace hh::ingest {

int64_t DecodedBytes(uint64_t nt, uint64_t ny, uint64_t nx);

absl::Status CheckDecodedSize(const std::string& path, const std::string& var, uint64_t nt,
                              uint64_t ny, uint64_t nx, int64_t limit_bytes);

int64_t MemoryLimitBytes();
int64_t DefaultDecodeBudgetBytes();

absl::Status CheckDeadline(absl::Time deadline, const std::string& path,
                           const std::function<absl::Time()>& now = nullptr);

absl::Status CheckChunkSize(const std::string& path, const std::string& var,
                            const std::vector<size_t>& chunk_lengths, size_t element_bytes,
                            int64_t limit_bytes);

}  // namespace hh::ingest

#endif  // HITCHHIKE_SERVER_INGEST_LIMITS_H_
